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
option(GEOMLOSS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GEOMLOSS_WITH_TORCH "Build the LibTorch ops (libgeomloss/torch)" ON)
option(GEOMLOSS_BUILD_FUZZERS "Build libFuzzer targets (clang, ASan+UBSan)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
if(GEOMLOSS_WITH_TORCH)
  # Debian's libtorch-dev reports 1.13.0 in its config file although the package is 1.13.1.
  find_package(Torch 1.13 REQUIRED)
endif()

add_subdirectory(libgeomloss)
add_subdirectory(sfm_io)
add_subdirectory(sfm_io/synthetic)
add_subdirectory(apps)

if(GEOMLOSS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(GEOMLOSS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(GEOMLOSS_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
