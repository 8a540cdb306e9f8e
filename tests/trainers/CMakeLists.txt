# Tests of trainers/: the data pipeline, the networks, the training loop and `geomloss train`.

# The one table of train's options (trainers/settings, free of LibTorch).
geomloss_add_test(trainers_option_table_test SOURCES train_option_table_test.cpp LIBS geomloss::train_settings LABELS unit)

geomloss_add_test(trainers_data_test SOURCES data_pipeline_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic opencv_core opencv_imgproc opencv_imgcodecs LABELS torch)
target_include_directories(trainers_data_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The heap policy of training (trainers/memory.h), read off glibc's counters.
geomloss_add_test(trainers_memory_test SOURCES memory_test.cpp LIBS geomloss::test_support geomloss::trainers LABELS torch)

# PoseNet's backbones; the torchvision comparison runs /usr/bin/python3 with python3-torchvision.
geomloss_add_test(trainers_posenet_test SOURCES posenet_test.cpp LIBS geomloss::test_support geomloss::trainers LABELS torch)
target_compile_definitions(trainers_posenet_test PRIVATE
  GEOMLOSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Training runs on a small synthetic street (about half a minute, its networks on one thread).
geomloss_add_test(trainers_training_test SOURCES training_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic LABELS slow ONE_THREAD)

# The reprojection loss, as the loader feeds it, has its minimum at the labels (free poses, Adam).
geomloss_add_test(trainers_reprojection_minimiser_test SOURCES reprojection_minimiser_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic LABELS torch)

# `geomloss train` as a user runs it.
geomloss_add_test(trainers_train_cli_test SOURCES train_cli_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic opencv_core opencv_imgcodecs
                  LABELS torch)
target_include_directories(trainers_train_cli_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(trainers_train_cli_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(trainers_train_cli_test geomloss)

# Data-parallel pieces without a training run: torchrun's variables, batch shards, gradient
# buckets, and the Communicator with two ranks as threads over a real TCPStore and Gloo.
geomloss_add_test(trainers_data_parallel_test SOURCES data_parallel_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic geomloss::util LABELS torch)

# Data-parallel `geomloss train` with real processes over TCP on localhost: 2 ranks against one
# process, torchrun, a killed rank, a NaN on one rank, mismatched ranks (about a minute and a half,
# much of it waiting for a lost rank to be noticed: every rank runs one thread, and only the noise
# floor's one-process run two, so it runs beside another test).
geomloss_add_test(trainers_distributed_training_test SOURCES distributed_training_test.cpp
                  LIBS geomloss::test_support geomloss::trainers geomloss::synthetic geomloss::util LABELS slow ONE_THREAD)
target_compile_definitions(trainers_distributed_training_test PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>"
                           GEOMLOSS_TORCH_BINARY="$<TARGET_FILE:geomloss-torch>")
add_dependencies(trainers_distributed_training_test geomloss geomloss-torch)
