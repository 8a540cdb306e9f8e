// Where a pose's error goes, in the label camera's own axes (x right, y down, z forward, as
// COLMAP): docs/evaluation.md, "Where the errors go". A reprojection loss can trade a sideways
// translation for a yaw that moves the image points back (for a point at depth Z, moving the
// camera right by d shifts it left by f d / Z, and a yaw of d / Z shifts it right again); the
// correlation of the two over the test images shows whether a method does.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "geomloss/evaluation/results.h"

namespace geomloss::evaluation {

struct ErrorDirections {
  // R_label (c_pred - c_label): (right, down, forward), in the dataset's units.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  // The rotation vector of R_pred R_label^T in degrees, split by the label camera's axes:
  // (pitch about x, yaw about y, roll about z). Its norm is rotation_error_deg.
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
};

// NaN components when the result has no pose (a failed image).
ErrorDirections error_directions(const PoseResult& result);

// Pearson's correlation of paired values; NaN for fewer than 3 pairs, a non-finite value, or
// a constant series. std::invalid_argument when the lengths differ.
double pearson_correlation(const std::vector<double>& x, const std::vector<double>& y);

// Over the localized results: corr(right, yaw) and corr(down, pitch) (NaN where undefined).
struct ErrorCorrelations {
  double right_yaw = 0, down_pitch = 0;
};
ErrorCorrelations error_correlations(const std::vector<PoseResult>& results);

}  // namespace geomloss::evaluation
