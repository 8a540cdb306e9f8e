# Scene model and the readers/writers of structure-from-motion formats.
add_library(geomloss_sfm STATIC
  src/errors.cpp
  src/binary_io.cpp
  src/text_io.cpp
  src/camera_models.cpp
  src/scene.cpp
  src/colmap_text.cpp
  src/colmap_binary.cpp
  src/colmap_model.cpp
)
target_include_directories(geomloss_sfm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geomloss_sfm PUBLIC geomloss_core Eigen3::Eigen)
target_compile_features(geomloss_sfm PUBLIC cxx_std_17)
target_compile_options(geomloss_sfm PRIVATE -Wall -Wextra)

# VisualSFM NVM and Bundler readers (nvm_io.h, bundler_io.h).
target_sources(geomloss_sfm PRIVATE src/nvm_io.cpp src/bundler_io.cpp)

# Summary numbers as colmap model_analyzer prints them (scene_statistics.h).
target_sources(geomloss_sfm PRIVATE src/scene_statistics.cpp)

# Canonical dataset directory, visibility, Cambridge Landmarks and 7-Scenes importers
# (dataset.h, visibility.h, cambridge.h, seven_scenes.h).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
target_sources(geomloss_sfm PRIVATE src/dataset.cpp src/visibility.cpp src/cambridge.cpp
  src/seven_scenes.cpp)
target_include_directories(geomloss_sfm SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(geomloss_sfm PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json
  Threads::Threads)
