#include <stdexcept>
#include <unordered_map>

#include "geomloss/localizer/colmap_database.h"
#include "geomloss/localizer/map_builders.h"

namespace geomloss::localizer {

Map map_from_database(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                      const std::filesystem::path& database) {
  const ColmapDatabase db(database);
  Map map;
  map.source = "database";
  std::unordered_map<sfm::point3D_t, std::size_t> point_index;
  std::size_t observations = 0, mismatched = 0;
  for (std::size_t i = 0; i < train.size(); ++i) {
    const sfm::Image& image = scene.images.at(train[i]);
    const DatabaseImageFeatures f = db.features(image.name);
    if (f.keypoints.size() != image.points2D.size()) {
      throw std::runtime_error(database.string() + ": image '" + image.name + "' has " +
                               std::to_string(f.keypoints.size()) + " keypoints but the model " +
                               std::to_string(image.points2D.size()) +
                               " observations: the database belongs to another reconstruction");
    }
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      const sfm::Point2D& obs = image.points2D[k];
      if (!obs.has_point3D()) continue;
      // COLMAP copies keypoint positions into the model; anything else is another database.
      if ((f.keypoints[k] - obs.xy).norm() > 1e-3) {
        ++mismatched;
        continue;
      }
      auto [it, inserted] = point_index.try_emplace(obs.point3D_id, map.points.size());
      if (inserted) {
        MapPoint p;
        p.xyz = scene.points3D.at(obs.point3D_id).xyz;
        map.points.push_back(p);
      }
      map.add_descriptor(it->second, i, f.descriptors.ptr<float>(static_cast<int>(k)));
      ++observations;
    }
  }
  if (mismatched > 0 && mismatched * 10 > observations) {
    throw std::runtime_error(database.string() + ": " + std::to_string(mismatched) +
                             " observations lie elsewhere than their keypoints: the database "
                             "belongs to another reconstruction");
  }
  map.index_images(train.size());
  map.counts = {{"observations", static_cast<double>(observations)},
                {"observations_off_keypoint", static_cast<double>(mismatched)}};
  return map;
}

}  // namespace geomloss::localizer
