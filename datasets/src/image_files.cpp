#include "geomloss/datasets/image_files.h"

#include <fstream>
#include <exception>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/sfm/errors.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;

std::vector<unsigned char> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw sfm::FormatError(path.string(), fs::exists(path) ? "cannot open the image file" : "no such image file");
  }
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool starts_with(const std::vector<unsigned char>& b, std::initializer_list<unsigned char> prefix) {
  if (b.size() < prefix.size()) return false;
  std::size_t i = 0;
  for (unsigned char c : prefix) {
    if (b[i++] != c) return false;
  }
  return true;
}

// A JPEG's last marker must be its end of image (FF D9); zero or blank padding after it is
// allowed. In the
// entropy-coded data FF is always followed by 00 or a restart marker, so FF D9 is the marker.
void check_complete_jpeg(const std::vector<unsigned char>& b, const fs::path& path) {
  std::size_t end = b.size();
  while (end > 0 && (b[end - 1] == 0x00 || b[end - 1] == '\n' || b[end - 1] == '\r' || b[end - 1] == ' ')) --end;
  if (end < 4 || b[end - 2] != 0xFF || b[end - 1] != 0xD9) {
    throw sfm::FormatError(path.string(), sfm::FormatError::Where::kByteOffset, b.size(),
                           "the JPEG ends without its end-of-image marker (FF D9): the file is truncated");
  }
}

// A PNG's last chunk must be IEND (its 4-byte type then a 4-byte CRC).
void check_complete_png(const std::vector<unsigned char>& b, const fs::path& path) {
  static const unsigned char iend[] = {'I', 'E', 'N', 'D'};
  const bool ok = b.size() >= 20 && std::equal(std::begin(iend), std::end(iend), b.end() - 8);
  if (!ok) {
    throw sfm::FormatError(path.string(), sfm::FormatError::Where::kByteOffset, b.size(),
                           "the PNG ends without its IEND chunk: the file is truncated");
  }
}

}  // namespace

cv::Mat decode_image(const fs::path& path, ImageColour colour, const std::optional<ImageSize>& expected) {
  const std::vector<unsigned char> bytes = read_bytes(path);
  if (starts_with(bytes, {0xFF, 0xD8, 0xFF})) check_complete_jpeg(bytes, path);
  if (starts_with(bytes, {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'})) check_complete_png(bytes, path);
  int flags = cv::IMREAD_IGNORE_ORIENTATION;
  switch (colour) {
    case ImageColour::kGray: flags |= cv::IMREAD_GRAYSCALE; break;
    case ImageColour::kBgr: flags |= cv::IMREAD_COLOR; break;
    case ImageColour::kAsStored: flags |= cv::IMREAD_UNCHANGED; break;
  }
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw sfm::FormatError(path.string(), std::string("cannot decode the image: ") + e.what());
  }
  if (image.empty()) {
    throw sfm::FormatError(path.string(), "cannot decode the image (not a format OpenCV decodes, or corrupt)");
  }
  if (expected && (static_cast<std::uint64_t>(image.cols) != expected->first ||
                   static_cast<std::uint64_t>(image.rows) != expected->second)) {
    throw sfm::FormatError(path.string(),
                           fmt::format("the image is {} x {} pixels as stored, but its camera is {} x {} (images are "
                                       "read as stored: EXIF orientation is ignored, as COLMAP does)",
                                       image.cols, image.rows, expected->first, expected->second));
  }
  return image;
}

std::size_t check_image_files(const sfm::Scene& scene, const std::vector<std::string>& names, const fs::path& dir,
                              int threads) {
  std::unordered_map<std::string, const sfm::Image*> by_name;
  for (const auto& [id, image] : scene.images) by_name.emplace(image.name, &image);
  std::vector<const sfm::Image*> images;
  for (const std::string& name : names) {
    const auto it = by_name.find(name);
    if (it == by_name.end()) throw std::invalid_argument("check_image_files: '" + name + "' is not an image of the scene");
    images.push_back(it->second);
  }
  // Every image is tried, so the problem reported is the first in the caller's order, whatever
  // the threads do.
  std::vector<std::exception_ptr> errors(images.size());
  util::parallel_for(images.size(), threads, [&](std::size_t i) {
    try {
      const sfm::Image& image = *images[i];
      decode_image(dir / image.name, ImageColour::kGray, camera_size(scene.cameras.at(image.camera_id)));
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return images.size();
}

}  // namespace geomloss::datasets
