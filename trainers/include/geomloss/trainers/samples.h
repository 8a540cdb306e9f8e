// The training samples of a dataset split: each image's file, its pose label in the
// dataset's centred frame (label centre = centre - frame_offset, the quaternion on the w >= 0
// hemisphere), its intrinsics and, for the reprojection loss, its visible points in the label
// frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/camera_models.h"

namespace geomloss::trainers {

struct PoseSample {
  std::string name;                  // image name in the dataset
  std::filesystem::path path;        // image file
  sfm::image_t image_id = 0;
  Eigen::Vector3d centre;            // label frame (centre - frame_offset)
  Eigen::Vector4d q;                 // unit, w >= 0
  sfm::PinholeIntrinsics intrinsics; // of the full image, from the model's camera
  std::vector<Eigen::Vector3f> points;  // visible points in the label frame (reprojection only)
  // Made with SampleOptions::with_points: the intrinsics are the camera's and `points` are all
  // it sees (possibly none), so its batches carry the reprojection inputs.
  bool with_points = false;
};

struct SampleOptions {
  bool with_points = false;
  std::size_t max_points_per_image = 512;  // 0: all (deterministic subsample, visibility.h)
  std::uint64_t seed = 0;
};

// The samples of one split ("train" or "test"), in list order. std::invalid_argument for an
// unknown split or an empty one.
std::vector<PoseSample> make_samples(const datasets::Dataset& dataset, const std::string& split,
                                     const SampleOptions& options = {});

}  // namespace geomloss::trainers
