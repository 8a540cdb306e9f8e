#include "geomloss/localizer/features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/features2d.hpp>
#include "geomloss/datasets/image_files.h"
#include <opencv2/imgproc.hpp>

namespace geomloss::localizer {

cv::Mat to_colmap_root_sift(const cv::Mat& sift) {
  CV_Assert(sift.type() == CV_32F && (sift.empty() || sift.cols == kDescriptorSize));
  cv::Mat out(sift.rows, sift.cols, CV_32F);
  for (int r = 0; r < sift.rows; ++r) {
    const float* in = sift.ptr<float>(r);
    float* o = out.ptr<float>(r);
    double l1 = 0;
    for (int c = 0; c < sift.cols; ++c) l1 += std::abs(in[c]);
    const double inv = l1 > 0 ? 1.0 / l1 : 0.0;
    for (int c = 0; c < sift.cols; ++c) {
      const double v = std::round(512.0 * std::sqrt(std::abs(in[c]) * inv));
      o[c] = static_cast<float>(std::min(255.0, v));
    }
  }
  return out;
}

ImageFeatures detect_sift(const cv::Mat& gray, const SiftOptions& options) {
  CV_Assert(gray.empty() || gray.type() == CV_8UC1);
  ImageFeatures out;
  out.descriptors = cv::Mat(0, kDescriptorSize, CV_32F);
  if (gray.empty()) return out;
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold,
                                            options.edge_threshold, options.sigma);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat raw;
  sift->detectAndCompute(gray, cv::noArray(), keypoints, raw);
  if (keypoints.empty()) return out;
  out.descriptors = to_colmap_root_sift(raw);
  out.pixels.reserve(keypoints.size());
  // OpenCV's pixel centres are integers; the scene model's are at +0.5.
  for (const cv::KeyPoint& k : keypoints) out.pixels.emplace_back(k.pt.x + 0.5, k.pt.y + 0.5);
  return out;
}

ImageFeatures features_from_keys(const sfm::LoweKeyFile& keys) {
  if (keys.descriptor_length != static_cast<std::size_t>(kDescriptorSize) ||
      keys.descriptors.size() != keys.keys.size() * keys.descriptor_length) {
    throw std::invalid_argument("features_from_keys: expected " + std::to_string(kDescriptorSize) +
                                "-value SIFT descriptors for every key, got length " +
                                std::to_string(keys.descriptor_length));
  }
  ImageFeatures out;
  out.pixels.reserve(keys.keys.size());
  for (const sfm::LoweKey& k : keys.keys) out.pixels.push_back(k.pixel());
  cv::Mat raw(static_cast<int>(keys.keys.size()), kDescriptorSize, CV_32F);
  for (int r = 0; r < raw.rows; ++r) {
    float* row = raw.ptr<float>(r);
    for (int c = 0; c < kDescriptorSize; ++c) {
      row[c] = keys.descriptors[static_cast<std::size_t>(r) * kDescriptorSize + static_cast<std::size_t>(c)];
    }
  }
  out.descriptors = raw.rows == 0 ? cv::Mat(0, kDescriptorSize, CV_32F) : to_colmap_root_sift(raw);
  return out;
}

ImageFeatures load_key_features(const std::filesystem::path& key_file) {
  const sfm::LoweKeyFile keys = sfm::read_lowe_keys(key_file);
  if (keys.descriptor_length != static_cast<std::size_t>(kDescriptorSize)) {
    throw sfm::FormatError(key_file.string(), sfm::FormatError::Where::kLine, 1,
                           "descriptors of " + std::to_string(keys.descriptor_length) + " values; the baseline needs " +
                               "SIFT's " + std::to_string(kDescriptorSize));
  }
  return features_from_keys(keys);
}

cv::Mat load_gray(const std::filesystem::path& path, const sfm::Camera& camera) {
  return datasets::decode_image(path, datasets::ImageColour::kGray, datasets::camera_size(camera));
}

}  // namespace geomloss::localizer
