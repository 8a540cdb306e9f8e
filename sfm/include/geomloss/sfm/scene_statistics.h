// Summary numbers of a scene, defined as `colmap model_analyzer` (COLMAP 3.8) defines them,
// plus extents and per-image visibility. `geomloss inspect` prints them.
#pragma once

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/sfm/scene.h"

namespace geomloss::sfm {

struct Extent {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool empty = true;

  void add(const Eigen::Vector3d& p);
  Eigen::Vector3d size() const { return empty ? Eigen::Vector3d::Zero() : Eigen::Vector3d(max - min); }
};

struct SceneStatistics {
  std::size_t cameras = 0;
  std::size_t images = 0;
  // Every image in a COLMAP model file is registered; the count is kept separate for
  // formats that list unregistered images (Bundler).
  std::size_t registered_images = 0;
  std::size_t points = 0;
  std::size_t observations = 0;               // observations with a 3-D point
  double mean_track_length = 0;               // mean over points of the track length
  double mean_observations_per_image = 0;     // observations / registered images
  double mean_reprojection_error = 0;         // mean of the points' errors, those != -1
  Extent point_extent;                        // of the 3-D points
  Extent centre_extent;                       // of the camera centres
  // Observations with a 3-D point per registered image.
  std::size_t min_visible_per_image = 0;
  double median_visible_per_image = 0;
  std::size_t max_visible_per_image = 0;
};

SceneStatistics compute_statistics(const Scene& scene);

// The numbers derived from sums: with `s`'s counts (points, observations, registered images)
// set, fills the three means and the visible-per-image summary (`visible`: observations with
// a 3-D point of each registered image, any order). compute_statistics and the streaming
// passes all finish here, so their numbers agree bit for bit.
void finish_statistics(SceneStatistics& s, std::size_t track_sum, double error_sum, std::size_t errors,
                       std::vector<std::size_t> visible);

// compute_statistics(read_colmap(kBinary, ...)) without building the Scene: the three files
// are read record by record with the binary readers' own record parsers, the checks of
// check_consistency() are made on flat arrays of ids, and only the numbers are kept (about
// 12 bytes per observation instead of the Scene's ~75), which makes `geomloss inspect` on a
// large model several times faster. Returns std::nullopt for a model that read_colmap()
// would reject (which error that is, is read_colmap()'s business), and for streams that
// cannot seek (a pipe).
std::optional<SceneStatistics> try_colmap_binary_statistics(std::istream& cameras,
                                                            std::istream& images,
                                                            std::istream& points3D,
                                                            const std::string& folder = ".");
// try_colmap_binary_statistics(), and when it gives std::nullopt the streams are rewound
// and read by read_colmap(), so a bad model throws read_colmap()'s FormatError.
SceneStatistics compute_colmap_binary_statistics(std::istream& cameras, std::istream& images,
                                                 std::istream& points3D,
                                                 const std::string& folder = ".");
// The same for a model folder's cameras.bin, images.bin and points3D.bin (the errors of
// read_colmap_model(folder, ColmapFormat::kBinary) when they are missing or bad).
SceneStatistics compute_colmap_binary_statistics(const std::filesystem::path& folder);

}  // namespace geomloss::sfm
