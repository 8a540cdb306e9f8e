// Shared helpers for the tests of sfm/ and the modules above it: a small synthetic scene that exercises every camera
// model and the awkward corners of the formats, and byte comparison with useful messages.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/scene.h"
#include "geomloss/sfm/scene_statistics.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/realdata.h"

namespace geomloss::testing {

using namespace geomloss::sfm;

// A unit quaternion whose squared norm is exactly 1 when summed in either order COLMAP's
// Eigen might use ((w2 + x2) + y2) + z2 or (w2 + y2) + (x2 + z2): normalising it is exact, so
// COLMAP (which normalises q on reading) keeps its bytes.
inline std::array<double, 4> exact_unit_quaternion(std::mt19937_64& rng, bool negative_w) {
  std::normal_distribution<double> n(0, 1);
  for (;;) {
    double q[4] = {n(rng), n(rng), n(rng), n(rng)};
    const double s = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& v : q) v /= s;
    if ((q[0] < 0) != negative_w) {
      for (double& v : q) v = -v;
    }
    const double a = ((q[0] * q[0] + q[1] * q[1]) + q[2] * q[2]) + q[3] * q[3];
    const double b = (q[0] * q[0] + q[2] * q[2]) + (q[1] * q[1] + q[3] * q[3]);
    if (a == 1.0 && b == 1.0) return {q[0], q[1], q[2], q[3]};
  }
}

// Every camera model; images with and without observations, qw < 0, ids that are large or
// sparse; observations without points; awkward numbers (tiny, huge, negative zero).
inline Scene make_synthetic_scene(unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  Scene scene;
  for (int m = 0; m < kNumCameraModels; ++m) {
    Camera cam;
    cam.id = static_cast<camera_t>(m == 10 ? 3000000000u : 2 * m + 1);
    cam.model = static_cast<CameraModelId>(m);
    cam.width = 640 + 16 * static_cast<unsigned>(m);
    cam.height = 480;
    const int n = camera_model(cam.model).num_params;
    for (int i = 0; i < n; ++i) cam.params.push_back((i < 2 ? 500 : 1) * (u01(rng) - 0.2));
    if (m == 0) cam.params = {1e-300, 320, 240};
    if (m == 1) cam.params = {525.0, 525.5, 319.5, -0.0};
    scene.cameras[cam.id] = cam;
  }
  std::vector<camera_t> cam_ids;
  for (const auto& kv : scene.cameras) cam_ids.push_back(kv.first);

  const image_t image_ids[] = {1, 2, 5, 17, 40, 2147483000u, 4000000000u};
  int k = 0;
  for (image_t id : image_ids) {
    Image im;
    im.id = id;
    im.name = "seq" + std::to_string(k % 2) + "/frame_" + std::to_string(id) + ".jpg";
    im.camera_id = cam_ids[static_cast<std::size_t>(k) % cam_ids.size()];
    im.q = exact_unit_quaternion(rng, k % 3 == 1);
    for (int i = 0; i < 3; ++i) im.t[i] = 10 * (u01(rng) - 0.5);
    if (k == 0) im.t = Eigen::Vector3d(0.1, 1e20, -0.0);
    const int n_obs = (k == 3) ? 0 : 12 + 3 * k;
    for (int j = 0; j < n_obs; ++j) {
      Point2D p;
      p.xy = Eigen::Vector2d(640 * u01(rng), 480 * u01(rng));
      if (j == 0) p.xy = Eigen::Vector2d(0.5, 4.9406564584124654e-324);
      im.points2D.push_back(p);
    }
    scene.images[id] = im;
    ++k;
  }
  // Points with tracks over distinct (image, observation) pairs; some observations stay
  // without a point.
  point3D_t next_id = 3;
  for (int p = 0; p < 40; ++p) {
    Point3D pt;
    pt.id = (p == 39) ? (point3D_t(1) << 40) + 5 : next_id;
    next_id += 1 + (p % 3);
    pt.xyz = Eigen::Vector3d(u01(rng) * 4 - 2, u01(rng) * 4 - 2, 3 + u01(rng) * 5);
    pt.rgb = {static_cast<std::uint8_t>(p * 7 % 256), 255, 0};
    pt.error = (p == 0) ? -1.0 : u01(rng);
    for (auto& [iid, im] : scene.images) {
      if (im.points2D.empty() || (p + static_cast<int>(iid % 7)) % 3 == 0) continue;
      for (std::size_t j = static_cast<std::size_t>(p) % im.points2D.size(); j < im.points2D.size(); ++j) {
        if (!im.points2D[j].has_point3D()) {
          im.points2D[j].point3D_id = pt.id;
          pt.track.push_back({iid, static_cast<point2D_t>(j)});
          break;
        }
      }
    }
    if (p % 5 == 0 && pt.track.size() > 1) std::swap(pt.track.front(), pt.track.back());
    scene.points3D[pt.id] = pt;
  }
  return scene;
}

inline std::string write_to_string(void (*writer)(const Scene&, std::ostream&, const std::string&,
                                                  const WriteOptions&),
                                   const Scene& scene, const WriteOptions& options = {}) {
  std::ostringstream out(std::ios::binary);
  writer(scene, out, "<memory>", options);
  return out.str();
}

// The three files of a model written with the given writers, in memory.
struct ModelBytes {
  std::string cameras, images, points3D;
};

inline ModelBytes write_model_bytes(const Scene& scene, ColmapFormat format,
                                    const WriteOptions& options = {}) {
  if (format == ColmapFormat::kBinary) {
    return {write_to_string(write_colmap_cameras_binary, scene, options),
            write_to_string(write_colmap_images_binary, scene, options),
            write_to_string(write_colmap_points3D_binary, scene, options)};
  }
  return {write_to_string(write_colmap_cameras_text, scene, options),
          write_to_string(write_colmap_images_text, scene, options),
          write_to_string(write_colmap_points3D_text, scene, options)};
}

inline Scene read_model_bytes(const ModelBytes& bytes, ColmapFormat format,
                              const std::string& folder = "mem") {
  std::istringstream c(bytes.cameras), i(bytes.images), p(bytes.points3D);
  return read_colmap(format, c, i, p, folder);
}

// Equality of the content (not of scene.source): exact, or with pose_tolerance > 0 rotations
// and centres to that relative tolerance (a peer that stores poses its own way).
inline void expect_same_content(const Scene& a, const Scene& b, double pose_tolerance = 0) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, ca] : a.cameras) {
    ASSERT_EQ(b.cameras.count(id), 1u) << "camera " << id;
    const Camera& cb = b.cameras.at(id);
    EXPECT_EQ(ca.model, cb.model) << "camera " << id;
    EXPECT_EQ(ca.width, cb.width);
    EXPECT_EQ(ca.height, cb.height);
    EXPECT_EQ(ca.params, cb.params) << "camera " << id;
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, ia] : a.images) {
    ASSERT_EQ(b.images.count(id), 1u) << "image " << id;
    const Image& ib = b.images.at(id);
    EXPECT_EQ(ia.name, ib.name);
    EXPECT_EQ(ia.camera_id, ib.camera_id);
    if (pose_tolerance == 0) {
      EXPECT_EQ(ia.q, ib.q) << "image " << id;
      EXPECT_EQ(ia.t, ib.t) << "image " << id;
    } else {
      EXPECT_LE((ia.rotation() - ib.rotation()).norm(), pose_tolerance) << "image " << id;
      EXPECT_LE((ia.centre() - ib.centre()).norm(), pose_tolerance * std::max(1.0, ia.centre().norm()))
          << "image " << id;
    }
    ASSERT_EQ(ia.points2D.size(), ib.points2D.size()) << "image " << id;
    for (std::size_t j = 0; j < ia.points2D.size(); ++j) {
      EXPECT_EQ(ia.points2D[j].xy, ib.points2D[j].xy) << "image " << id << " obs " << j;
      EXPECT_EQ(ia.points2D[j].point3D_id, ib.points2D[j].point3D_id);
    }
  }
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, pa] : a.points3D) {
    ASSERT_EQ(b.points3D.count(id), 1u) << "point3D " << id;
    const Point3D& pb = b.points3D.at(id);
    EXPECT_EQ(pa.xyz, pb.xyz) << "point3D " << id;
    EXPECT_EQ(pa.rgb, pb.rgb);
    EXPECT_EQ(pa.error, pb.error);
    EXPECT_EQ(pa.track, pb.track) << "point3D " << id;
  }
}

// What one statistics path produced: the numbers, or the error it threw.
struct StatisticsOutcome {
  bool ok = false;
  SceneStatistics stats;
  std::string error;  // path, position and message
};

inline std::string describe(const FormatError& e) {
  return e.path() + "@" + std::to_string(e.position()) + ": " + e.what();
}

// Both accepted with equal numbers (bit for bit), or both failed with the same error.
inline void expect_same_outcome(const StatisticsOutcome& a, const StatisticsOutcome& b, const std::string& what = "") {
  ASSERT_EQ(a.ok, b.ok) << what << "\nfirst: " << a.error << "\nsecond: " << b.error;
  if (!a.ok) {
    EXPECT_EQ(a.error, b.error) << what;
    return;
  }
  const SceneStatistics& x = a.stats;
  const SceneStatistics& y = b.stats;
  EXPECT_EQ(x.cameras, y.cameras) << what;
  EXPECT_EQ(x.images, y.images) << what;
  EXPECT_EQ(x.registered_images, y.registered_images) << what;
  EXPECT_EQ(x.points, y.points) << what;
  EXPECT_EQ(x.observations, y.observations) << what;
  EXPECT_EQ(x.mean_track_length, y.mean_track_length) << what;  // exact: same sums, same order
  EXPECT_EQ(x.mean_observations_per_image, y.mean_observations_per_image) << what;
  EXPECT_EQ(x.mean_reprojection_error, y.mean_reprojection_error) << what;
  for (const auto& [e, f] : {std::pair{&x.point_extent, &y.point_extent}, std::pair{&x.centre_extent, &y.centre_extent}}) {
    EXPECT_EQ(e->empty, f->empty) << what;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(e->min[k], f->min[k]) << what;
      EXPECT_EQ(e->max[k], f->max[k]) << what;
    }
  }
  EXPECT_EQ(x.min_visible_per_image, y.min_visible_per_image) << what;
  EXPECT_EQ(x.median_visible_per_image, y.median_visible_per_image) << what;
  EXPECT_EQ(x.max_visible_per_image, y.max_visible_per_image) << what;
}

}  // namespace geomloss::testing
