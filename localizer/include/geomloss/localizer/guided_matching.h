// Pose-guided matching after RANSAC (an addition to Active Search, docs/localizer.md): the map
// points co-visible with the inliers are projected with the RANSAC pose and matched to the
// query features near their projection. Far points alone leave a lateral shift and a rotation
// nearly indistinguishable; the projected search also recovers the near points the
// vocabulary-prioritised search stopped before reaching.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/localizer/map.h"
#include "geomloss/projection.h"

namespace geomloss::localizer {

struct GuidedMatchOptions {
  bool enabled = true;
  double radius_px = 8;   // query features this close to the projection are candidates
  double ratio = 0.8;     // nearest vs second-nearest candidate (two are needed)
};

struct GuidedMatch {
  std::size_t feature = 0;
  std::size_t point = 0;
};

// `pixels`: the query's pinhole pixels; `seed_points`: map points already matched (their
// training images define the co-visible candidates). Width and height bound the projections.
std::vector<GuidedMatch> guided_matches(const Map& map, const std::vector<Eigen::Vector2d>& pixels,
                                        const cv::Mat& descriptors, const PinholeIntrinsics& K,
                                        double width, double height, const Eigen::Vector3d& centre,
                                        const std::array<double, 4>& q,
                                        const std::vector<std::size_t>& seed_points,
                                        const GuidedMatchOptions& options = {});

}  // namespace geomloss::localizer
