// Pose errors and their summary (results.h).
#include <algorithm>

#include "numbers.h"
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geomloss/evaluation/error_directions.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/quaternion.h"

namespace geomloss::evaluation {

namespace {

using detail::kInf;

double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;  // one +inf makes the mean +inf, as the contract says
  return sum / static_cast<double>(values.size());
}

void check_pose(const PoseResult& r) {
  if (!r.localized) return;
  const bool finite = r.predicted_centre.allFinite() && r.label_centre.allFinite() &&
                      r.predicted_q.allFinite() && r.label_q.allFinite();
  if (!finite || !is_usable_quaternion(r.predicted_q.data()) || !is_usable_quaternion(r.label_q.data())) {
    throw std::invalid_argument("image '" + r.image +
                                "': a localized result needs finite centres and finite, "
                                "non-zero quaternions");
  }
}

}  // namespace

std::vector<Threshold> default_thresholds() {
  return {{0.25, 2}, {0.5, 5}, {2, 5}, {5, 10}, {10, 10}};
}

double position_error_m(const PoseResult& result) {
  if (!result.localized) return kInf;
  return (result.predicted_centre - result.label_centre).norm();
}

double rotation_error_deg(const PoseResult& result) {
  if (!result.localized) return kInf;
  const double* label = result.label_q.data();
  const double* predicted = result.predicted_q.data();
  return quaternion_angle_deg(label, predicted);
}

double median(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("median of no values");
  for (double v : values) {
    if (std::isnan(v)) throw std::invalid_argument("median: a value is NaN");
  }
  const std::size_t n = values.size();
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(values.begin(), middle, values.end());
  const double upper = *middle;
  if (n % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), middle);
  // (lower + upper) / 2 without overflow for huge values; inf stays inf.
  return lower == upper ? lower : lower + (upper - lower) / 2;
}

EvalSummary summarize(const std::vector<PoseResult>& results,
                      const std::vector<Threshold>& thresholds) {
  if (results.empty()) throw std::invalid_argument("summarize: no results to summarise");
  EvalSummary s;
  s.count = results.size();
  std::vector<double> position, rotation;
  position.reserve(results.size());
  rotation.reserve(results.size());
  for (const PoseResult& r : results) {
    check_pose(r);
    if (!r.localized) ++s.failed;
    position.push_back(position_error_m(r));
    rotation.push_back(rotation_error_deg(r));
  }
  s.median_position_m = median(position);
  s.median_rotation_deg = median(rotation);
  s.mean_position_m = mean(position);
  s.mean_rotation_deg = mean(rotation);
  for (const Threshold& t : thresholds) {
    std::size_t within = 0;
    for (std::size_t i = 0; i < position.size(); ++i) {
      if (position[i] < t.position_m && rotation[i] < t.rotation_deg) ++within;  // strict, as the paper
    }
    s.accuracy.emplace_back(t, static_cast<double>(within) / static_cast<double>(s.count));
  }
  std::vector<double> reprojection_median, reprojection_mean;
  std::size_t points = 0, in_view = 0;
  for (const PoseResult& r : results) {
    if (!r.reprojection.available()) continue;
    reprojection_median.push_back(r.reprojection.median_px);
    reprojection_mean.push_back(r.reprojection.mean_px);
    s.reprojection_failed += r.reprojection.failed() ? 1 : 0;
    points += r.reprojection.visible;
    in_view += r.reprojection.in_view;
  }
  s.reprojection_images = reprojection_median.size();
  if (s.reprojection_images > 0) {
    s.median_reprojection_px = median(reprojection_median);
    s.mean_reprojection_px = mean(reprojection_mean);
    s.points_in_view = static_cast<double>(in_view) / static_cast<double>(points);
  }
  const ErrorCorrelations c = error_correlations(results);
  s.correlation_right_yaw = c.right_yaw;
  s.correlation_down_pitch = c.down_pitch;
  return s;
}

}  // namespace geomloss::evaluation
