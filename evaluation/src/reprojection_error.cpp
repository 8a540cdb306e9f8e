// The reprojection error of a predicted pose (reprojection_error.h).
#include "geomloss/evaluation/reprojection_error.h"

#include "numbers.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "geomloss/evaluation/results.h"
#include "geomloss/projection.h"

namespace geomloss::evaluation {

namespace {
using detail::kInf;
}  // namespace

bool ReprojectionError::failed() const { return available() && in_view == 0; }

ReprojectionError reprojection_error(const std::vector<Eigen::Vector3d>& points,
                                     const sfm::PinholeIntrinsics& intrinsics, bool localized,
                                     const Eigen::Vector3d& predicted_centre, const Eigen::Vector4d& predicted_q,
                                     const Eigen::Vector3d& label_centre, const Eigen::Vector4d& label_q) {
  // Without an image size (a model that does not record it) "in view" has no meaning: n/a, as
  // for an image without observations (summary.json counts both).
  if (points.empty() || intrinsics.width == 0 || intrinsics.height == 0) return {};
  const PinholeIntrinsics K = intrinsics.pinhole();
  const ImageBounds image = ImageBounds::pixels(static_cast<double>(intrinsics.width),
                                                static_cast<double>(intrinsics.height));
  const WorldToCamera<double> label = world_to_camera(label_centre.data(), label_q.data());
  WorldToCamera<double> predicted{};
  if (localized) predicted = world_to_camera(predicted_centre.data(), predicted_q.data());
  constexpr double kMinDepth = 0;  // strictly in front
  ReprojectionError e;
  std::vector<double> distances;
  distances.reserve(points.size());
  double sum = 0;
  std::size_t in_front = 0;
  for (const Eigen::Vector3d& g : points) {
    double uv_label[2];
    if (!project_point(label, K, g.data(), kMinDepth, uv_label)) continue;
    ++e.visible;
    double uv[2];
    if (!localized || !project_point(predicted, K, g.data(), kMinDepth, uv)) {
      distances.push_back(kInf);
      continue;
    }
    const double d = std::hypot(uv[0] - uv_label[0], uv[1] - uv_label[1]);
    distances.push_back(d);
    sum += d;
    ++in_front;
    if (within_bounds(uv[0], uv[1], image, 0)) ++e.in_view;
  }
  if (e.visible == 0) return {};
  if (e.in_view == 0) {
    e.mean_px = e.median_px = kInf;
    return e;
  }
  e.mean_px = sum / static_cast<double>(in_front);
  e.median_px = median(std::move(distances));
  return e;
}

}  // namespace geomloss::evaluation
