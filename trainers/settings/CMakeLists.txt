# geomloss_train_settings: the settings of a training run and the one table of train's options
# (train_option_table.h), free of LibTorch, so the command line, the experiment plans and the
# trainers share them (built with or without LibTorch).
geomloss_add_library(train_settings STATIC
  SOURCES
    src/train_settings.cpp
    src/train_option_table.cpp
    src/given_train_options.cpp
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
