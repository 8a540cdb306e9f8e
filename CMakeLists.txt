cmake_minimum_required(VERSION 3.25)
project(geomloss VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GEOMLOSS_BUILD_TESTS "Build the gtest suite" ON)
option(GEOMLOSS_BUILD_BENCH "Build the Google Benchmark programs (`make bench` turns it on; CI builds them)" OFF)
option(GEOMLOSS_WITH_TORCH "Build the LibTorch ops (libgeomloss/torch) and the trainers" ON)
option(GEOMLOSS_BUILD_FUZZERS "Build libFuzzer targets (clang, ASan+UBSan)" OFF)
option(GEOMLOSS_UNITY_BUILD "Compile each library's files in batches (cmake/GeomlossTargets.cmake, geomloss_unity_build)" ON)
option(GEOMLOSS_BUILD_PYTHON "Build the Python package geomloss (python/; needs LibTorch and pybind11)" ON)
# Debian's interpreter: its python3-torch is the same 1.13 build as libtorch-dev (a pyenv python3
# on PATH has no torch). The Python module is built for it and the Python tests run with it.
set(GEOMLOSS_TORCH_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Python interpreter with torch: the Python package is built for it and tested with it")

# Every dependency, found once (Debian 12's packages; scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc features2d calib3d)
find_package(SQLite3 REQUIRED)
# gzip-compressed SIFT key files (sfm/lowe_keys.h), as Bundler and Dubrovnik 6K ship them.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
if(GEOMLOSS_WITH_TORCH)
  # Debian's libtorch-dev reports 1.13.0 in its config file although the package is 1.13.1.
  find_package(Torch 1.13 REQUIRED)
  # LibTorch's at::parallel_for templates compile into our own files and need -fopenmp to run
  # on more than one thread; Debian's LibTorch uses GCC's libgomp, which -fopenmp links.
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  if(GEOMLOSS_BUILD_PYTHON)
    set(Python3_EXECUTABLE ${GEOMLOSS_TORCH_PYTHON})
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.10 CONFIG REQUIRED)  # Debian's pybind11-dev
  endif()
  # Data-parallel training (trainers/src/distributed.cpp) builds c10d's ProcessGroupGloo, whose
  # header includes Gloo's (libgloo-dev). Without them `geomloss train` runs on one process only.
  find_package(Gloo CONFIG QUIET)
endif()
if(GEOMLOSS_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(GEOMLOSS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

include(cmake/GeomlossTargets.cmake)

# The modules, lowest layer first (docs/architecture.md).
add_subdirectory(libgeomloss)
add_subdirectory(sfm)
add_subdirectory(datasets)
add_subdirectory(synthetic)
add_subdirectory(trainers/settings)
if(GEOMLOSS_WITH_TORCH)
  add_subdirectory(trainers)
endif()
add_subdirectory(localizer)
add_subdirectory(evaluation)
add_subdirectory(experiments)
add_subdirectory(apps)
if(GEOMLOSS_WITH_TORCH AND GEOMLOSS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(GEOMLOSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOMLOSS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GEOMLOSS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# The CMake package, the documentation and the .deb (cmake --install, make package).
include(cmake/GeomlossPackage.cmake)
