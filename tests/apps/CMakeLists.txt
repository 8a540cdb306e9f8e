# Tests that run the built `geomloss` binary.
geomloss_add_test(apps_model_commands_cli_test
  SOURCES model_commands_cli_test.cpp
  LIBS geomloss::test_support
  LABELS colmap)
target_compile_definitions(apps_model_commands_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(apps_model_commands_cli_test geomloss)

# `geomloss demo --quick` end to end (about 75 s; its networks train on one thread, as fast as on
# two at --quick's sizes).
if(TARGET geomloss::trainers)
  geomloss_add_test(apps_demo_e2e_test SOURCES demo_e2e_test.cpp LIBS geomloss::test_support geomloss::sfm LABELS slow ONE_THREAD)
  target_compile_definitions(apps_demo_e2e_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
  add_dependencies(apps_demo_e2e_test geomloss)
endif()

# `geomloss experiment`: bad plans, and a killed training step resumed when run again.
if(TARGET geomloss::trainers)
  geomloss_add_test(apps_experiment_cli_test SOURCES experiment_cli_test.cpp LIBS geomloss::test_support LABELS torch)
  target_compile_definitions(apps_experiment_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
  add_dependencies(apps_experiment_cli_test geomloss)
endif()

# `geomloss sweep-beta` on a tiny synthetic street.
if(TARGET geomloss::trainers)
  geomloss_add_test(apps_sweep_beta_cli_test SOURCES sweep_beta_cli_test.cpp
                    LIBS geomloss::test_support geomloss::trainers geomloss::synthetic LABELS torch)
  target_compile_definitions(apps_sweep_beta_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
  add_dependencies(apps_sweep_beta_cli_test geomloss)
endif()

# The fenced commands of docs/reproducing.md and README.md on miniature copies of the paper's
# datasets (under a minute on two cores; one command at a time, on one thread beside another test).
if(TARGET geomloss::trainers)
  geomloss_add_test(apps_docs_commands_test SOURCES docs_commands_test.cpp
                    LIBS geomloss::test_support geomloss::synthetic geomloss::datasets nlohmann_json::nlohmann_json
                         opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d
                    LABELS slow ONE_THREAD)
  target_include_directories(apps_docs_commands_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(apps_docs_commands_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>"
                             GEOMLOSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(apps_docs_commands_test geomloss)
endif()

# geomloss without LibTorch, handing train/eval/demo/sweep-beta to geomloss-torch.
if(TARGET geomloss::trainers)
  geomloss_add_test(apps_torch_binary_cli_test SOURCES torch_binary_cli_test.cpp LIBS geomloss::test_support
                    LABELS torch)
  target_compile_definitions(apps_torch_binary_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
  add_dependencies(apps_torch_binary_cli_test geomloss)
endif()

# Every --help text against tests/goldens/help (scripts/goldens.py writes them).
if(TARGET geomloss-torch)
  add_test(NAME apps_help_goldens
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_goldens.sh help ${CMAKE_BINARY_DIR})
  set_tests_properties(apps_help_goldens PROPERTIES LABELS cli TIMEOUT 120)
endif()

# The options that exclude each other, a table by hand against every command's --help.
if(TARGET geomloss-torch)
  add_test(NAME apps_option_exclusions
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_exclusions.py ${CMAKE_BINARY_DIR})
  set_tests_properties(apps_option_exclusions PROPERTIES LABELS cli TIMEOUT 60)
endif()

# Every shipped plan's step command lines (the experiment cache's keys) against
# tests/goldens/plan_steps.
if(TARGET geomloss)
  add_test(NAME apps_plan_steps_goldens
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_goldens.sh steps ${CMAKE_BINARY_DIR})
  set_tests_properties(apps_plan_steps_goldens PROPERTIES LABELS cli TIMEOUT 60)
endif()

# Train's options through the CLI, settings.json and the plans (apps/train_options.cpp is private
# to apps/, compiled in).
geomloss_add_test(apps_train_options_round_trip_test
                  SOURCES train_options_round_trip_test.cpp ${PROJECT_SOURCE_DIR}/apps/train_options.cpp
                  LIBS geomloss::train_settings CLI11::CLI11 fmt::fmt LABELS unit)
target_include_directories(apps_train_options_round_trip_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)

# The commands' progress line (apps/progress.h, header-only and private to apps/).
geomloss_add_test(apps_progress_test SOURCES progress_test.cpp LIBS geomloss::test_support fmt::fmt LABELS unit)
target_include_directories(apps_progress_test PRIVATE ${PROJECT_SOURCE_DIR}/apps)
