// Exact equality of two SceneStatistics, for the targets that check a streaming statistics
// pass against compute_statistics on the Scene (both sum in the same order).
#pragma once

#include "geomloss/sfm/scene_statistics.h"

namespace geomloss::fuzz {

inline bool same_extent(const sfm::Extent& a, const sfm::Extent& b) {
  return a.empty == b.empty && a.min == b.min && a.max == b.max;
}

inline bool same_statistics(const sfm::SceneStatistics& a, const sfm::SceneStatistics& b) {
  return a.cameras == b.cameras && a.images == b.images && a.registered_images == b.registered_images &&
         a.points == b.points && a.observations == b.observations && a.mean_track_length == b.mean_track_length &&
         a.mean_observations_per_image == b.mean_observations_per_image &&
         a.mean_reprojection_error == b.mean_reprojection_error && same_extent(a.point_extent, b.point_extent) &&
         same_extent(a.centre_extent, b.centre_extent) && a.min_visible_per_image == b.min_visible_per_image &&
         a.median_visible_per_image == b.median_visible_per_image &&
         a.max_visible_per_image == b.max_visible_per_image;
}

}  // namespace geomloss::fuzz
