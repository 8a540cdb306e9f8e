// Four ways to give the scene's 3-D points SIFT descriptors from the TRAINING images
// (docs/localizer.md says when each applies):
//   map_from_database      the model came from COLMAP: each observation's point2D index is the
//                          index of its keypoint in database.db, whose descriptor it takes.
//   map_from_key_files     the same with Lowe key files (Dubrovnik 6K as distributed: the
//                          importer lays each image's observations out one per key).
//   map_from_keypoints     the model came from another SfM tool whose observations are feature
//                          positions: SIFT is detected in each training image and every
//                          observation takes the descriptors of the keypoints within a radius.
//   map_by_triangulation   the model's points are not image features (synthetic scenes sample
//                          points on surfaces): new points are made by matching SIFT between
//                          neighbouring training images and triangulating with their KNOWN poses.
// Images not in `train` never contribute (the leave-one-out tests rely on it).
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include "geomloss/localizer/features.h"
#include "geomloss/localizer/map.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::localizer {

// Where the photo of a scene image is.
using ImagePathFn = std::function<std::filesystem::path(const sfm::Image&)>;

// Throws std::runtime_error naming the database when an image is missing from it or its
// keypoints disagree with the model's observations (the database belongs to another model).
Map map_from_database(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                      const std::filesystem::path& database);

// The key file of image NAME is sfm::find_lowe_key_file(keys_dir, NAME). Throws
// sfm::FormatError naming a missing or bad key file, std::runtime_error when an image's key
// count or positions disagree with its observations (the keys belong to another model).
Map map_from_key_files(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                       const std::filesystem::path& keys_dir);

struct KeypointMapOptions {
  SiftOptions sift;
  double radius_px = 1.5;  // an observation takes the keypoints this close to it
};
Map map_from_keypoints(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                       const ImagePathFn& image_path, const KeypointMapOptions& options = {});

struct TriangulationOptions {
  SiftOptions sift;
  int neighbours = 4;                 // each image is matched with its nearest training images
  double max_axis_angle_deg = 50;     // ... whose optical axes differ by at most this
  // ... and with the training images sharing the most model points with it (co-visibility
  // in the scene's tracks) among those at least wide_baseline x the median distance between
  // neighbouring training cameras away: walking cameras move along their viewing direction,
  // so near neighbours alone triangulate far points badly.
  int wide_neighbours = 4;
  double wide_baseline = 3.0;
  double ratio = 0.8;                 // Lowe's ratio test between the two images
  double epipolar_px = 1.5;           // Sampson distance to the known epipolar geometry
  double max_reprojection_px = 2.0;   // of the triangulated point, in every observation
  double min_angle_deg = 3.0;         // triangulation angle of the widest pair of rays
  int threads = 0;                    // SIFT of the training images (<= 0: all cores)
};
Map map_by_triangulation(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                         const ImagePathFn& image_path, const TriangulationOptions& options = {});

}  // namespace geomloss::localizer
