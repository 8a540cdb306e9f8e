// The streaming pass of `geomloss inspect` (try_colmap_binary_statistics) against the Scene
// path it replaces, compute_statistics(read_colmap(kBinary, ...)): it must accept exactly
// the models read_colmap accepts, with equal numbers, bit for bit (sorted and COLMAP's hash
// order), and compute_colmap_binary_statistics must then throw read_colmap's FormatError
// (path, offset, message) for the others. Plus hand-counted values.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/scene_statistics.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

using Outcome = testing::StatisticsOutcome;
using testing::describe;

Outcome via_scene(const testing::ModelBytes& b) {
  std::istringstream c(b.cameras), i(b.images), p(b.points3D);
  Outcome o;
  try {
    o.stats = compute_statistics(read_colmap(ColmapFormat::kBinary, c, i, p, "m"));
    o.ok = true;
  } catch (const FormatError& e) {
    o.error = describe(e);
  }
  return o;
}

// The streaming pass alone: ok when it accepted the model; else the error that
// compute_colmap_binary_statistics throws.
Outcome via_stream(const testing::ModelBytes& b) {
  std::istringstream c(b.cameras), i(b.images), p(b.points3D);
  Outcome o;
  if (const std::optional<SceneStatistics> s = try_colmap_binary_statistics(c, i, p, "m")) {
    o.stats = *s;
    o.ok = true;
    return o;
  }
  std::istringstream c2(b.cameras), i2(b.images), p2(b.points3D);
  try {
    compute_colmap_binary_statistics(c2, i2, p2, "m");
    o.error = "the streaming pass rejected a model that compute_colmap_binary_statistics accepts";
  } catch (const FormatError& e) {
    o.error = describe(e);
  }
  return o;
}

void expect_same(const Outcome& scene, const Outcome& stream) { testing::expect_same_outcome(scene, stream); }

// Ids 1..n (the dense id table), random tracks of 2-4 distinct images.
Scene dense_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Scene s;
  Camera cam;
  cam.id = 1;
  cam.model = CameraModelId::kPinhole;
  cam.width = 640;
  cam.height = 480;
  cam.params = {500, 501, 320, 240};
  s.cameras[1] = cam;
  for (image_t id = 1; id <= 30; ++id) {
    Image im;
    im.id = id;
    im.camera_id = 1;
    im.name = "im" + std::to_string(id) + ".png";
    im.q = {1, 0.01 * id, 0, 0};
    im.t = Eigen::Vector3d(u(rng), u(rng), id);
    s.images[id] = im;
  }
  for (point3D_t id = 1; id <= 200; ++id) {
    Point3D pt;
    pt.id = id;
    pt.xyz = Eigen::Vector3d(u(rng), u(rng), 5 + u(rng));
    pt.error = id % 7 == 0 ? -1.0 : u(rng);
    const image_t first = 1 + rng() % 27;
    const int length = 2 + static_cast<int>(rng() % 3);
    for (int k = 0; k < length; ++k) {
      Image& im = s.images.at(first + k);
      Point2D p;
      p.xy = Eigen::Vector2d(640 * u(rng), 480 * u(rng));
      p.point3D_id = id;
      pt.track.push_back({im.id, static_cast<point2D_t>(im.points2D.size())});
      im.points2D.push_back(p);
      if (rng() % 4 == 0) im.points2D.push_back(Point2D{});  // an observation without a point
    }
    s.points3D[id] = pt;
  }
  return s;
}

TEST(sfm_scene_statistics, StreamingEqualsTheScenePathOnValidModels) {
  for (const Scene& scene : {testing::make_synthetic_scene(7), testing::make_synthetic_scene(8),
                             dense_scene(1), dense_scene(2)}) {
    for (const IdOrder order : {IdOrder::kSorted, IdOrder::kColmap}) {
      const auto bytes = testing::write_model_bytes(scene, ColmapFormat::kBinary, {order});
      const Outcome a = via_scene(bytes);
      ASSERT_TRUE(a.ok) << a.error;
      expect_same(a, via_stream(bytes));
    }
  }
}

TEST(sfm_scene_statistics, HandCountedValues) {
  // Two images; point 7 seen by both, point 9 by image 2 only; one observation without a point.
  Scene s = dense_scene(3);
  s.images.clear();
  s.points3D.clear();
  for (image_t id : {1u, 2u}) {
    Image im;
    im.id = id;
    im.camera_id = 1;
    im.name = "i" + std::to_string(id);
    im.t = Eigen::Vector3d(0, 0, -double(id));  // centre (0, 0, id)
    s.images[id] = im;
  }
  auto observe = [&](image_t image, point3D_t point) {
    Point2D p;
    p.point3D_id = point;
    s.images[image].points2D.push_back(p);
    s.points3D[point].track.push_back(
        {image, static_cast<point2D_t>(s.images[image].points2D.size() - 1)});
  };
  s.points3D[7].id = 7;
  s.points3D[7].error = 0.5;
  s.points3D[9].id = 9;
  s.points3D[9].error = 1.5;
  s.points3D[9].xyz = Eigen::Vector3d(1, 2, 3);
  observe(1, 7);
  s.images[1].points2D.push_back(Point2D{});
  observe(2, 7);
  observe(2, 9);
  const Outcome o = via_stream(testing::write_model_bytes(s, ColmapFormat::kBinary));
  ASSERT_TRUE(o.ok) << o.error;
  EXPECT_EQ(o.stats.cameras, 1u);
  EXPECT_EQ(o.stats.images, 2u);
  EXPECT_EQ(o.stats.points, 2u);
  EXPECT_EQ(o.stats.observations, 3u);
  EXPECT_EQ(o.stats.mean_track_length, 1.5);
  EXPECT_EQ(o.stats.mean_observations_per_image, 1.5);
  EXPECT_EQ(o.stats.mean_reprojection_error, 1.0);
  EXPECT_EQ(o.stats.min_visible_per_image, 1u);
  EXPECT_EQ(o.stats.median_visible_per_image, 1.5);
  EXPECT_EQ(o.stats.max_visible_per_image, 2u);
  EXPECT_EQ(o.stats.point_extent.max, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(o.stats.centre_extent.min, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(o.stats.centre_extent.max, Eigen::Vector3d(0, 0, 2));
}

// Each break of a cross-file rule that check_consistency() names, and duplicate ids.
TEST(sfm_scene_statistics, InconsistentModelsGiveTheScenePathsError) {
  using Edit = void (*)(Scene&);
  const Edit edits[] = {
      [](Scene& s) { s.images.at(3).camera_id = 99; },                     // unknown camera
      [](Scene& s) { s.points3D.at(5).track[0].image_id = 77; },           // unknown image
      [](Scene& s) { s.points3D.at(5).track[1].point2D_idx = 100000; },    // out of range
      [](Scene& s) { std::swap(s.points3D.at(5).track[0], s.points3D.at(6).track[0]); },
      [](Scene& s) { s.points3D.at(8).track.push_back(s.points3D.at(8).track[0]); },  // twice
      [](Scene& s) { s.points3D.at(9).track.pop_back(); },                 // unlisted
      [](Scene& s) { s.points3D.erase(10); },                              // missing point
  };
  int n = 0;
  for (const Edit edit : edits) {
    for (const IdOrder order : {IdOrder::kSorted, IdOrder::kColmap}) {
      Scene s = dense_scene(4);
      edit(s);
      const auto bytes = testing::write_model_bytes(s, ColmapFormat::kBinary, {order});
      const Outcome a = via_scene(bytes);
      EXPECT_FALSE(a.ok) << "edit " << n;
      expect_same(a, via_stream(bytes));
    }
    ++n;
  }
  // Duplicate ids: a record's bytes repeated at the end of its file, the count raised.
  const auto bytes = testing::write_model_bytes(dense_scene(5), ColmapFormat::kBinary);
  auto bump = [](std::string& file) { file[0] = static_cast<char>(file[0] + 1); };
  testing::ModelBytes dup_camera = bytes;
  dup_camera.cameras += bytes.cameras.substr(8);
  bump(dup_camera.cameras);
  testing::ModelBytes dup_point = bytes;
  const std::string one_point = testing::write_to_string(write_colmap_points3D_binary, [] {
    Scene one = dense_scene(5);
    for (auto it = one.points3D.begin(); it != one.points3D.end();) {
      it = it->first == 3 ? std::next(it) : one.points3D.erase(it);
    }
    return one;
  }());
  dup_point.points3D += one_point.substr(8);
  bump(dup_point.points3D);
  for (const auto& b : {dup_camera, dup_point}) {
    const Outcome a = via_scene(b);
    EXPECT_FALSE(a.ok);
    EXPECT_NE(a.error.find("duplicate"), std::string::npos) << a.error;
    expect_same(a, via_stream(b));
  }
}

TEST(sfm_scene_statistics, CorruptedFilesGiveTheScenePathsOutcome) {
  const auto clean = testing::write_model_bytes(dense_scene(6), ColmapFormat::kBinary, {IdOrder::kColmap});
  std::mt19937 rng(99);
  int rejected = 0, accepted = 0;
  for (int iter = 0; iter < 1500; ++iter) {
    testing::ModelBytes b = clean;
    std::string& file = iter % 3 == 0 ? b.cameras : iter % 3 == 1 ? b.images : b.points3D;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int f = 0; f < flips; ++f) file[rng() % file.size()] = static_cast<char>(rng() % 256);
    if (rng() % 8 == 0) file.resize(rng() % file.size());  // truncated
    const Outcome a = via_scene(b);
    (a.ok ? accepted : rejected) += 1;
    expect_same(a, via_stream(b));
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(rejected, 300);
  EXPECT_GT(accepted, 100);  // flips inside coordinates keep a model valid
}

}  // namespace
}  // namespace geomloss::sfm
