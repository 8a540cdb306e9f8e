// Ray caster correctness on hand-made scenes: depth of a plane, a box corner at a known
// pixel, the BVH against brute force, occluder primitives and texture lookups.
#include <cmath>

#include <gtest/gtest.h>

#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/scene.h"
#include "synthetic_test_util.h"

namespace gs = geomloss::synthetic;
using synthetic_test::rotation_of;

namespace {

gs::Painter flat(float v) {
  return [v](gs::Canvas& c) { c.fill(gs::rgb(v, v, v)); };
}

gs::RenderOptions plain_options() {
  gs::RenderOptions o;
  o.nuisances = gs::Nuisances::none();
  return o;
}

TEST(SyntheticRaycast, PlaneFacingTheCameraHasItsDistanceAsDepthEverywhere) {
  gs::SceneBuilder b(1);
  b.add(gs::wall_rect(1, 5.0, -1, -50, 50, -50, 50), flat(0.5f), 2);
  b.environment().sky = false;
  const gs::Scene scene = b.build(1);
  const gs::Camera cam = gs::Camera::with_hfov(160, 120, 60);
  gs::Frame f;
  f.pose = gs::look_along({0.3, 0, 1.2}, {0, 1, 0});
  f.exposure_start = f.exposure_end = f.pose;
  const gs::Render r = gs::render(scene, cam, f, plain_options());
  ASSERT_EQ(r.width, 160);
  ASSERT_EQ(r.height, 120);
  for (int row = 0; row < cam.height; ++row) {
    for (int col = 0; col < cam.width; ++col) {
      ASSERT_NEAR(r.depth_at(col, row), 5.0, 1e-5) << col << ", " << row;
      ASSERT_EQ(r.surface_at(col, row), 0);
    }
  }
}

TEST(SyntheticRaycast, TiltedPlaneDepthMatchesAnIndependentRayPlaneIntersection) {
  gs::SceneBuilder b(1);
  b.add(gs::wall_rect(1, 5.0, -1, -50, 50, -50, 50), flat(0.5f), 2);
  b.environment().sky = false;
  const gs::Scene scene = b.build(1);
  const gs::Camera cam = gs::Camera::with_hfov(64, 48, 60);
  gs::Frame f;
  f.pose = gs::look_along({1, -2, 0.5}, {0.4, 1, 0.2}, Eigen::Vector3d::UnitZ(), 0.1);
  const gs::Render r = gs::render(scene, cam, f, plain_options());
  const Eigen::Matrix3d Rt = rotation_of(f.pose).transpose();
  for (int row = 0; row < cam.height; ++row) {
    for (int col = 0; col < cam.width; ++col) {
      const Eigen::Vector3d d =
          Rt * Eigen::Vector3d((col + 0.5 - cam.cx) / cam.fx, (row + 0.5 - cam.cy) / cam.fy, 1.0);
      const double t = (5.0 - f.pose.centre.y()) / d.y();  // camera z, as d has z = 1 in the camera
      ASSERT_NEAR(r.depth_at(col, row), t, 2e-5 * t) << col << ", " << row;
    }
  }
}

TEST(SyntheticRaycast, BoxCornerLandsOnItsPixel) {
  const gs::Camera cam = gs::Camera::with_hfov(160, 120, 60);
  // Camera at the origin looking along +y: image x is world +x, image y is world -z.
  // The box's front face is at y = 4 with its top-left corner projecting to (50, 40), up and
  // left of the image centre so that only the front face is seen.
  const double x0 = (50 - cam.cx) * 4 / cam.fx, z1 = (cam.cy - 40) * 4 / cam.fy;
  gs::SceneBuilder b(1);
  b.add(gs::wall_rect(1, 10.0, -1, -50, 50, -50, 50), flat(0.2f), 2);
  b.add_box({x0, 4, z1 - 6}, {x0 + 6, 5, z1}, [](int) { return flat(0.8f); }, 2);
  b.environment().sky = false;
  const gs::Scene scene = b.build(1);
  gs::Frame f;
  f.pose = gs::look_along({0, 0, 0}, {0, 1, 0});
  const gs::Render r = gs::render(scene, cam, f, plain_options());
  const auto is_box = [&](int col, int row) { return r.surface_at(col, row) >= 1; };
  EXPECT_TRUE(is_box(50, 40));
  EXPECT_TRUE(is_box(51, 41));
  EXPECT_TRUE(is_box(159, 119));
  EXPECT_FALSE(is_box(49, 40));
  EXPECT_FALSE(is_box(50, 39));
  EXPECT_FALSE(is_box(49, 39));
  EXPECT_NEAR(r.depth_at(50, 40), 4.0, 1e-5);
  EXPECT_NEAR(r.depth_at(49, 40), 10.0, 1e-5);
  EXPECT_NEAR(r.depth_at(50, 39), 10.0, 1e-5);
  // The face seen is the box's -y face (face 2 in box_face order, the third rectangle added
  // after the wall: faces 0, 1, 2 -> surfaces 1, 2, 3).
  EXPECT_EQ(r.surface_at(120, 80), 3);
  // The image is brighter on the box than on the wall.
  EXPECT_GT(r.image.pixel(120, 80)[0], r.image.pixel(20, 20)[0]);
}

TEST(SyntheticRaycast, BvhAgreesWithBruteForce) {
  gs::Rng rng(7);
  gs::SceneBuilder b(3);
  for (int k = 0; k < 150; ++k) {
    const Eigen::Vector3d lo(rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(0, 5));
    const Eigen::Vector3d hi = lo + Eigen::Vector3d(rng.uniform(0.1, 4), rng.uniform(0.1, 4), rng.uniform(0.1, 4));
    b.add_box(lo, hi, [](int) { return flat(0.5f); }, 1, 1.0f, "box", 0x3f);
  }
  for (int k = 0; k < 40; ++k) {
    b.add(gs::floor_rect(rng.uniform(-1, 8), rng.chance(0.5) ? 1 : -1, rng.uniform(-25, 0), rng.uniform(0.5, 25),
                         rng.uniform(-25, 0), rng.uniform(0.5, 25)),
          flat(0.5f), 1);
  }
  const gs::Scene scene = b.build(2);
  int hits = 0;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d o(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-2, 10));
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    if (k % 10 == 0) d = Eigen::Vector3d(rng.normal(), 0, 0);  // axis-parallel rays
    const gs::RayHit a = scene.intersect(o, d);
    const gs::RayHit c = scene.intersect_brute_force(o, d);
    ASSERT_EQ(a.hit(), c.hit()) << "ray " << k;
    if (a.hit()) {
      ++hits;
      ASSERT_NEAR(a.t, c.t, 1e-9 * (1 + c.t)) << "ray " << k;
      if (a.surface != c.surface) {
        // Only a tie (two rectangles at the same distance, e.g. at a box edge) may differ.
        ASSERT_NEAR(a.t, c.t, 1e-12 * (1 + c.t));
      }
    }
  }
  EXPECT_GT(hits, 5000);
}

TEST(SyntheticRaycast, OccluderPrimitives) {
  std::vector<gs::PlacedOccluderPart> parts(2);
  parts[0] = {gs::OccluderPart::Shape::kCylinder, 5, 0, 0.5, 0, 0, 0, 2, {1, 0, 0}, gs::kOccluderIdBase};
  parts[1] = {gs::OccluderPart::Shape::kBox, -5, 0, 0, 0.5, 1.0, 0, 1, {0, 1, 0}, gs::kOccluderIdBase + 1};
  std::int32_t id = -1;
  // Horizontal ray along +x at z = 1 enters the cylinder at x = 4.5.
  EXPECT_NEAR(gs::intersect_occluders(parts, {0, 0, 1}, {1, 0, 0}, 0, 100, &id), 4.5, 1e-12);
  EXPECT_EQ(id, gs::kOccluderIdBase);
  // Along -x it enters the box at x = -4.5.
  EXPECT_NEAR(gs::intersect_occluders(parts, {0, 0, 0.5}, {-1, 0, 0}, 0, 100, &id), 4.5, 1e-12);
  EXPECT_EQ(id, gs::kOccluderIdBase + 1);
  // Over the top of both, and from inside the cylinder: no hit.
  EXPECT_TRUE(std::isinf(gs::intersect_occluders(parts, {0, 0, 2.5}, {1, 0, 0}, 0, 100)));
  EXPECT_TRUE(std::isinf(gs::intersect_occluders(parts, {5, 0, 1}, {1, 0, 0}, 0, 100)));
  // Down onto the cylinder's top cap.
  EXPECT_NEAR(gs::intersect_occluders(parts, {5.2, 0.1, 4}, {0, 0, -1}, 0, 100), 2.0, 1e-12);
  // t_max is respected.
  EXPECT_TRUE(std::isinf(gs::intersect_occluders(parts, {0, 0, 1}, {1, 0, 0}, 0, 4.4)));
}

TEST(SyntheticRaycast, OccluderPositionPingPongs) {
  gs::Occluder o;
  o.a = {0, 0};
  o.b = {10, 0};
  o.speed = 2;
  EXPECT_NEAR(o.position(0).x(), 0, 1e-12);
  EXPECT_NEAR(o.position(2.5).x(), 5, 1e-12);
  EXPECT_NEAR(o.position(5).x(), 10, 1e-12);
  EXPECT_NEAR(o.position(7.5).x(), 5, 1e-12);
  EXPECT_NEAR(o.position(10).x(), 0, 1e-12);
  EXPECT_NEAR(o.position(-2.5).x(), 5, 1e-12);
}

TEST(SyntheticRaycast, TextureLookupIsBilinearAndMipmapsAverage) {
  gs::Canvas c(4, 2, 1, 0);  // 4 x 2 texels
  c.fill(gs::rgb(0, 0, 0));
  c.rect(2, 0, 4, 2, gs::rgb(1, 1, 1));  // right half white
  const gs::Texture t = gs::make_texture(c);
  ASSERT_EQ(t.levels.size(), 3u);  // 4x2, 2x1, 1x1
  float out[3];
  t.sample(1.5f, 1.0f, 0, out);  // centre of texel 1 (black)
  EXPECT_NEAR(out[0], 0.0f, 1e-6);
  t.sample(2.0f, 1.0f, 0, out);  // half way between texels 1 and 2
  EXPECT_NEAR(out[0], 0.5f, 2e-3);
  t.sample(2.25f, 1.0f, 0, out);
  EXPECT_NEAR(out[0], 0.75f, 2e-3);
  t.sample(2.0f, 1.0f, 2, out);  // the 1 x 1 level is the mean
  EXPECT_NEAR(out[0], 0.5f, 3e-3);
}

TEST(SyntheticRaycast, BoxFacesReadUprightFromOutside) {
  const Eigen::Vector3d lo(0, 0, 0), hi(2, 3, 4);
  for (int face = 0; face < 6; ++face) {
    const gs::Rect r = gs::box_face(lo, hi, face);
    const Eigen::Vector3d n = r.normal();
    // Canvas origin (top-left) and the +x, +y canvas directions in the world.
    const Eigen::Vector3d o = r.point_at(0, 0), right = r.point_at(1, 0) - o, down = r.point_at(0, 1) - o;
    EXPECT_NEAR(std::abs(n.dot(o - 0.5 * (lo + hi))), 0.5 * (hi - lo)[r.axis], 1e-12);
    if (face < 4) {
      // Seen from outside (looking along -n), right = (-n) x up and down = -up.
      EXPECT_NEAR((right - (-n).cross(Eigen::Vector3d::UnitZ())).norm(), 0, 1e-12) << face;
      EXPECT_NEAR((down + Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12) << face;
    }
  }
}

}  // namespace
