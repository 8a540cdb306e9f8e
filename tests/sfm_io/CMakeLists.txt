# sfm_io tests. Suites are named sfm_* so `ctest -R sfm` selects them.
# Labels: colmap (runs the real `colmap` binary; skips when it is not on PATH),
# realdata (reads $GEOMLOSS_REALDATA; skips when unset).
geomloss_add_test(sfm_camera_models_test
  SOURCES sfm_camera_models_test.cpp
  LIBS geomloss_sfm)
geomloss_add_test(sfm_colmap_io_test
  SOURCES sfm_colmap_io_test.cpp
  LIBS geomloss_sfm)
geomloss_add_test(sfm_colmap_errors_test
  SOURCES sfm_colmap_errors_test.cpp
  LIBS geomloss_sfm)
geomloss_add_test(sfm_colmap_peer_test
  SOURCES sfm_colmap_peer_test.cpp
  LIBS geomloss_sfm
  LABELS colmap)
geomloss_add_test(sfm_colmap_realdata_test
  SOURCES sfm_colmap_realdata_test.cpp
  LIBS geomloss_sfm
  LABELS realdata)

# VisualSFM NVM and Bundler readers; their real-file tests skip unless GEOMLOSS_REALDATA is set.
geomloss_add_test(sfm_nvm_io_test
  SOURCES nvm_io_test.cpp
  LIBS geomloss_sfm)
geomloss_add_test(sfm_bundler_io_test
  SOURCES bundler_io_test.cpp
  LIBS geomloss_sfm)

# Dataset directory, visibility, Cambridge Landmarks, 7-Scenes and `geomloss import`.
# Suites holding real-data tests are labelled realdata; those tests skip unless
# GEOMLOSS_REALDATA is set (the rest of each suite always runs).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
geomloss_add_test(sfm_dataset_test
  SOURCES dataset_test.cpp
  LIBS geomloss_sfm ${OpenCV_LIBS}
  LABELS realdata)
geomloss_add_test(sfm_visibility_test
  SOURCES visibility_test.cpp
  LIBS geomloss_sfm)
geomloss_add_test(sfm_cambridge_test
  SOURCES cambridge_test.cpp
  LIBS geomloss_sfm ${OpenCV_LIBS}
  LABELS realdata)
geomloss_add_test(sfm_sevenscenes_test
  SOURCES seven_scenes_test.cpp
  LIBS geomloss_sfm ${OpenCV_LIBS})
geomloss_add_test(sfm_import_cli_test
  SOURCES import_cli_test.cpp
  LIBS geomloss_sfm
  LABELS realdata)
target_compile_definitions(sfm_import_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(sfm_import_cli_test geomloss)
foreach(t sfm_dataset_test sfm_cambridge_test sfm_sevenscenes_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()

geomloss_add_test(sfm_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp LIBS geomloss_sfm)

# The streaming statistics of `geomloss inspect` against the Scene path.
geomloss_add_test(sfm_scene_statistics_test SOURCES scene_statistics_test.cpp LIBS geomloss_sfm)
geomloss_add_test(sfm_nvm_statistics_test SOURCES nvm_statistics_test.cpp LIBS geomloss_sfm)
geomloss_add_test(sfm_text_numbers_test SOURCES text_numbers_test.cpp LIBS geomloss_sfm)
