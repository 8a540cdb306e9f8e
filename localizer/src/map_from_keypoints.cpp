#include <algorithm>
#include <unordered_map>

#include "geomloss/localizer/map_builders.h"

namespace geomloss::localizer {

Map map_from_keypoints(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                       const ImagePathFn& image_path, const KeypointMapOptions& options) {
  Map map;
  map.source = "keypoints";
  std::unordered_map<sfm::point3D_t, std::size_t> point_index;
  std::size_t observations = 0, matched = 0, descriptors = 0;
  const double r2 = options.radius_px * options.radius_px;
  for (std::size_t i = 0; i < train.size(); ++i) {
    const sfm::Image& image = scene.images.at(train[i]);
    const ImageFeatures f = detect_sift(load_gray(image_path(image), scene.cameras.at(image.camera_id)), options.sift);
    // Keypoints sorted by x, so each observation scans only the ones within the radius in x.
    std::vector<std::size_t> by_x(f.pixels.size());
    for (std::size_t k = 0; k < by_x.size(); ++k) by_x[k] = k;
    std::sort(by_x.begin(), by_x.end(),
              [&](std::size_t a, std::size_t b) { return f.pixels[a].x() < f.pixels[b].x(); });
    for (const sfm::Point2D& obs : image.points2D) {
      if (!obs.has_point3D()) continue;
      ++observations;
      auto lo = std::lower_bound(by_x.begin(), by_x.end(), obs.xy.x() - options.radius_px,
                                 [&](std::size_t k, double x) { return f.pixels[k].x() < x; });
      bool any = false;
      for (auto it = lo; it != by_x.end() && f.pixels[*it].x() <= obs.xy.x() + options.radius_px; ++it) {
        if ((f.pixels[*it] - obs.xy).squaredNorm() > r2) continue;
        auto [pi, inserted] = point_index.try_emplace(obs.point3D_id, map.points.size());
        if (inserted) {
          MapPoint p;
          p.xyz = scene.points3D.at(obs.point3D_id).xyz;
          map.points.push_back(p);
        }
        map.add_descriptor(pi->second, i, f.descriptors.ptr<float>(static_cast<int>(*it)));
        ++descriptors;
        any = true;
      }
      matched += any ? 1 : 0;
    }
  }
  map.index_images(train.size());
  map.counts = {{"observations", static_cast<double>(observations)},
                {"observations_with_keypoint", static_cast<double>(matched)},
                {"descriptors", static_cast<double>(descriptors)}};
  return map;
}

}  // namespace geomloss::localizer
