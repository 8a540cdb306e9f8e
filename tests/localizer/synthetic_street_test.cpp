// The baseline on a rendered street at 640 x 480 (every nuisance on): the map is triangulated
// from the training renders with their known poses; at least 90 % of the test images must be
// localised within 0.25 m and 2 degrees of their exact poses (the bar the baseline is held to).
#include <gtest/gtest.h>

#include "geomloss/quaternion.h"
#include "localizer_test_support.h"

namespace localizer_test {
namespace {

TEST(LocalizerSyntheticStreet, NinetyPercentWithinQuarterMetreAndTwoDegrees) {
  TempDir tmp("localizer_street");
  const datasets::Dataset dataset = write_small_street(tmp.path() / "street");

  auto t0 = std::chrono::steady_clock::now();
  gl::Map map = gl::map_by_triangulation(dataset.scene, dataset.train, dataset_image_path(dataset));
  std::cout << "map: " << map.points.size() << " points, " << map.descriptors.rows << " descriptors in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s;";
  for (const auto& [k, v] : map.counts) std::cout << " " << k << " " << v;
  std::cout << "\n";
  ASSERT_GT(map.points.size(), 1000u);
  t0 = std::chrono::steady_clock::now();
  const gl::Localizer localizer(gl::index_map(std::move(map)));
  std::cout << "vocabulary: " << localizer.index().vocabulary.size() << " words in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";

  std::size_t good = 0;
  const sfm::Camera& camera = dataset.scene.cameras.begin()->second;
  for (sfm::image_t id : dataset.test) {
    const sfm::Image& image = dataset.scene.images.at(id);
    const gl::Localization r = localizer.localize_file(dataset.images_path() / image.name, camera);
    double dx = std::numeric_limits<double>::infinity(), dq = dx;
    if (r.localized) {
      dx = (r.centre - image.centre()).norm();
      dq = geomloss::quaternion_angle_deg(r.q.data(), image.q.data());
    }
    const bool within = dx <= 0.25 && dq <= 2.0;
    good += within ? 1 : 0;
    std::cout << image.name << ": " << (r.localized ? "" : "FAILED " + r.failure + " ") << "dx " << dx
              << " m, dq " << dq << " deg, " << r.inliers << " inliers (" << r.correspondences << " + " << r.guided << " guided), "
              << r.times.total_ms << " ms (features " << r.times.features_ms << ", matching "
              << r.times.matching_ms << ", ransac " << r.times.ransac_ms << ", refinement "
              << r.times.refinement_ms << ")\n";
  }
  const double fraction = static_cast<double>(good) / static_cast<double>(dataset.test.size());
  std::cout << good << " of " << dataset.test.size() << " test images within 0.25 m and 2 deg\n";
  RecordProperty("fraction_within_0.25m_2deg", std::to_string(fraction));
  EXPECT_GE(fraction, 0.9);
}

}  // namespace
}  // namespace localizer_test
