# Ceres adapter: AutoDiffCostFunction factories over the header-only core's functors, robust
# losses, and a pose refiner.
add_library(geomloss_ceres STATIC
  src/loss_functions.cpp
  src/pose_costs.cpp
  src/refine_pose.cpp)
target_include_directories(geomloss_ceres PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(geomloss_ceres PUBLIC geomloss_core Ceres::ceres)
target_compile_features(geomloss_ceres PUBLIC cxx_std_17)
target_compile_options(geomloss_ceres PRIVATE -Wall -Wextra)
