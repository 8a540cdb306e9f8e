// The paper's reprojection loss (section 3.3.4, eq. (7)): for each scene point g the image sees,
// r = pi(x_pred, q_pred, g) - pi(x_label, q_label, g), and the loss is the mean of ||r||_g
// over the points that are used. A point is used when it lies in front of both cameras
// (depth > min_depth) and its predicted projection falls inside the image bounds plus a
// margin. Exclusion depends on the prediction only through a test, so derivatives treat
// the used set as fixed (the loss is piecewise smooth).
#pragma once

#include <cstdint>

#include "geomloss/norms.h"
#include "geomloss/projection.h"

namespace geomloss {

struct ReprojectionOptions {
  Norm norm = Norm::l1();
  double margin = 0;        // extra pixels allowed beyond the image bounds
  double min_depth = 1e-6;  // a point must have depth > min_depth in both cameras
};

// Residual of one point. Returns false (r unset) when the point is excluded.
template <typename T, typename L, typename G>
bool reprojection_residual(const WorldToCamera<T>& pred, const WorldToCamera<L>& label,
                           const PinholeIntrinsics& K, const ImageBounds& bounds, const G g[3],
                           const ReprojectionOptions& options, T r[2]) {
  L uv_label[2];
  if (!project_point(label, K, g, options.min_depth, uv_label)) return false;
  T uv_pred[2];
  if (!project_point(pred, K, g, options.min_depth, uv_pred)) return false;
  if (!within_bounds(value_of(uv_pred[0]), value_of(uv_pred[1]), bounds, options.margin)) {
    return false;
  }
  r[0] = uv_pred[0] - T(uv_label[0]);
  r[1] = uv_pred[1] - T(uv_label[1]);
  return true;
}

// One image's loss: mean over its used points (points is n x 3, row-major) of ||r||_g.
// Writes the number of used points to *used; with none used the loss is 0, never NaN.
template <typename T, typename L, typename G>
T image_reprojection_loss(const WorldToCamera<T>& pred, const WorldToCamera<L>& label,
                          const PinholeIntrinsics& K, const ImageBounds& bounds, const G* points,
                          std::int64_t n, const ReprojectionOptions& options,
                          std::int64_t* used) {
  T sum = T(0);
  std::int64_t count = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    T r[2];
    if (!reprojection_residual(pred, label, K, bounds, points + 3 * i, options, r)) continue;
    sum += options.norm(r, 2);
    ++count;
  }
  *used = count;
  if (count == 0) return T(0);
  return sum / T(static_cast<double>(count));
}

}  // namespace geomloss
