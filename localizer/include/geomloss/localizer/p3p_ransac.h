// Camera pose from 2D-3D correspondences: RANSAC around OpenCV's minimal solver
// (cv::solveP3P, AP3P by default) with adaptive stopping. Pinhole pixels (camera_geometry.h
// undistorts first). Poses as everywhere in geomloss: centre and q (w, x, y, z), world to
// camera.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geomloss/projection.h"

namespace geomloss::localizer {

struct RansacOptions {
  double threshold_px = 4.0;       // inlier: reprojection error below this, point in front
  double confidence = 0.9999;      // stop when an all-inlier sample was drawn with this odds
  int min_iterations = 20;
  int max_iterations = 10000;
  bool ap3p = true;                // cv::SOLVEPNP_AP3P; false: cv::SOLVEPNP_P3P
  std::uint64_t seed = 1;
};

struct PoseEstimate {
  bool found = false;                       // some sample gave a pose with >= 3 inliers
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::array<double, 4> q = {1, 0, 0, 0};   // unit, w >= 0
  std::vector<std::size_t> inliers;         // indices into the correspondences
  int iterations = 0;
};

// The pose with the most inliers (ties: lower truncated squared error). Fewer than 3
// correspondences: found = false. std::invalid_argument when the sizes differ.
PoseEstimate ransac_p3p(const std::vector<Eigen::Vector2d>& pixels,
                        const std::vector<Eigen::Vector3d>& points, const PinholeIntrinsics& K,
                        const RansacOptions& options = {});

// The indices whose reprojection error under (centre, q) is below threshold_px, in front of
// the camera.
std::vector<std::size_t> pose_inliers(const std::vector<Eigen::Vector2d>& pixels,
                                      const std::vector<Eigen::Vector3d>& points,
                                      const PinholeIntrinsics& K, const Eigen::Vector3d& centre,
                                      const std::array<double, 4>& q, double threshold_px);

}  // namespace geomloss::localizer
