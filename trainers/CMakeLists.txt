# geomloss_trainers: PoseNet networks, the data pipeline, the training loop and checkpoints
# (issue #5, docs/training.md). The LibTorch-heavy files are kept few: each costs ~20-40 s to
# compile on two cores.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(geomloss_trainers
  src/backbones.cpp
  src/posenet.cpp
  src/data.cpp
  src/checkpoint.cpp
  src/run_files.cpp
  src/training.cpp
  src/prediction.cpp
  src/memory.cpp
)
target_include_directories(geomloss_trainers
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(geomloss_trainers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# OpenMP: LibTorch's at::parallel_for templates compile into our files and need -fopenmp to
# run on more than one thread (libgeomloss/torch/CMakeLists.txt).
target_link_libraries(geomloss_trainers
  PUBLIC geomloss_torch geomloss_sfm nlohmann_json::nlohmann_json ${TORCH_LIBRARIES}
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs OpenMP::OpenMP_CXX)
target_compile_options(geomloss_trainers PRIVATE -Wall -Wextra)
