#include "geomloss/experiments/scene_difficulty.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "geomloss/evaluation/results.h"
#include "geomloss/quaternion.h"

namespace geomloss::experiments {

SceneDifficulty scene_difficulty(const datasets::Dataset& dataset) {
  if (dataset.train.empty() || dataset.test.empty()) {
    throw std::invalid_argument(dataset.dir.string() + ": scene_difficulty needs training and test images");
  }
  SceneDifficulty d;
  d.fingerprint = datasets::dataset_fingerprint(dataset);
  d.train = dataset.train.size();
  d.test = dataset.test.size();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (sfm::image_t id : dataset.train) {
    const Eigen::Vector3d c = dataset.scene.images.at(id).centre();
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  d.training_extent_m = (hi - lo).norm();
  std::vector<double> distance, angle;
  for (sfm::image_t t : dataset.test) {
    const sfm::Image& test = dataset.scene.images.at(t);
    double best_d = std::numeric_limits<double>::infinity(), best_a = best_d;
    for (sfm::image_t id : dataset.train) {
      const sfm::Image& train = dataset.scene.images.at(id);
      best_d = std::min(best_d, (train.centre() - test.centre()).norm());
      best_a = std::min(best_a, quaternion_angle_deg(train.q.data(), test.q.data()));
    }
    distance.push_back(best_d);
    angle.push_back(best_a);
  }
  d.median_nearest_centre_m = evaluation::median(distance);
  d.median_nearest_angle_deg = evaluation::median(angle);
  d.unit = datasets::length_unit(dataset.metadata.units);
  d.nearest_fraction_of_extent = d.training_extent_m > 0 ? d.median_nearest_centre_m / d.training_extent_m : 0;
  return d;
}

std::string describe(const SceneDifficulty& d, const std::string& name) {
  return fmt::format(
      "{}: {} training and {} test images; a test camera is a median {:.3g} {} from its nearest training camera "
      "({:.1f} % of the training cameras' extent, {:.3g} {}), and a median {:.3g} deg from the closest training "
      "orientation (dataset fingerprint {}).",
      name, d.train, d.test, d.median_nearest_centre_m, d.unit, 100 * d.nearest_fraction_of_extent, d.training_extent_m,
      d.unit, d.median_nearest_angle_deg, d.fingerprint);
}

}  // namespace geomloss::experiments
