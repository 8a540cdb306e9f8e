// The baseline from Lowe key files against the baseline from the photos, on real SIFT: a
// synthetic street rendered, OpenCV SIFT written as the Dubrovnik 6K distribution writes its
// keys (geomloss/testing/miniatures.h), imported twice (with the photos; with the keys alone) and
// localised both ways. Also the key-file map's errors on hand-made files.
#include <gtest/gtest.h>

#include <iostream>
#include <limits>

#include "geomloss/datasets/importers.h"
#include "geomloss/experiments/reference_predictors.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/quaternion.h"
#include "geomloss/testing/miniatures.h"

namespace geomloss {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

datasets::Dataset import_dubrovnik(const fs::path& root, const fs::path& images, const fs::path& out) {
  datasets::ImportOptions o;
  o.format = datasets::SourceFormat::kDubrovnik;
  o.input = root;
  o.images = images;
  const datasets::ImportedScene in = datasets::import_scene(o);
  datasets::write_dataset(out, in.scene, in.split.train, in.split.test, in.metadata);
  return datasets::read_dataset(out);
}

TEST(LocalizerKeys, KeysLocaliseAsThePhotosDo) {
  TempDir tmp("localizer_keys");
  const testing::SfmMiniature m = testing::render_sfm_miniature(tmp.path() / "render");
  std::cout << m.tracks.size() << " tracks over " << m.images.size() << " images\n";
  ASSERT_GT(m.tracks.size(), 200u);
  const fs::path root = tmp.path() / "Dubrovnik6K";
  testing::write_dubrovnik(m, root, root / "images");

  const datasets::Dataset photos = import_dubrovnik(root, root / "images", tmp.path() / "with-photos");
  const datasets::Dataset keys = import_dubrovnik(root, {}, tmp.path() / "keys-only");
  ASSERT_EQ(photos.test.size(), 6u);
  // Without photos beside the lists the baseline takes the key files, with them the photos.
  experiments::BaselineOptions auto_source;
  EXPECT_EQ(experiments::resolve_map_source(auto_source, keys), experiments::MapSource::kKeys);
  EXPECT_EQ(experiments::resolve_map_source(auto_source, photos), experiments::MapSource::kKeypoints);
  // The keys' principal point is the photos' centre.
  for (const auto& [id, camera] : keys.scene.cameras) {
    EXPECT_NEAR(camera.params[1], 160, 1e-3);
    EXPECT_NEAR(camera.params[2], 120, 1e-3);
  }

  auto label_of = [&](const std::string& name) -> const sfm::Image& {
    for (const auto& [id, image] : keys.scene.images) {
      if (image.name == name) return image;
    }
    throw std::runtime_error("no image " + name);
  };

  // One map (the key files'), the queries' features from the photos or from their key files:
  // the same SIFT to Lowe's 2 decimals, so the same poses.
  const localizer::Localizer on_keys(localizer::index_map(localizer::map_from_key_files(keys.scene, keys.train, keys.keys_path())));
  std::size_t same = 0;
  for (sfm::image_t id : keys.test) {
    const sfm::Image& image = keys.scene.images.at(id);
    const sfm::Camera& camera = keys.scene.cameras.at(image.camera_id);
    const localizer::Localization from_photo = on_keys.localize_file(root / "images" / image.name, camera);
    const localizer::Localization from_keys =
        on_keys.localize_key_file(*sfm::find_lowe_key_file(keys.keys_path(), image.name), camera);
    EXPECT_EQ(from_photo.features, from_keys.features) << image.name;
    ASSERT_EQ(from_photo.localized, from_keys.localized) << image.name;
    if (!from_keys.localized) continue;
    const double dc = (from_photo.centre - from_keys.centre).norm();
    const double dq = quaternion_angle_deg(from_photo.q.data(), from_keys.q.data());
    std::cout << image.name << ": query from the key file vs from the photo: " << dc << " m, " << dq << " deg ("
              << from_keys.inliers << " and " << from_photo.inliers << " inliers)\n";
    EXPECT_LT(dc, 0.01) << image.name;
    EXPECT_LT(dq, 0.05) << image.name;
    ++same;
  }
  EXPECT_GE(same, 5u);

  // The whole baseline both ways (`geomloss localize`'s choice of source): the photos' map takes
  // every SIFT keypoint within 1.5 px of an observation, the keys' exactly the observed key,
  // so the maps differ a little; the same images localise, to the same accuracy.
  const experiments::BaselineRun a = experiments::run_baseline(photos, "test", auto_source);
  const experiments::BaselineRun b = experiments::run_baseline(keys, "test", auto_source);
  EXPECT_EQ(a.settings["map"], "keypoints");
  EXPECT_EQ(b.settings["map"], "keys");
  EXPECT_EQ(b.settings["query_features"], "key files (every key)");
  ASSERT_EQ(a.predictions.size(), b.predictions.size());
  std::size_t both = 0;
  for (std::size_t i = 0; i < a.predictions.size(); ++i) {
    const auto& pa = a.predictions[i];
    const auto& pb = b.predictions[i];
    ASSERT_EQ(pa.image, pb.image);
    EXPECT_EQ(pa.localized, pb.localized) << pa.image;
    if (!pa.localized || !pb.localized) continue;
    const sfm::Image& label = label_of(pa.image);
    const double dc = (pa.centre - pb.centre).norm();
    const double dq = quaternion_angle_deg(pa.q.data(), pb.q.data());
    const double ea = (pa.centre - label.centre()).norm(), eb = (pb.centre - label.centre()).norm();
    std::cout << pa.image << ": baseline from keys vs from photos " << dc << " m, " << dq << " deg; errors " << eb
              << " m (keys), " << ea << " m (photos)\n";
    EXPECT_LT(dc, 0.5) << pa.image;
    EXPECT_LT(dq, 1.0) << pa.image;
    EXPECT_LT(eb, 2.0) << pa.image;
    ++both;
  }
  EXPECT_GE(both, 5u);
}

TEST(LocalizerKeys, AKeyFileOfAnotherModelIsRejected) {
  TempDir tmp("localizer_keys");
  sfm::Scene scene;
  sfm::Camera camera;
  camera.id = 1;
  camera.model = sfm::CameraModelId::kSimplePinhole;
  camera.params = {100, 50, 50};
  scene.cameras[1] = camera;
  sfm::Image image;
  image.id = 1;
  image.camera_id = 1;
  image.name = "db/a.jpg";
  image.points2D.resize(2);
  image.points2D[0].xy = {10.5, 20.5};
  image.points2D[0].point3D_id = 1;
  image.points2D[1].xy = {30.5, 40.5};
  image.points2D[1].point3D_id = 1;
  scene.images[1] = image;
  sfm::Point3D p;
  p.id = 1;
  p.track = {{1, 0}, {1, 1}};
  scene.points3D[1] = p;
  auto key_file = [](const std::vector<std::pair<double, double>>& rc) {
    sfm::LoweKeyFile f;
    for (const auto& [row, col] : rc) {
      f.keys.push_back({row, col, 1, 0});
      f.descriptors.insert(f.descriptors.end(), 128, 7);
    }
    return sfm::format_lowe_keys(f);
  };
  // The keys at the observations (row 20, col 10 is the pixel (10.5, 20.5)): a map of one point, two descriptors.
  testing::write_file(tmp.path() / "db" / "a.key", key_file({{20, 10}, {40, 30}}));
  const localizer::Map map = localizer::map_from_key_files(scene, {1}, tmp.path());
  EXPECT_EQ(map.points.size(), 1u);
  EXPECT_EQ(map.descriptors.rows, 2);
  EXPECT_EQ(map.source, "keys");
  // Three keys for two observations; keys elsewhere; no key file.
  testing::write_file(tmp.path() / "db" / "a.key", key_file({{20, 10}, {40, 30}, {1, 1}}));
  EXPECT_THROW(localizer::map_from_key_files(scene, {1}, tmp.path()), std::runtime_error);
  testing::write_file(tmp.path() / "db" / "a.key", key_file({{21, 10}, {41, 30}}));
  try {
    localizer::map_from_key_files(scene, {1}, tmp.path());
    FAIL() << "keys off their observations were taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a.key: 2 observations lie elsewhere than their keypoints"), std::string::npos)
        << e.what();
  }
  fs::remove(tmp.path() / "db" / "a.key");
  try {
    localizer::map_from_key_files(scene, {1}, tmp.path());
    FAIL() << "a missing key file was not noticed";
  } catch (const sfm::FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("a.key.gz: no such key file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geomloss
