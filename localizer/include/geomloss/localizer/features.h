// Local features of one image for the structure-based baseline: OpenCV SIFT keypoints with
// RootSIFT descriptors on COLMAP's scale, so that descriptors read from a COLMAP database.db
// and descriptors computed here live in one space and compare with one L2 distance.
//
// Pixels follow the scene model's convention (docs/formats.md): the centre of the top-left
// pixel is (0.5, 0.5). OpenCV puts it at (0, 0), so detect_sift adds 0.5 to every keypoint.
#pragma once

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/sfm/lowe_keys.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::localizer {

inline constexpr int kDescriptorSize = 128;

// Squared Euclidean distance of two descriptors of kDescriptorSize floats.
inline float descriptor_squared_distance(const float* a, const float* b) {
  float s = 0;
  for (int i = 0; i < kDescriptorSize; ++i) {
    const float d = a[i] - b[i];
    s += d * d;
  }
  return s;
}

// The nearest and second-nearest of a set of candidates by squared descriptor distance, for
// Lowe's ratio test. A candidate offered again while it is the nearest only lowers the nearest
// distance (a 3-D point with several descriptors must not fail its own ratio test).
struct TwoNearest {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  float best = std::numeric_limits<float>::infinity();
  float second = std::numeric_limits<float>::infinity();
  std::size_t nearest = kNone;

  void offer(std::size_t candidate, float squared_distance) {
    if (candidate == nearest) {
      best = std::min(best, squared_distance);
    } else if (squared_distance < best) {
      second = best;
      best = squared_distance;
      nearest = candidate;
    } else if (squared_distance < second) {
      second = squared_distance;
    }
  }
  // Two candidates at least, and the nearest below ratio^2 times the second (squared ratio).
  bool passes_ratio(float ratio_squared) const {
    return second < std::numeric_limits<float>::infinity() && best < ratio_squared * second;
  }
};

struct SiftOptions {
  int max_features = 4000;            // the strongest responses are kept (0: all)
  double contrast_threshold = 0.04;   // OpenCV's default
  double edge_threshold = 10;
  double sigma = 1.6;
};

struct ImageFeatures {
  std::vector<Eigen::Vector2d> pixels;  // distorted pixels, scene-model convention
  cv::Mat descriptors;                  // CV_32F, one row of 128 per pixel, RootSIFT x 512
};

// SIFT on an 8-bit grey image. An empty or blank image gives no features (not an error).
ImageFeatures detect_sift(const cv::Mat& gray, const SiftOptions& options = {});

// COLMAP's descriptor normalisation (FeatureDescriptors "L1_ROOT" then
// FeatureDescriptorsToUnsignedByte): L1-normalise, square-root each element, scale by 512,
// round, clamp to 255. Input: CV_32F rows of raw SIFT (OpenCV's); output CV_32F.
cv::Mat to_colmap_root_sift(const cv::Mat& sift);

// The keys of a Lowe key file (sfm/lowe_keys.h) as the baseline's features: each key at its
// scene-model pixel (col + 0.5, row + 0.5), its descriptor (Lowe's integers, raw SIFT as OpenCV
// computes it) normalised by to_colmap_root_sift, so keys and photos' SIFT compare alike.
// std::invalid_argument unless the file has 128-value descriptors.
ImageFeatures features_from_keys(const sfm::LoweKeyFile& keys);
// read_lowe_keys + features_from_keys; sfm::FormatError naming the file.
ImageFeatures load_key_features(const std::filesystem::path& key_file);

// The image of `camera` as 8-bit grey, read as stored (datasets/image_files.h). sfm::FormatError
// naming the file when it cannot be read or decoded, is truncated, or is not the camera's size.
cv::Mat load_gray(const std::filesystem::path& path, const sfm::Camera& camera);

}  // namespace geomloss::localizer
