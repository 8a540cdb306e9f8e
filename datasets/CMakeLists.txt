# The dataset directory and everything that makes one from a model or a distributed dataset:
# the importers (COLMAP, NVM, Bundler, Cambridge Landmarks, 7-Scenes, Dubrovnik 6K, kapture), per-image visibility,
# image decoding, and photos to a dataset through the colmap program (reconstruct.h). The only module
# under the trainers that links OpenCV (image files).
geomloss_add_library(datasets STATIC
  SOURCES
    src/dataset.cpp
    src/visibility.cpp
    src/cambridge.cpp
    src/seven_scenes.cpp
    src/depth_geometry.cpp
    src/kapture.cpp
    src/kapture_text.cpp
    src/dubrovnik.cpp
    src/importers.cpp
    src/image_files.cpp
    src/image_header.cpp
    src/splits.cpp
    src/reconstruct.cpp
  PUBLIC geomloss::sfm Eigen3::Eigen
  PRIVATE geomloss::util opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(geomloss_datasets SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
