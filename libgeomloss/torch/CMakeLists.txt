# geomloss_torch: the LibTorch operators (TORCH_LIBRARY(geomloss, ...)), their C++ wrappers and
# the HomoscedasticWeighting module, in one shared library that C++ links and Python loads with
# torch.ops.load_library.
#
# Only ceres/jet.h is used from Ceres (header-only), so we take Ceres' include directories and
# not the Ceres::ceres target, which would also link glog/gflags, Threads, SuiteSparse, BLAS.
# at::parallel_for is a header template whose OpenMP backend is a `#pragma omp parallel`
# compiled into our own files: without -fopenmp it silently runs on one thread.
#
# kernels.cpp holds the Jet loops and includes no LibTorch (a fast compile); the other three
# files are the LibTorch ones.
get_target_property(GEOMLOSS_CERES_INCLUDE_DIRS Ceres::ceres INTERFACE_INCLUDE_DIRECTORIES)
geomloss_add_library(torch SHARED
  SOURCES src/kernels.cpp src/ops_cpu.cpp src/ops_autograd.cpp src/ops.cpp
  PUBLIC geomloss::core ${TORCH_LIBRARIES}
  PRIVATE Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src ${GEOMLOSS_CERES_INCLUDE_DIRS})
# The Jet loops: flags that change no value (no reassociation) but let GCC drop the Jets' zero
# derivative parts (x + 0 -> x needs -fno-signed-zeros; only the sign of an exact zero can
# differ) and the errno/trap bookkeeping: about 1.15x faster (bench/reprojection_op_bench).
# -ffp-contract=off keeps a * b + c unfused where FMA exists (GEOMLOSS_TORCH_KERNEL_ARCH), so
# the value of the Jet pass stays bit-identical to the plain float/double pass.
set_source_files_properties(src/kernels.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-fno-trapping-math;-fno-signed-zeros;-ffp-contract=off")

# Opt-in: compile the Jet loops for a newer instruction set, e.g.
# -DGEOMLOSS_TORCH_KERNEL_ARCH=native or x86-64-v3 (AVX2 + FMA): Eigen then keeps a
# Jet<float, 8>'s derivatives in one AVX register, about 1.5x faster loops
# (bench/reprojection_op_bench). The library then runs only on CPUs with that instruction set,
# so the default is empty (portable x86-64). Only kernels.cpp is affected; its interface
# (kernels.h) passes raw pointers, no Eigen types, so mixing instruction sets across the
# library's files is safe.
set(GEOMLOSS_TORCH_KERNEL_ARCH "" CACHE STRING
    "-march= value for libgeomloss/torch/src/kernels.cpp (empty: the compiler's default)")
if(GEOMLOSS_TORCH_KERNEL_ARCH)
  set_property(SOURCE src/kernels.cpp APPEND PROPERTY
               COMPILE_OPTIONS "-march=${GEOMLOSS_TORCH_KERNEL_ARCH}")
endif()
