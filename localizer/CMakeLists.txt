# The structure-based (Active-Search-style) baseline localizer: SIFT maps of the scene's
# points, a visual vocabulary, prioritised 2D-3D / active 3D-2D matching, P3P RANSAC and Ceres
# refinement with libgeomloss' pose cost (docs/localizer.md).
geomloss_add_library(localizer STATIC
  SOURCES
    src/features.cpp
    src/camera_geometry.cpp
    src/colmap_database.cpp
    src/map.cpp
    src/map_from_database.cpp
    src/map_from_keypoints.cpp
    src/map_by_triangulation.cpp
    src/vocabulary.cpp
    src/prioritized_matching.cpp
    src/p3p_ransac.cpp
    src/guided_matching.cpp
    src/localizer.cpp
    src/retrieval.cpp
  PUBLIC geomloss::datasets geomloss::ceres geomloss::core Eigen3::Eigen opencv_core
  PRIVATE geomloss::util opencv_imgcodecs opencv_imgproc opencv_features2d opencv_calib3d SQLite::SQLite3)
target_include_directories(geomloss_localizer SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
