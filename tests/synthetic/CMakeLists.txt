# Tests of the synthetic scene generator (synthetic/).

geomloss_add_test(synthetic_raycast_test SOURCES synthetic_raycast_test.cpp LIBS geomloss::test_support geomloss::synthetic)
geomloss_add_test(synthetic_render_test SOURCES synthetic_render_test.cpp LIBS geomloss::test_support geomloss::synthetic)
geomloss_add_test(synthetic_visibility_test SOURCES synthetic_visibility_test.cpp LIBS geomloss::test_support geomloss::synthetic)
geomloss_add_test(synthetic_presets_test SOURCES synthetic_presets_test.cpp LIBS geomloss::test_support geomloss::synthetic)
geomloss_add_test(synthetic_contact_sheet_test SOURCES synthetic_contact_sheet_test.cpp
                  LIBS geomloss::test_support geomloss::synthetic opencv_core opencv_imgcodecs)
geomloss_add_test(synthetic_sift_test SOURCES synthetic_sift_test.cpp
                  LIBS geomloss::test_support geomloss::synthetic opencv_core opencv_features2d)
foreach(t synthetic_contact_sheet_test synthetic_sift_test)
  target_include_directories(${t} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()

# The dataset writer (dataset_writer.h): the written directory read back, the pixel convention.
geomloss_add_test(synthetic_dataset_writer_test SOURCES synthetic_dataset_writer_test.cpp
                  LIBS geomloss::test_support geomloss::synthetic opencv_core opencv_imgcodecs opencv_imgproc)
target_include_directories(synthetic_dataset_writer_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# `geomloss synth` end to end through the built binary (determinism, inspect).
geomloss_add_test(synthetic_synth_command_test SOURCES synthetic_synth_command_test.cpp LIBS geomloss::test_support geomloss::datasets)
target_compile_definitions(synthetic_synth_command_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(synthetic_synth_command_test geomloss)

# The real `colmap` binary reconstructs 40 renders spread over the street's default walks, on
# scene seeds 1, 2 and 3 (skips when colmap is not on PATH; about a minute per seed on 2 cores).
# One ctest entry per seed, registered with add_test so that each carries both labels
# (ctest -L colmap, -LE slow). COST (seconds alone) starts the slowest first in a fresh build
# tree, which has no timings of its own yet, so they do not end a parallel run alone.
add_executable(synthetic_colmap_test synthetic_colmap_test.cpp)
target_link_libraries(synthetic_colmap_test PRIVATE geomloss::synthetic GTest::gtest GTest::gtest_main)
target_compile_options(synthetic_colmap_test PRIVATE ${GEOMLOSS_WARNING_FLAGS})
foreach(seed 1 2 3)
  set(name SceneSeeds/SyntheticColmap.ColmapRegistersFortySpreadRendersInOneModelAndItsCentresAlignWithOurs/seed${seed})
  add_test(NAME synthetic_colmap_test.${name} COMMAND synthetic_colmap_test --gtest_filter=${name})
  set_tests_properties(synthetic_colmap_test.${name}
    PROPERTIES LABELS "colmap;slow" TIMEOUT 900 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" COST 60)
endforeach()
