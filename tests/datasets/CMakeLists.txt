# Tests of datasets/: the dataset directory, visibility, Cambridge Landmarks, 7-Scenes and
# `geomloss import`. Suites holding real-data tests are labelled realdata; those tests skip
# unless GEOMLOSS_REALDATA is set (the rest of each suite always runs).
set(DATASETS_TEST_LIBS geomloss::datasets geomloss::test_support)
geomloss_add_test(datasets_dataset_test SOURCES dataset_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs LABELS realdata)
geomloss_add_test(datasets_visibility_test SOURCES visibility_test.cpp LIBS ${DATASETS_TEST_LIBS})
geomloss_add_test(datasets_cambridge_test SOURCES cambridge_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs LABELS realdata)
geomloss_add_test(datasets_sevenscenes_test SOURCES seven_scenes_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs)
geomloss_add_test(datasets_import_cli_test SOURCES import_cli_test.cpp LIBS ${DATASETS_TEST_LIBS}
                  LABELS realdata)
target_compile_definitions(datasets_import_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(datasets_import_cli_test geomloss)
# `geomloss reconstruct` with the real colmap on real photos: photos-et (9 photos, seconds),
# photos-fountain-p11 (11 photos at 3072 x 2048 against LIDAR-registered cameras: slow) and
# photos-templering (47 photos against calibrated gantry cameras: slow).
add_executable(datasets_reconstruct_cli_test reconstruct_cli_test.cpp)
target_link_libraries(datasets_reconstruct_cli_test PRIVATE ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs
                      GTest::gtest GTest::gtest_main)
target_include_directories(datasets_reconstruct_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(datasets_reconstruct_cli_test PRIVATE ${GEOMLOSS_WARNING_FLAGS})
target_compile_definitions(datasets_reconstruct_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(datasets_reconstruct_cli_test geomloss)
foreach(case PhotosBecomeTheUndistortedModelsDataset WithoutColmapTheErrorSaysHowToGetIt
             ScaleFromTwoCamerasGivesTheLidarScaleToFiveCentimetres
             GantryCamerasOfTheTempleRingAreMatchedToAMillimetreScale)
  add_test(NAME datasets_reconstruct_cli_test.ReconstructCli.${case}
           COMMAND datasets_reconstruct_cli_test --gtest_filter=ReconstructCli.${case})
  set_tests_properties(datasets_reconstruct_cli_test.ReconstructCli.${case}
    PROPERTIES LABELS "realdata;colmap" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endforeach()
set_property(TEST datasets_reconstruct_cli_test.ReconstructCli.ScaleFromTwoCamerasGivesTheLidarScaleToFiveCentimetres
                  datasets_reconstruct_cli_test.ReconstructCli.GantryCamerasOfTheTempleRingAreMatchedToAMillimetreScale
             APPEND PROPERTY LABELS slow)
# Seconds alone (tests/synthetic/CMakeLists.txt says why).
set_property(TEST datasets_reconstruct_cli_test.ReconstructCli.ScaleFromTwoCamerasGivesTheLidarScaleToFiveCentimetres
             PROPERTY COST 35)
set_property(TEST datasets_reconstruct_cli_test.ReconstructCli.GantryCamerasOfTheTempleRingAreMatchedToAMillimetreScale
             PROPERTY COST 50)

# kapture 1.0 / 1.1: the readers on the format document's examples, rigs, a real COLMAP model
# written as kapture (realdata), depth maps against the 7-Scenes importer.
geomloss_add_test(datasets_kapture_test SOURCES kapture_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} geomloss::synthetic opencv_core opencv_imgproc opencv_imgcodecs
                  LABELS realdata)

# Dubrovnik 6K as distributed, on a miniature copy written by the test.
geomloss_add_test(datasets_dubrovnik_test SOURCES dubrovnik_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs)
foreach(t datasets_dataset_test datasets_cambridge_test datasets_sevenscenes_test datasets_dubrovnik_test
          datasets_kapture_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()

# Inputs the fuzzers found, kept as regressions: every reader a dataset import runs.
geomloss_add_test(datasets_fuzz_regressions_test SOURCES fuzz_regressions_test.cpp LIBS ${DATASETS_TEST_LIBS})

# Photos decoded as stored, at the camera's size (image_files.h); one real photo when
# GEOMLOSS_REALDATA is set.
geomloss_add_test(datasets_image_files_test SOURCES image_files_test.cpp
                  LIBS ${DATASETS_TEST_LIBS} opencv_core opencv_imgcodecs LABELS realdata)
target_include_directories(datasets_image_files_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
