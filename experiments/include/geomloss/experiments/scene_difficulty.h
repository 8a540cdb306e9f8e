// How far a dataset's test cameras are from its training cameras, so a reader sees how hard
// the regression is: the median distance from a test camera to its nearest training camera
// (also as a fraction of the training cameras' extent, the diagonal of their bounding box),
// and the median angle from a test camera's orientation to the closest training orientation.
#pragma once

#include <string>

#include "geomloss/datasets/dataset.h"

namespace geomloss::experiments {

struct SceneDifficulty {
  std::string fingerprint;
  double median_nearest_centre_m = 0;
  double training_extent_m = 0;
  double nearest_fraction_of_extent = 0;
  double median_nearest_angle_deg = 0;
  std::size_t train = 0, test = 0;
  std::string unit = "m";  // datasets::length_unit of the dataset ("units" without a scale)
};

// std::invalid_argument when either split is empty.
SceneDifficulty scene_difficulty(const datasets::Dataset& dataset);
std::string describe(const SceneDifficulty& d, const std::string& name);

}  // namespace geomloss::experiments
