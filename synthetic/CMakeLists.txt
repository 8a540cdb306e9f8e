# The synthetic scene generator: ray-cast renderer, the street and room presets, their
# visibility, and the writer of their dataset directories (dataset_writer.h).
geomloss_add_library(synthetic STATIC
  SOURCES
    src/canvas.cpp
    src/contact_sheet.cpp
    src/dataset_writer.cpp
    src/materials.cpp
    src/preset_common.cpp
    src/presets.cpp
    src/render.cpp
    src/room.cpp
    src/room_textures.cpp
    src/scene.cpp
    src/street.cpp
    src/street_textures.cpp
    src/types.cpp
    src/visibility.cpp
  PUBLIC geomloss::core geomloss::util geomloss::datasets Eigen3::Eigen
  PRIVATE opencv_core opencv_imgcodecs
  PRIVATE_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(geomloss_synthetic SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# A small preview tool: renders a few frames of each preset into a contact sheet PNG.
geomloss_add_executable(geomloss_synthetic_preview SOURCES tools/synthetic_preview.cpp
                        LIBS geomloss::synthetic)
