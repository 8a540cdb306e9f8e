// The maps whose model observations ARE features (point2D index = feature index): COLMAP's
// database.db, and Lowe key files laid out the same way (Dubrovnik 6K's, datasets/dubrovnik.h).
#include <stdexcept>
#include <unordered_map>

#include "geomloss/localizer/colmap_database.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/sfm/lowe_keys.h"

namespace geomloss::localizer {
namespace {

// Features of one training image, keypoint k for observation k.
using FeaturesOf = std::function<ImageFeatures(const sfm::Image&)>;

// `source` names the map ("database", "keys"); `origin(image)` names where an image's
// features came from in messages.
Map map_from_indexed_features(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                              const FeaturesOf& features, const std::string& source,
                              const std::function<std::string(const sfm::Image&)>& origin) {
  Map map;
  map.source = source;
  std::unordered_map<sfm::point3D_t, std::size_t> point_index;
  std::size_t observations = 0, mismatched = 0;
  for (std::size_t i = 0; i < train.size(); ++i) {
    const sfm::Image& image = scene.images.at(train[i]);
    const ImageFeatures f = features(image);
    if (f.pixels.size() != image.points2D.size()) {
      throw std::runtime_error(origin(image) + ": image '" + image.name + "' has " + std::to_string(f.pixels.size()) +
                               " keypoints but the model " + std::to_string(image.points2D.size()) +
                               " observations: the features belong to another reconstruction");
    }
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      const sfm::Point2D& obs = image.points2D[k];
      if (!obs.has_point3D()) continue;
      // The model holds the keypoints' own positions; anything else is another reconstruction.
      if ((f.pixels[k] - obs.xy).norm() > 1e-3) {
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
    throw std::runtime_error(origin(scene.images.at(train.front())) + ": " + std::to_string(mismatched) +
                             " observations lie elsewhere than their keypoints: the features belong to another "
                             "reconstruction");
  }
  map.index_images(train.size());
  map.counts = {{"observations", static_cast<double>(observations)},
                {"observations_off_keypoint", static_cast<double>(mismatched)}};
  return map;
}

}  // namespace

Map map_from_database(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                      const std::filesystem::path& database) {
  const ColmapDatabase db(database);
  return map_from_indexed_features(
      scene, train,
      [&](const sfm::Image& image) {
        DatabaseImageFeatures d = db.features(image.name);
        return ImageFeatures{std::move(d.keypoints), std::move(d.descriptors)};
      },
      "database", [&](const sfm::Image&) { return database.string(); });
}

Map map_from_key_files(const sfm::Scene& scene, const std::vector<sfm::image_t>& train,
                       const std::filesystem::path& keys_dir) {
  auto key_file = [&](const sfm::Image& image) {
    if (auto found = sfm::find_lowe_key_file(keys_dir, image.name)) return *found;
    std::filesystem::path expected = keys_dir / image.name;
    expected.replace_extension(".key.gz");
    throw sfm::FormatError(expected.string(), "no such key file (or .key) for training image '" + image.name + "'");
  };
  return map_from_indexed_features(
      scene, train, [&](const sfm::Image& image) { return load_key_features(key_file(image)); }, "keys",
      [&](const sfm::Image& image) { return key_file(image).string(); });
}

}  // namespace geomloss::localizer
