// Internal: 3-D points and their visibility from depth maps, for sources whose geometry is depth
// rather than an SfM model (7-Scenes, kapture with records_depth.txt). One algorithm for both:
//
// Points: every pixel_stride-th valid pixel (rows and columns) of each geometry depth map is
// back-projected to the world (pixel centres at (u + 0.5, v + 0.5), as COLMAP's); samples are
// pooled in a voxel grid (cells floor(g / voxel_size)), one point per cell with at least
// min_voxel_samples samples, at their mean, coloured by the mean colour of the map's colour image
// at the same (scaled) pixel index. Ids 1.. in cell order (x, then y, then z); maps are read in
// parallel in chunks and merged in map order, so the result does not depend on the threads.
//
// Visibility: a point is observed in an image when it projects inside the image in front of the
// camera AND agrees with the image's depth map, |z_d - d| <= depth_tolerance, where z_d is its
// depth in the map's sensor and d the map's value at the pixel it projects to there. An image
// without a depth map observes nothing. At most max_observations_per_image are kept per image,
// chosen by visibility_rank (visibility.h); observation pixels are the projections.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "geomloss/datasets/depth_options.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::datasets::detail {

// One depth map: its sensor's pose (world to sensor, as an Image's), pinhole and size, and how to
// read it and (optionally) the colour image taken with it.
struct DepthMap {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world to sensor
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  // CV_64FC1 of height x width, metres; a value <= 0 or not finite is no depth.
  std::function<cv::Mat()> read;
  // CV_8UC3 (BGR), any size, or an empty Mat; may be left empty (no colours).
  std::function<cv::Mat()> read_colour;
};

// An image of the scene and the index of its depth map in the maps (none: no observations).
struct DepthObserver {
  sfm::image_t image_id = sfm::kInvalidImageId;
  std::optional<std::size_t> depth_map;
};

struct DepthGeometryCounts {
  std::uint64_t sparse_cells = 0;   // voxels with fewer than min_voxel_samples samples
  std::uint64_t unobserved = 0;     // voxel points no image observes (left out of the scene)
  std::uint64_t capped_images = 0;  // images that saw more points than max_observations_per_image
};

// Points from maps[geometry[...]] observed by the observers (their images' cameras must have a
// pinhole part), added to the scene as points3D with tracks and the images' points2D, images in
// observer order. Points no image observes are not added. frame_stride and colour are the caller's
// (which maps are geometry, whether they have read_colour).
DepthGeometryCounts add_depth_geometry(const std::vector<DepthMap>& maps, const std::vector<std::size_t>& geometry,
                                       const std::vector<DepthObserver>& observers,
                                       const DepthGeometryOptions& options, sfm::Scene* scene);

}  // namespace geomloss::datasets::detail
