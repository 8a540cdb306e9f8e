# geomloss_synthetic: the synthetic scene generator's renderer, scene presets and visibility.
# Depends on the header-only core (quaternions, projection), Eigen, OpenCV's imgcodecs for
# writing PNGs, and geomloss_sfm for writing the dataset directory (dataset_writer.h).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs)
find_package(Threads REQUIRED)

add_library(geomloss_synthetic STATIC
  src/canvas.cpp
  src/contact_sheet.cpp
  src/dataset_writer.cpp
  src/materials.cpp
  src/presets.cpp
  src/render.cpp
  src/room.cpp
  src/scene.cpp
  src/street.cpp
  src/types.cpp
  src/visibility.cpp
)
target_include_directories(geomloss_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(geomloss_synthetic
  PUBLIC geomloss_core geomloss_sfm Eigen3::Eigen
  PRIVATE opencv_core opencv_imgcodecs Threads::Threads)
target_include_directories(geomloss_synthetic SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(geomloss_synthetic PUBLIC cxx_std_17)
target_compile_options(geomloss_synthetic PRIVATE -Wall -Wextra)

# A small preview tool: renders a few frames of each preset into a contact sheet PNG.
add_executable(geomloss_synthetic_preview tools/synthetic_preview.cpp)
target_link_libraries(geomloss_synthetic_preview PRIVATE geomloss_synthetic)
target_compile_options(geomloss_synthetic_preview PRIVATE -Wall -Wextra)
