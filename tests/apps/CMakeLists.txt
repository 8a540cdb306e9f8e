# Tests that run the built `geomloss` binary.
geomloss_add_test(apps_model_commands_cli_test
  SOURCES model_commands_cli_test.cpp
  LABELS colmap)
target_compile_definitions(apps_model_commands_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(apps_model_commands_cli_test geomloss)
