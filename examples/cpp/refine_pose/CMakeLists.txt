# A program of your own on an installed geomloss: read a COLMAP model with geomloss::sfm and
# refine a perturbed camera with the Ceres reprojection cost of geomloss::ceres.
#
#   cmake -S examples/cpp/refine_pose -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && build-example/refine_pose MODEL_DIR [IMAGE_NAME]
cmake_minimum_required(VERSION 3.16)
project(refine_pose_example LANGUAGES CXX)

find_package(geomloss 0.1 CONFIG REQUIRED)

add_executable(refine_pose refine_pose.cpp)
target_link_libraries(refine_pose PRIVATE geomloss::sfm geomloss::ceres)
