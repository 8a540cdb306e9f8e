// Keypoints and descriptors of COLMAP's database.db (SQLite, COLMAP 3.8 schema):
//   images(image_id, name, camera_id, ...)
//   keypoints(image_id, rows, cols, data)    data: rows x cols float32, x y first (cols 2, 4, 6)
//   descriptors(image_id, rows, cols, data)  data: rows x 128 uint8
// Keypoint pixels are in COLMAP's convention (top-left pixel centre (0.5, 0.5)), as the model.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

struct sqlite3;

namespace geomloss::localizer {

struct DatabaseImageFeatures {
  std::vector<Eigen::Vector2d> keypoints;
  cv::Mat descriptors;  // CV_32F rows x 128 (the uint8 values)
};

class ColmapDatabase {
 public:
  // Opens read-only. std::runtime_error naming the file when it cannot be opened or lacks the
  // tables.
  explicit ColmapDatabase(const std::filesystem::path& path);
  ~ColmapDatabase();
  ColmapDatabase(const ColmapDatabase&) = delete;
  ColmapDatabase& operator=(const ColmapDatabase&) = delete;

  // The features of the image of this name. std::runtime_error naming the file and the image
  // when it is missing or a blob's size disagrees with its rows and cols.
  DatabaseImageFeatures features(const std::string& image_name) const;

 private:
  std::filesystem::path path_;
  ::sqlite3* db_ = nullptr;
};

}  // namespace geomloss::localizer
