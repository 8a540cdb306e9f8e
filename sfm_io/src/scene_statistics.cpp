#include "geomloss/sfm/scene_statistics.h"

#include <algorithm>
#include <vector>

namespace geomloss::sfm {

void Extent::add(const Eigen::Vector3d& p) {
  if (empty) {
    min = max = p;
    empty = false;
    return;
  }
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

SceneStatistics compute_statistics(const Scene& scene) {
  SceneStatistics s;
  s.cameras = scene.cameras.size();
  s.images = scene.images.size();
  s.registered_images = scene.images.size();
  s.points = scene.points3D.size();

  std::vector<std::size_t> visible;
  visible.reserve(scene.images.size());
  for (const auto& [id, image] : scene.images) {
    visible.push_back(image.num_points3D());
    s.centre_extent.add(image.centre());
  }
  for (const std::size_t n : visible) s.observations += n;

  std::size_t track_sum = 0;
  double error_sum = 0;
  std::size_t errors = 0;
  for (const auto& [id, point] : scene.points3D) {
    track_sum += point.track.size();
    s.point_extent.add(point.xyz);
    if (point.error != -1) {  // COLMAP's "no error" marker
      error_sum += point.error;
      ++errors;
    }
  }
  if (s.points > 0) s.mean_track_length = static_cast<double>(track_sum) / s.points;
  if (s.registered_images > 0) {
    s.mean_observations_per_image = static_cast<double>(s.observations) / s.registered_images;
  }
  if (errors > 0) s.mean_reprojection_error = error_sum / errors;

  if (!visible.empty()) {
    std::sort(visible.begin(), visible.end());
    s.min_visible_per_image = visible.front();
    s.max_visible_per_image = visible.back();
    const std::size_t n = visible.size();
    s.median_visible_per_image =
        n % 2 == 1 ? static_cast<double>(visible[n / 2])
                   : 0.5 * (static_cast<double>(visible[n / 2 - 1]) + visible[n / 2]);
  }
  return s;
}

}  // namespace geomloss::sfm
