// The baseline on real COLMAP reconstructions ($GEOMLOSS_REALDATA): every image is localised
// from its photo against a map built from the OTHER images' observations only (leave-one-out)
// and must land within 1 % of the scene extent and 1 degree of COLMAP's own pose for it.
// kermit and et map descriptors from COLMAP's database.db; sacre-coeur has none, so its map
// takes OpenCV SIFT at the observations' positions. Scene extent: the median distance of the
// model's points from the mean camera centre (model units).
#include <algorithm>
#include <iostream>

#include <gtest/gtest.h>

#include "geomloss/testing/scenes.h"
#include "geomloss/localizer/localizer.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/quaternion.h"
#include "geomloss/sfm/colmap_io.h"

namespace gl = geomloss::localizer;
namespace sfm = geomloss::sfm;
namespace fs = std::filesystem;

namespace {

double scene_extent(const sfm::Scene& scene) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& [id, im] : scene.images) mean += im.centre() / static_cast<double>(scene.images.size());
  std::vector<double> d;
  for (const auto& [id, p] : scene.points3D) d.push_back((p.xyz - mean).norm());
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

void leave_one_out(const fs::path& model, const fs::path& photos, const fs::path& database,
                   double position_fraction, double rotation_deg) {
  const sfm::Scene scene = sfm::read_colmap_model(model);
  const double extent = scene_extent(scene);
  const gl::ImagePathFn photo = [&](const sfm::Image& im) { return photos / fs::path(im.name).filename(); };
  std::size_t within = 0;
  // The map of all images once; each query then drops its own image's descriptors.
  std::vector<sfm::image_t> all;
  for (const auto& [id, im] : scene.images) all.push_back(id);
  const gl::Map full = database.empty() ? gl::map_from_keypoints(scene, all, photo)
                                        : gl::map_from_database(scene, all, database);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const sfm::Image& query = scene.images.at(all[k]);
    gl::Map map = gl::map_without_image(full, k);
    for (std::size_t r = 0; r < map.descriptor_image.size(); ++r) ASSERT_NE(map.descriptor_image[r], k);
    const std::size_t points = map.points.size();
    const gl::Localizer localizer(gl::index_map(std::move(map)));
    const gl::Localization r = localizer.localize_file(photo(query), scene.cameras.at(query.camera_id));
    double dx = std::numeric_limits<double>::infinity(), dq = dx;
    if (r.localized) {
      dx = (r.centre - query.centre()).norm();
      dq = geomloss::quaternion_angle_deg(r.q.data(), query.q.data());
    }
    const bool ok = dx <= position_fraction * extent && dq <= rotation_deg;
    within += ok ? 1 : 0;
    std::cout << query.name << ": map of " << points << " points; "
              << (r.localized ? "" : "FAILED (" + r.failure + ") ") << "dx " << dx << " (" << 100 * dx / extent
              << " % of extent " << extent << "), dq " << dq << " deg, " << r.inliers << " inliers\n";
    EXPECT_TRUE(ok) << query.name;
  }
  std::cout << within << " of " << scene.images.size() << " images within " << 100 * position_fraction
            << " % of the extent and " << rotation_deg << " deg\n";
}

TEST(LocalizerRealdata, KermitLeaveOneOutAgainstColmapWithDatabaseDescriptors) {
  REQUIRE_REALDATA("colmap-kermit");
  leave_one_out(set / "bin", set.parent_path() / "bundler-kermit" / "images", set / "database.db", 0.01, 1.0);
}

TEST(LocalizerRealdata, EtLeaveOneOutAgainstColmapWithDatabaseDescriptors) {
  REQUIRE_REALDATA("colmap-et");
  leave_one_out(set / "bin", set.parent_path() / "photos-et", set / "database.db", 0.01, 1.0);
}

TEST(LocalizerRealdata, SacreCoeurLeaveOneOutAgainstColmapWithSiftAtObservations) {
  REQUIRE_REALDATA("colmap-sacre-coeur");
  leave_one_out(set / "bin", set.parent_path() / "photos-sacre-coeur", {}, 0.01, 1.0);
}

}  // namespace
