// Visibility is exact: listed points are in the image, unoccluded (checked by brute force
// and by dense sampling of the occluders, independently of the library's BVH and occluder
// code), agree with the depth buffer and reproject to < 0.01 px; unlisted in-frustum points
// are hidden.
#include <algorithm>
#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "synthetic_test_util.h"

namespace gs = geomloss::synthetic;
using namespace synthetic_test;

namespace {

struct Case {
  const char* name;
  const gs::SyntheticDataset& (*dataset)();
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class SyntheticVisibility : public ::testing::TestWithParam<Case> {};

// A spread of frames over all sequences, plus frames with a visible occluder.
std::vector<std::size_t> pick_frames(const gs::SyntheticDataset& ds) {
  const auto frames = all_frames(ds);
  std::vector<std::size_t> picked;
  for (std::size_t i = 0; i < frames.size(); i += frames.size() / 5) picked.push_back(i);
  const auto occ = frames_with_occluders(ds, gs::Camera::with_hfov(40, 30, 60), 20);
  for (std::size_t k = 0; k < occ.size() && k < 3; ++k) picked.push_back(occ[k * occ.size() / 3]);
  return picked;
}

TEST_P(SyntheticVisibility, ListedPointsAreInsideUnoccludedOnTheDepthBufferAndReprojectExactly) {
  const gs::SyntheticDataset& ds = GetParam().dataset();
  const gs::Camera cam = ds.camera;
  const auto frames = all_frames(ds);
  const gs::VisibilityOptions vo;
  std::size_t total = 0;
  for (const std::size_t fi : pick_frames(ds)) {
    const gs::Frame& f = frames[fi];
    const gs::Render r = gs::render(ds.scene, cam, f);  // every nuisance on
    const auto obs = gs::visible_points(ds.scene, ds.points, cam, f, r, vo);
    const auto parts = gs::place_occluders(ds.scene, f.time);
    total += obs.size();
    for (const auto& o : obs) {
      const gs::ScenePoint& p = ds.points[o.point];
      // Inside the image.
      ASSERT_GE(o.u, 0.0);
      ASSERT_LT(o.u, cam.width);
      ASSERT_GE(o.v, 0.0);
      ASSERT_LT(o.v, cam.height);
      // Reprojection computed independently (Eigen's quaternion).
      Eigen::Vector2d uv;
      double z = 0;
      ASSERT_TRUE(project(cam, f.pose, p.position, &uv, &z));
      ASSERT_LT((uv - Eigen::Vector2d(o.u, o.v)).norm(), 0.01) << "point " << o.point;
      ASSERT_NEAR(o.depth, z, 1e-9 * (1 + z));
      // Its depth agrees with the depth buffer at its pixel.
      const float buf = r.depth_at(static_cast<int>(o.u), static_cast<int>(o.v));
      ASSERT_LE(std::abs(buf - z), vo.depth_tolerance_abs + vo.depth_tolerance_rel * z)
          << "point " << o.point << " at depth " << z << ", buffer " << buf;
      // Nothing static in between (brute force over every rectangle).
      const Eigen::Vector3d d = p.position - f.pose.centre;
      const gs::RayHit hit = ds.scene.intersect_brute_force(f.pose.centre, d, 1e-9, 1.0 - 1e-4 / d.norm());
      ASSERT_TRUE(!hit.hit() || hit.surface == p.surface)
          << "point " << o.point << " is behind surface " << hit.surface << " at t = " << hit.t;
      // No occluder in between.
      ASSERT_FALSE(segment_hits_occluders(parts, f.pose.centre, p.position)) << "point " << o.point;
    }
  }
  std::cout << GetParam().name << ": " << total << " observations checked\n";
  EXPECT_GT(total, 100u);
}

TEST_P(SyntheticVisibility, UnlistedInFrustumPointsAreHidden) {
  const gs::SyntheticDataset& ds = GetParam().dataset();
  const gs::Camera cam = ds.camera;
  const auto frames = all_frames(ds);
  const gs::VisibilityOptions vo;
  std::size_t checked = 0, nearer = 0, blocked = 0;
  for (const std::size_t fi : pick_frames(ds)) {
    const gs::Frame& f = frames[fi];
    const gs::Render r = gs::render(ds.scene, cam, f);
    const auto obs = gs::visible_points(ds.scene, ds.points, cam, f, r, vo);
    const auto parts = gs::place_occluders(ds.scene, f.time);
    std::vector<bool> listed(ds.points.size(), false);
    for (const auto& o : obs) listed[o.point] = true;
    std::size_t sampled = 0;
    for (std::size_t k = 0; k < ds.points.size() && sampled < 250; k += 3) {
      if (listed[k]) continue;
      Eigen::Vector2d uv;
      double z = 0;
      if (!project(cam, f.pose, ds.points[k].position, &uv, &z) || z <= vo.min_depth) continue;
      if (!(uv.x() >= 0 && uv.x() < cam.width && uv.y() >= 0 && uv.y() < cam.height)) continue;
      ++sampled;
      const float buf = r.depth_at(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
      // The pixel shows another depth, or a pedestrian whose edge the exact segment misses.
      const bool mismatch = std::abs(buf - z) > vo.depth_tolerance_abs + vo.depth_tolerance_rel * z ||
                            r.surface_at(static_cast<int>(uv.x()), static_cast<int>(uv.y())) >= gs::kOccluderIdBase;
      const Eigen::Vector3d d = ds.points[k].position - f.pose.centre;
      const gs::RayHit hit = ds.scene.intersect_brute_force(f.pose.centre, d, 1e-9, 1.0 - 1e-4 / d.norm());
      const bool static_block = hit.hit() && hit.surface != ds.points[k].surface;
      const bool occluder_block = segment_hits_occluders(parts, f.pose.centre, ds.points[k].position, -0.002);
      // Every unlisted in-frustum point is hidden or does not show at its pixel.
      ASSERT_TRUE(static_block || occluder_block || mismatch)
          << "point " << k << " at depth " << z << " (buffer " << buf << ") is in view but not listed";
      if (static_block || occluder_block) {
        ++blocked;
        nearer += buf < z - (vo.depth_tolerance_abs + vo.depth_tolerance_rel * z);
      }
    }
    checked += sampled;
  }
  std::cout << GetParam().name << ": " << checked << " unlisted in-frustum points, " << blocked
            << " of them blocked, " << nearer << " of those with the depth buffer nearer; the rest lie at depth "
            << "edges or grazing angles\n";
  ASSERT_GT(checked, 200u);
  ASSERT_GT(blocked, 100u);
  // The hidden ones are occluded in the plain sense too: the depth buffer at their pixel is
  // nearer than they are (except right at silhouettes, where the pixel centre sees past).
  EXPECT_GT(static_cast<double>(nearer) / blocked, 0.9);
}

TEST_P(SyntheticVisibility, OccludersHideThePointsBehindThem) {
  const gs::SyntheticDataset& ds = GetParam().dataset();
  const gs::Camera cam = ds.camera;
  const auto frames = all_frames(ds);
  const auto occ = frames_with_occluders(ds, gs::Camera::with_hfov(40, 30, 60), 20);
  ASSERT_FALSE(occ.empty());
  std::size_t hidden_total = 0, revealed_total = 0;
  for (std::size_t k = 0; k < occ.size() && k < 4; ++k) {
    const gs::Frame& f = frames[occ[k]];
    const gs::Render with = gs::render(ds.scene, cam, f);
    gs::RenderOptions off;
    off.nuisances.occluders = false;
    const gs::Render without = gs::render(ds.scene, cam, f, off);
    const auto s_with = gs::classify_points(ds.scene, ds.points, cam, f, with);
    const auto s_without = gs::classify_points(ds.scene, ds.points, cam, f, without);
    for (std::size_t i = 0; i < ds.points.size(); ++i) {
      if (s_with[i] == gs::PointStatus::kHiddenByOccluder) {
        ++hidden_total;
        // Without the occluders the point is no longer hidden by one.
        ASSERT_NE(s_without[i], gs::PointStatus::kHiddenByOccluder);
        revealed_total += s_without[i] == gs::PointStatus::kVisible;
      }
      if (s_with[i] == gs::PointStatus::kVisible) {
        ASSERT_EQ(s_without[i], gs::PointStatus::kVisible) << i;
      }
    }
  }
  std::cout << GetParam().name << ": " << hidden_total << " points hidden by occluders, " << revealed_total
            << " of them visible without\n";
  EXPECT_GT(revealed_total, 0u);
}

INSTANTIATE_TEST_SUITE_P(Presets, SyntheticVisibility,
                         ::testing::Values(Case{"street", &small_street}, Case{"room", &small_room}),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

TEST(SyntheticVisibilityHandMade, WallPointsBehindABoxAreHiddenAndBoxPointsAreSeen) {
  gs::SceneBuilder b(5);
  const auto texture = [](gs::Canvas& c) {
    // A checkerboard: corners everywhere.
    for (double y = 0; y < c.height_m(); y += 0.5) {
      for (double x = 0; x < c.width_m(); x += 0.5) {
        const bool dark = (static_cast<int>(x * 2) + static_cast<int>(y * 2)) % 2 == 0;
        c.rect(x, y, x + 0.5, y + 0.5, dark ? gs::rgb(0.1f, 0.1f, 0.1f) : gs::rgb(0.9f, 0.9f, 0.9f));
      }
    }
  };
  b.add(gs::wall_rect(1, 10.0, -1, -10, 10, -5, 5), texture, 16);
  b.add_box({-1, 5, -1}, {1, 6, 1}, [&](int) { return gs::Painter(texture); }, 16);
  b.environment().sky = false;
  const gs::Scene scene = b.build(1);
  gs::PointSamplingOptions po;
  po.count = 2000;
  po.feature_size_m = 0.1;
  const auto points = gs::sample_scene_points(scene, po);
  ASSERT_GT(points.size(), 100u);
  const gs::Camera cam = gs::Camera::with_hfov(160, 120, 60);
  gs::Frame f;
  f.pose = gs::look_along({0, 0, 0}, {0, 1, 0});
  gs::RenderOptions opt;
  opt.nuisances = gs::Nuisances::none();
  const gs::Render r = gs::render(scene, cam, f, opt);
  const auto status = gs::classify_points(scene, points, cam, f, r);
  int wall_hidden = 0, box_front_seen = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d& g = points[i].position;
    if (points[i].surface == 0) {
      // The box's silhouette on the wall: |x| < 2 and |z| < 2 (the front face at y = 5 spans
      // x, z in [-1, 1], scaled by 10 / 5 onto the wall); keep a margin from the edges.
      const bool behind = std::abs(g.x()) < 1.9 && std::abs(g.z()) < 1.9;
      const bool clear = std::abs(g.x()) > 2.4 || std::abs(g.z()) > 2.4;
      if (behind) {
        ASSERT_EQ(status[i], gs::PointStatus::kOccluded) << g.transpose();
        ++wall_hidden;
      }
      if (clear && status[i] != gs::PointStatus::kOutsideImage) {
        ASSERT_EQ(status[i], gs::PointStatus::kVisible) << g.transpose();
      }
    } else if (std::abs(g.y() - 5) < 1e-12) {
      ASSERT_EQ(status[i], gs::PointStatus::kVisible) << g.transpose();
      ++box_front_seen;
    } else if (std::abs(g.y() - 6) < 1e-12 || std::abs(g.z() + 1) < 1e-12) {
      ASSERT_NE(status[i], gs::PointStatus::kVisible) << g.transpose();  // the back face (and no bottom)
    }
  }
  EXPECT_GT(wall_hidden, 5);
  EXPECT_GT(box_front_seen, 5);
}

}  // namespace
