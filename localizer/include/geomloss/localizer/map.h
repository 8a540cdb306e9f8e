// The baseline's map: 3-D points of the scene with one SIFT descriptor per observation in a
// TRAINING image, and which training images see each point (for the active 3D-to-2D search).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/sfm/scene.h"

namespace geomloss::localizer {

struct MapPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // world frame of the scene model
  std::vector<std::size_t> images;                // indices into Map::image_points, sorted
};

struct Map {
  std::vector<MapPoint> points;
  cv::Mat descriptors;                      // CV_32F, RootSIFT on COLMAP's scale, one per row
  std::vector<std::size_t> descriptor_point;  // row -> index into points
  std::vector<std::size_t> descriptor_image;  // row -> the training image it was taken from
  // Per training image (in the order the builder was given), the points it sees.
  std::vector<std::vector<std::size_t>> image_points;
  // How the map was made, for the report and summary.json: e.g. "database", "keypoints",
  // "triangulated", and counts such as observations used and dropped.
  std::string source;
  std::vector<std::pair<std::string, double>> counts;

  // Appends a descriptor of `point` seen in training image `image` (and records the image
  // among the point's images).
  void add_descriptor(std::size_t point, std::size_t image, const float* descriptor);
  // Fills image_points from MapPoint::images (builders call it last).
  void index_images(std::size_t num_images);
};

// The map without what training image `image` contributed: its descriptors are removed, and
// so are points left without any (leave-one-out evaluation of a map built from all images).
// The image keeps its index, with no points.
Map map_without_image(const Map& map, std::size_t image);

}  // namespace geomloss::localizer
