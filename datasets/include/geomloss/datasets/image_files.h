// Reading the photos of a dataset exactly as its SfM model saw them. Every module that reads
// photos (the trainer, the localizer, the importers) decodes them here, so they all agree:
//
// - pixels as stored: an EXIF orientation tag is ignored, as COLMAP ignores it (its cameras,
//   poses and observations refer to the stored pixels; a rotated decode would be another image);
// - the decoded size must be the camera's: a mismatch is an error naming the file and both
//   sizes, never a silently rescaled or rotated sample;
// - a missing, unreadable, truncated or corrupt file is an error naming the file. A JPEG must
//   end with its end-of-image marker (libjpeg decodes a truncated file with grey rows and only
//   warns), a PNG with its IEND chunk.
//
// This header exposes OpenCV's cv::Mat: only modules that link OpenCV include it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "geomloss/sfm/scene.h"

namespace geomloss::datasets {

enum class ImageColour {
  kGray,     // 8-bit, one channel
  kBgr,      // 8-bit, three channels in OpenCV's order
  kAsStored  // the file's own depth and channels (16-bit depth maps)
};

// Width and height in pixels.
using ImageSize = std::pair<std::uint64_t, std::uint64_t>;

// Decodes `path` (see above). `expected`: the size the image must have (the camera's width and
// height); std::nullopt checks none. sfm::FormatError naming the file for every problem.
cv::Mat decode_image(const std::filesystem::path& path, ImageColour colour,
                     const std::optional<ImageSize>& expected = std::nullopt);

// The size a camera says its images have; std::nullopt when the model does not know it (a
// width or height of 0, as NVM and Bundler models imported without their images have).
inline std::optional<ImageSize> known_size(std::uint64_t width, std::uint64_t height) {
  if (width == 0 || height == 0) return std::nullopt;
  return ImageSize{width, height};
}
inline std::optional<ImageSize> camera_size(const sfm::Camera& camera) {
  return known_size(camera.width, camera.height);
}

// Decodes every named image of the scene under `dir` (decode_image: as stored, at its camera's
// size where the camera knows it) on `threads` threads (<= 0: all cores) and returns how many
// it decoded: all of them, or the first problem in name order is thrown (sfm::FormatError naming
// the file: missing, truncated, corrupt, or of another size than its camera).
// std::invalid_argument for a name that is not an image of the scene.
std::size_t check_image_files(const sfm::Scene& scene, const std::vector<std::string>& names,
                              const std::filesystem::path& dir, int threads = 0);

}  // namespace geomloss::datasets
