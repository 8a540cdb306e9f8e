# Tests of the header-only core (libgeomloss/include/geomloss/*.h), one per header.
# Ceres provides ceres::Jet (the third scalar type) and ceres/rotation.h (a second
# implementation of the quaternion maths).
foreach(unit quaternion norms pose_losses projection reprojection)
  geomloss_add_test(${unit}_test SOURCES ${unit}_test.cpp LIBS geomloss::test_support geomloss::core Ceres::ceres
                    LABELS core)
endforeach()

# The small helpers (libgeomloss/util).
geomloss_add_test(util_test SOURCES util_test.cpp LIBS geomloss::test_support geomloss::util LABELS core)
# Child processes that fail together (`geomloss launch`), on /bin/sh children; its own binary
# because it blocks signals process-wide.
geomloss_add_test(util_launcher_test SOURCES launcher_test.cpp LIBS geomloss::util LABELS core)

add_subdirectory(ceres)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(torch)
endif()
