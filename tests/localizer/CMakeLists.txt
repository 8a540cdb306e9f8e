# Tests of localizer/ (the structure-based baseline).

# The synthetic bar: a 640 x 480 street, >= 90 % within 0.25 m and 2 degrees.
geomloss_add_test(localizer_synthetic_street_test SOURCES synthetic_street_test.cpp
                  LIBS geomloss::test_support geomloss::localizer geomloss::synthetic LABELS slow)

# RANSAC around the minimal solver against known poses.
geomloss_add_test(localizer_p3p_ransac_test SOURCES p3p_ransac_test.cpp LIBS geomloss::test_support geomloss::localizer LABELS unit)

# The vocabulary, the cheapest-first 2D-to-3D search, the ratio test and active search.
geomloss_add_test(localizer_prioritized_matching_test SOURCES prioritized_matching_test.cpp
                  LIBS geomloss::test_support geomloss::localizer LABELS unit)

# Real COLMAP reconstructions, leave-one-out (skips when GEOMLOSS_REALDATA is unset).
geomloss_add_test(localizer_realdata_test SOURCES realdata_leave_one_out_test.cpp
                  LIBS geomloss::test_support geomloss::localizer geomloss::sfm LABELS realdata)

# Blank, noise, empty and unrelated queries are reported failed, not crashed.
geomloss_add_test(localizer_failure_handling_test SOURCES failure_handling_test.cpp
                  LIBS geomloss::test_support geomloss::localizer geomloss::synthetic opencv_imgproc LABELS slow)

# The baseline from Lowe key files against the baseline from the photos (real OpenCV SIFT on a
# synthetic render, written as Dubrovnik 6K ships it).
geomloss_add_test(localizer_keys_test SOURCES keys_test.cpp
                  LIBS geomloss::test_support geomloss::localizer geomloss::experiments geomloss::synthetic
                       opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d)
target_include_directories(localizer_keys_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Photos with EXIF orientation tags through the built `geomloss import` and `localize` (the
# real et set; skips when GEOMLOSS_REALDATA is unset).
geomloss_add_test(localizer_exif_photos_cli_test SOURCES exif_photos_cli_test.cpp
                  LIBS geomloss::test_support opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json LABELS realdata)
target_include_directories(localizer_exif_photos_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(localizer_exif_photos_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(localizer_exif_photos_cli_test geomloss)
