// Pose errors in the label camera's axes (error_directions.h).
#include "geomloss/evaluation/error_directions.h"

#include "numbers.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "geomloss/quaternion.h"

namespace geomloss::evaluation {

namespace {
using detail::kNaN;
constexpr double kDegrees = 180.0 / 3.14159265358979323846;
}  // namespace

ErrorDirections error_directions(const PoseResult& r) {
  ErrorDirections d;
  if (!r.localized) {
    d.position.setConstant(kNaN);
    d.rotation_deg.setConstant(kNaN);
    return d;
  }
  double label[4], predicted[4];
  quaternion_normalize(r.label_q.data(), label);
  quaternion_normalize(r.predicted_q.data(), predicted);
  double R[9];
  quaternion_to_rotation_matrix(label, R);
  const Eigen::Vector3d delta = r.predicted_centre - r.label_centre;
  for (int i = 0; i < 3; ++i) d.position[i] = R[3 * i] * delta[0] + R[3 * i + 1] * delta[1] + R[3 * i + 2] * delta[2];
  // R(a) R(b) = R(a b) for Hamilton quaternions, so R_pred R_label^T = R(q_pred q_label*).
  double conjugate[4], relative[4];
  quaternion_conjugate(label, conjugate);
  quaternion_product(predicted, conjugate, relative);
  if (relative[0] < 0) {
    for (double& c : relative) c = -c;
  }
  const double s = std::sqrt(relative[1] * relative[1] + relative[2] * relative[2] + relative[3] * relative[3]);
  // angle / sin(angle / 2), with its limit 2 at s = 0.
  const double scale = s > 1e-12 ? 2 * std::atan2(s, relative[0]) / s : 2 / std::max(relative[0], 1e-300);
  for (int i = 0; i < 3; ++i) d.rotation_deg[i] = scale * relative[1 + i] * kDegrees;
  return d;
}

double pearson_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("pearson_correlation: the series differ in length");
  const std::size_t n = x.size();
  if (n < 3) return kNaN;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return kNaN;
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  if (!(sxx > 0) || !(syy > 0)) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

ErrorCorrelations error_correlations(const std::vector<PoseResult>& results) {
  std::vector<double> right, down, pitch, yaw;
  for (const PoseResult& r : results) {
    if (!r.localized) continue;
    const ErrorDirections d = error_directions(r);
    right.push_back(d.position[0]);
    down.push_back(d.position[1]);
    pitch.push_back(d.rotation_deg[0]);
    yaw.push_back(d.rotation_deg[1]);
  }
  return {pearson_correlation(right, yaw), pearson_correlation(down, pitch)};
}

}  // namespace geomloss::evaluation
