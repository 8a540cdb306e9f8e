# Scene model, camera models and the readers/writers of structure-from-motion formats:
# COLMAP (text and binary), VisualSFM NVM, Bundler, Lowe's SIFT key files; the statistics of
# `geomloss inspect`. Plain C++ on Eigen (and zlib for .key.gz): no OpenCV, no LibTorch.
geomloss_add_library(sfm STATIC
  SOURCES
    src/errors.cpp
    src/binary_io.cpp
    src/text_io.cpp
    src/camera_models.cpp
    src/scene.cpp
    src/colmap_text.cpp
    src/colmap_binary.cpp
    src/colmap_model.cpp
    src/nvm_io.cpp
    src/bundler_io.cpp
    src/lowe_keys.cpp
    src/scene_statistics.cpp
    src/open_model.cpp
  PUBLIC geomloss::core Eigen3::Eigen
  PRIVATE ZLIB::ZLIB)
