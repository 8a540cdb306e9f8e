# The `geomloss` command line: one subcommand per job, each a thin layer over the libraries.
# Two binaries (apps/torch_commands.h): geomloss without LibTorch, and geomloss-torch with the
# commands that train networks, which geomloss hands those command lines to.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)

# The commands both binaries have, compiled once.
add_library(geomloss_commands OBJECT
  inspect_command.cpp
  convert_command.cpp
  model_source.cpp
  import_command.cpp
  synth_command.cpp
  tables_command.cpp
  localize_command.cpp  # the structure-based baseline (evaluation/localizer, issue #7)
  sibling_binary.cpp
  torch_commands.cpp
)
target_link_libraries(geomloss_commands PUBLIC geomloss_sfm geomloss_synthetic geomloss_evaluation geomloss_localizer
                                               CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
target_compile_options(geomloss_commands PRIVATE -Wall -Wextra)

add_executable(geomloss main.cpp)
target_link_libraries(geomloss PRIVATE geomloss_commands)
target_compile_options(geomloss PRIVATE -Wall -Wextra)

# The training commands need LibTorch (GEOMLOSS_WITH_TORCH).
if(TARGET geomloss_trainers)
  add_executable(geomloss-torch main.cpp train_command.cpp eval_command.cpp demo_command.cpp
                                sweep_beta_command.cpp step_runner.cpp)
  target_link_libraries(geomloss-torch PRIVATE geomloss_commands geomloss_trainers)
  target_compile_definitions(geomloss-torch PRIVATE GEOMLOSS_TORCH_BINARY GEOMLOSS_HAVE_TRAINERS)
  target_compile_options(geomloss-torch PRIVATE -Wall -Wextra)
  target_compile_definitions(geomloss PRIVATE GEOMLOSS_HAVE_TRAINERS)
  add_dependencies(geomloss geomloss-torch)  # `geomloss train` needs it beside geomloss
endif()
