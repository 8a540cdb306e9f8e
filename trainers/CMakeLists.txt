# geomloss_trainers: PoseNet networks, the data pipeline, the training loop and checkpoints
# (docs/training.md). The LibTorch-heavy files are kept few: each costs ~20-40 s to compile on
# two cores. OpenMP: LibTorch's at::parallel_for templates compile into our files.
geomloss_add_library(trainers STATIC
  SOURCES
    src/backbones.cpp
    src/posenet.cpp
    src/image_preparation.cpp
    src/samples.cpp
    src/batch_loader.cpp
    src/checkpoint.cpp
    src/run_files.cpp
    src/run_settings.cpp
    src/step_loss.cpp
    src/convergence.cpp
    src/training.cpp
    src/prediction.cpp
    src/reprojection_at_poses.cpp
    src/export.cpp
    src/memory.cpp
    src/pretraining.cpp
    src/distributed.cpp
    src/data_parallel.cpp
  PUBLIC geomloss::torch geomloss::datasets geomloss::train_settings nlohmann_json::nlohmann_json ${TORCH_LIBRARIES}
  PRIVATE geomloss::util opencv_core opencv_imgproc opencv_imgcodecs OpenMP::OpenMP_CXX
  PRIVATE_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(geomloss_trainers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# c10d's Gloo process group for data-parallel training: its headers need USE_C10D_GLOO (and
# Gloo's own headers), set for the one file that includes them.
if(TARGET gloo)
  set_source_files_properties(src/distributed.cpp PROPERTIES COMPILE_DEFINITIONS "USE_C10D_GLOO;GEOMLOSS_WITH_GLOO")
  target_link_libraries(geomloss_trainers PRIVATE gloo)
endif()
