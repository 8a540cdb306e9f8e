// The reprojection error of a predicted pose: what the paper's reprojection loss (eq. 7)
// optimises, measured as a user would read it (docs/evaluation.md, "Reprojection error").
//
// For each scene point the image observes (every one: no subsampling, unlike training's
// --points-per-image), the Euclidean distance in pixels of the FULL image, at the image's own
// pinhole intrinsics (distortion ignored, as visibility.h), between its projection with the
// label pose and with the predicted pose. Unlike the training loss it is not clipped to a crop
// and not an L1 norm:
//   - a point behind the predicted camera (depth <= 0) counts as +inf for the median and is left
//     out of the mean (which is over the points in front of the predicted camera);
//   - in_view counts the points whose predicted projection is in front of the camera and inside
//     [0, width] x [0, height];
//   - an image with no point in view, or with no pose (a failed query), is a failure: mean and
//     median +inf;
//   - an image that observes no point (Dubrovnik's queries, a model without tracks), or whose
//     camera has no image size, has no reprojection error: visible == 0 and both values NaN
//     ("n/a" in per_image.csv).
// A point behind the LABEL camera (possible only in an inconsistent model) is not counted at all.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "geomloss/sfm/camera_models.h"

namespace geomloss::evaluation {

struct ReprojectionError {
  std::size_t visible = 0;  // the image's observed points in front of the label camera; 0: n/a
  std::size_t in_view = 0;  // of those, projected in front of and inside the predicted image
  // NaN when visible == 0 (the default: not available).
  double mean_px = std::numeric_limits<double>::quiet_NaN();
  double median_px = std::numeric_limits<double>::quiet_NaN();

  bool available() const { return visible > 0; }
  // No pose, or no point in view (mean and median are then +inf). An image with points in view
  // but more than half behind the predicted camera has an infinite median without failing.
  bool failed() const;
};

// The pose's reprojection error over `points` (world frame of the poses). The image size comes
// from `intrinsics` (not available when it is 0). `localized` false: a failed image (every point
// counted, none in view).
ReprojectionError reprojection_error(const std::vector<Eigen::Vector3d>& points,
                                     const sfm::PinholeIntrinsics& intrinsics, bool localized,
                                     const Eigen::Vector3d& predicted_centre, const Eigen::Vector4d& predicted_q,
                                     const Eigen::Vector3d& label_centre, const Eigen::Vector4d& label_q);

}  // namespace geomloss::evaluation
