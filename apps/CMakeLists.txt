# The `geomloss` command line: one subcommand per job, each a thin layer over the libraries.
# Two binaries (apps/torch_commands.h): geomloss without LibTorch, and geomloss-torch with the
# commands that train networks, which geomloss hands those command lines to.

# The commands both binaries have, compiled once.
add_library(geomloss_commands OBJECT
  inspect_command.cpp
  convert_command.cpp
  model_source.cpp
  import_command.cpp
  reconstruct_command.cpp
  split_scale_options.cpp
  dataset_summary.cpp
  synth_command.cpp
  tables_command.cpp
  localize_command.cpp
  sibling_binary.cpp
  torch_commands.cpp
  experiment_command.cpp
  sweep_beta_command.cpp
  train_options.cpp
  launch_command.cpp
)
target_link_libraries(geomloss_commands PUBLIC geomloss::util geomloss::sfm geomloss::datasets geomloss::synthetic geomloss::experiments
                      geomloss::evaluation geomloss::localizer geomloss::train_settings CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
target_compile_options(geomloss_commands PRIVATE ${GEOMLOSS_WARNING_FLAGS})
geomloss_unity_build(geomloss_commands)

geomloss_add_executable(geomloss SOURCES main.cpp LIBS geomloss_commands INSTALL)

# The training commands need LibTorch (GEOMLOSS_WITH_TORCH).
if(TARGET geomloss_trainers)
  geomloss_add_executable(geomloss-torch
    SOURCES main.cpp train_command.cpp eval_command.cpp predict_command.cpp export_command.cpp pretrain_command.cpp
    LIBS geomloss_commands geomloss::experiments_runs geomloss::util INSTALL)
  target_compile_definitions(geomloss-torch PRIVATE GEOMLOSS_TORCH_BINARY GEOMLOSS_HAVE_TRAINERS)
  geomloss_unity_build(geomloss-torch)
  target_compile_definitions(geomloss PRIVATE GEOMLOSS_HAVE_TRAINERS)
  add_dependencies(geomloss geomloss-torch)  # `geomloss train` needs it beside geomloss
endif()
