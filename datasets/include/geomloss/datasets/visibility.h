// Per-image visibility: which 3-D points an image sees, taken from the model's
// observations (Image::points2D with a point3D_id, mirrored by the points' tracks), with the
// image's pinhole intrinsics. The reprojection loss (paper eq. 7) projects these points.
//
// Every source expresses visibility this way: SfM models (COLMAP, NVM, Bundler, Cambridge)
// by their tracks, 7-Scenes by the depth-checked projections seven_scenes.h writes as
// observations. One function serves all.
//
// Intrinsics: fx, fy, cx, cy from SIMPLE_PINHOLE (f, cx, cy), PINHOLE (fx, fy, cx, cy),
// SIMPLE_RADIAL (f, cx, cy, k), RADIAL (f, cx, cy, k1, k2) and OPENCV (fx, fy, cx, cy, ...).
// DISTORTION IS IGNORED: the pinhole of a distorted camera differs from its true projection
// by the distortion term (ImageVisibility::distortion_ignored says when it is non-zero).
// Other models throw std::invalid_argument.
//
// Subsampling (max_points_per_image > 0): an image seeing more points keeps the
// max_points_per_image whose hash (splitmix64 of seed, image id, point id) is smallest. The
// subset depends only on (seed, image id, the point ids seen, the cap): not on the thread
// count, nor the order of observations; raising the cap only adds points.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::datasets {

struct ImageVisibility {
  sfm::image_t image_id = sfm::kInvalidImageId;
  std::string name;
  sfm::PinholeIntrinsics intrinsics;
  bool distortion_ignored = false;
  // Visible points in ascending id; xyz[i] (minus VisibilityOptions::frame_offset) and the
  // observed pixel xy[i] (the image's first observation of that point) belong to ids[i].
  std::vector<sfm::point3D_t> ids;
  std::vector<Eigen::Vector3d> xyz;
  std::vector<Eigen::Vector2d> xy;
  // Points the image sees before subsampling (distinct ids).
  std::size_t num_visible = 0;
};

struct VisibilityOptions {
  std::size_t max_points_per_image = 0;  // 0: keep all
  std::uint64_t seed = 0;
  unsigned num_threads = 0;              // 0: std::thread::hardware_concurrency()
  // Subtracted from every xyz: pass Dataset::metadata.frame_offset to get the label frame.
  Eigen::Vector3d frame_offset = Eigen::Vector3d::Zero();
};

// Visibility of `images` (in that order; empty: every image, ascending id). Throws
// std::invalid_argument for an unknown image id, an observation naming a point that is not
// in the scene, or a camera model without a pinhole part.
std::vector<ImageVisibility> compute_visibility(const sfm::Scene& scene,
                                                const std::vector<sfm::image_t>& images = {},
                                                const VisibilityOptions& options = {});

// The hash that ranks points for subsampling (exposed for tests and for the 7-Scenes
// observation cap, which uses the same rule).
std::uint64_t visibility_rank(std::uint64_t seed, std::uint64_t image_id, std::uint64_t point_id);

}  // namespace geomloss::datasets
