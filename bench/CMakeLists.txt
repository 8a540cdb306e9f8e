# Google Benchmark programs. Speed is measured here, never asserted in tests.
if(GEOMLOSS_WITH_TORCH)
  # The reprojection_loss op (forward + backward) against the same loss written with plain
  # LibTorch tensor ops and autograd. `make bench` runs it.
  geomloss_add_executable(reprojection_op_bench SOURCES reprojection_op_bench.cpp
                          LIBS geomloss::torch geomloss::test_support_torch benchmark::benchmark)
endif()

# --- synthetic scene generator (synthetic/) -------------------------------------------
# Images rendered per second at 160 x 120 and 640 x 480 (street preset).
if(TARGET geomloss::synthetic)
  geomloss_add_executable(synthetic_render_bench SOURCES synthetic_render_bench.cpp LIBS geomloss::synthetic benchmark::benchmark)
endif()

# --- sfm: `geomloss inspect` against `colmap model_analyzer` ---------------------------
# A Cambridge-sized COLMAP binary model and NVM (8,000 images, 2M points, 10M observations),
# generated under /tmp and removed at the end; times, child peak RSS, ratios and NVM MB/s.
geomloss_add_executable(model_inspect_bench SOURCES model_inspect_bench.cpp LIBS geomloss::sfm benchmark::benchmark)
target_compile_definitions(model_inspect_bench PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
add_dependencies(model_inspect_bench geomloss)

# --- the structure-based baseline (localizer/): ms per query, per stage ----------
# A 640 x 480 street (60 training, 20 test renders), and PoseNet on the same images.
geomloss_add_executable(localize_bench SOURCES localize_bench.cpp
                        LIBS geomloss::localizer geomloss::synthetic benchmark::benchmark)
if(TARGET geomloss::trainers)  # the PoseNet side of the comparison
  target_link_libraries(localize_bench PRIVATE geomloss::trainers)
  target_compile_definitions(localize_bench PRIVATE GEOMLOSS_HAVE_TRAINERS)
endif()

# --- trainers: PoseNet training images/s, C++ step vs the same step in Python PyTorch -------
# compact (batch 64) and GoogLeNet (batch 16) at 224 on 2 threads; bench/python/train_step.py is the
# Python side (/usr/bin/python3, DataLoader); also the loss ops' share of the step.
if(TARGET geomloss::trainers AND TARGET geomloss::synthetic)
  geomloss_add_executable(train_step_bench SOURCES train_step_bench.cpp LIBS geomloss::trainers geomloss::synthetic benchmark::benchmark)
  target_compile_definitions(train_step_bench PRIVATE GEOMLOSS_PYTHON="/usr/bin/python3"
    GEOMLOSS_TRAIN_STEP_PY="${CMAKE_CURRENT_SOURCE_DIR}/python/train_step.py")
endif()

# --- trainers: data-parallel training on one machine -----------------------------------
# The same `geomloss train` run as 1 process x 2 threads and as 2 ranks x 1 thread (`geomloss
# launch`), compact (batch 64) and GoogLeNet (batch 16) at 224: images/s, and the gradient
# all-reduce's ms and bytes per step.
if(TARGET geomloss-torch AND TARGET geomloss::synthetic)
  geomloss_add_executable(distributed_train_bench SOURCES distributed_train_bench.cpp
                          LIBS geomloss::synthetic geomloss::util nlohmann_json::nlohmann_json benchmark::benchmark)
  target_compile_definitions(distributed_train_bench PRIVATE GEOMLOSS_BINARY="$<TARGET_FILE:geomloss>")
  add_dependencies(distributed_train_bench geomloss geomloss-torch)
endif()
