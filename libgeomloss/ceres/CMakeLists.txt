# Ceres adapter: AutoDiffCostFunction factories over the header-only core's functors, robust
# losses, and a pose refiner.
geomloss_add_library(ceres STATIC
  SOURCES src/loss_functions.cpp src/pose_costs.cpp src/refine_pose.cpp
  PUBLIC geomloss::core Ceres::ceres)
