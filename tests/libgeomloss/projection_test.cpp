// Tests of geomloss/projection.h: hand-computed transforms and pixels for double, float and
// Jet, ceres/rotation.h as a second implementation, image bounds, and the Jet derivative of
// a projection with respect to the pose against central differences.
#include "geomloss/projection.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

#include <ceres/rotation.h>

#include "core_test_support.h"

namespace {

using geomloss::ImageBounds;
using geomloss::PinholeIntrinsics;
using geomloss_test::Close;
using geomloss_test::expect_jacobian_matches_central_differences;
using geomloss_test::val;

const double kS = std::sqrt(0.5);

template <typename T, typename... A>
std::array<T, sizeof...(A)> V(A... a) {
  return {T(static_cast<double>(a))...};
}

PinholeIntrinsics test_intrinsics() {
  PinholeIntrinsics K;
  K.fx = 500;
  K.fy = 400;
  K.cx = 320;
  K.cy = 240;
  return K;
}

template <typename T>
class ProjectionTyped : public ::testing::Test {};
TYPED_TEST_SUITE(ProjectionTyped, geomloss_test::ScalarTypes, geomloss_test::ScalarTypeNames);

TYPED_TEST(ProjectionTyped, WorldToCameraIdentityRotation) {
  using T = TypeParam;
  // R = I, t = -R c = -(1, 2, 3).
  const auto c = V<T>(1, 2, 3);
  const auto q = V<T>(1, 0, 0, 0);
  const auto pose = geomloss::world_to_camera(c.data(), q.data());
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(pose.R[i], i % 4 == 0 ? 1.0 : 0.0));
  EXPECT_TRUE(Close(pose.t[0], -1) && Close(pose.t[1], -2) && Close(pose.t[2], -3));
  // The centre maps to the camera origin; (1, 2, 8) is 5 in front.
  T p[3];
  geomloss::transform_point(pose, c.data(), p);
  EXPECT_TRUE(Close(p[0], 0) && Close(p[1], 0) && Close(p[2], 0));
  const double g[3] = {1, 2, 8};
  geomloss::transform_point(pose, g, p);
  EXPECT_TRUE(Close(p[0], 0) && Close(p[1], 0) && Close(p[2], 5));
}

TYPED_TEST(ProjectionTyped, WorldToCameraRotated) {
  using T = TypeParam;
  // q = 90 deg about z: R = [0 -1 0; 1 0 0; 0 0 1]; c = (1, 0, 0): t = -R c = (0, -1, 0).
  const auto c = V<T>(1, 0, 0);
  for (double scale : {1.0, 2.0, -0.5}) {  // q is normalised; -q is the same rotation
    const auto q = V<T>(scale * kS, 0, 0, scale * kS);
    const auto pose = geomloss::world_to_camera(c.data(), q.data());
    const double want_R[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(pose.R[i], want_R[i])) << "entry " << i;
    EXPECT_TRUE(Close(pose.t[0], 0) && Close(pose.t[1], -1) && Close(pose.t[2], 0));
    // g = (2, 0, 5): g - c = (1, 0, 5), R (g - c) = (0, 1, 5).
    const double g[3] = {2, 0, 5};
    T p[3];
    geomloss::transform_point(pose, g, p);
    EXPECT_TRUE(Close(p[0], 0) && Close(p[1], 1) && Close(p[2], 5));
    // The centre itself maps to the camera origin.
    geomloss::transform_point(pose, c.data(), p);
    EXPECT_TRUE(Close(p[0], 0) && Close(p[1], 0) && Close(p[2], 0));
  }
  const auto zero = V<T>(0, 0, 0, 0);
  EXPECT_THROW(geomloss::world_to_camera(c.data(), zero.data()), std::invalid_argument);
}

TYPED_TEST(ProjectionTyped, ProjectCameraPoint) {
  using T = TypeParam;
  // p = (1, -2, 4): u = 500 * 1/4 + 320 = 445, v = 400 * (-2/4) + 240 = 40.
  const auto p = V<T>(1, -2, 4);
  T uv[2];
  geomloss::project_camera_point(p.data(), test_intrinsics(), uv);
  EXPECT_TRUE(Close(uv[0], 445));
  EXPECT_TRUE(Close(uv[1], 40));
  // The default K is the identity: normalised coordinates (1/4, -1/2).
  geomloss::project_camera_point(p.data(), PinholeIntrinsics{}, uv);
  EXPECT_TRUE(Close(uv[0], 0.25));
  EXPECT_TRUE(Close(uv[1], -0.5));
}

TYPED_TEST(ProjectionTyped, ProjectPointHandValues) {
  using T = TypeParam;
  const PinholeIntrinsics K = test_intrinsics();
  T uv[2];
  // Camera at (0, 0, -10) looking down +z (identity q): the world origin is 10 in front,
  // on the optical axis: the principal point.
  const auto c = V<T>(0, 0, -10);
  const auto one = V<T>(1, 0, 0, 0);
  const auto pose = geomloss::world_to_camera(c.data(), one.data());
  const double origin[3] = {0, 0, 0};
  ASSERT_TRUE(geomloss::project_point(pose, K, origin, 1e-6, uv));
  EXPECT_TRUE(Close(uv[0], 320) && Close(uv[1], 240));
  // g = (1, -2, -6): camera point (1, -2, 4) -> (445, 40).
  const double g[3] = {1, -2, -6};
  ASSERT_TRUE(geomloss::project_point(pose, K, g, 1e-6, uv));
  EXPECT_TRUE(Close(uv[0], 445) && Close(uv[1], 40));
  // 90 deg about y, q = (cos 45, 0, sin 45, 0): R = [0 0 1; 0 1 0; -1 0 0]. With c = (1,1,1)
  // and g = (-3, 2, 3): g - c = (-4, 1, 2), R (g - c) = (2, 1, 4) ->
  // u = 500 * 2/4 + 320 = 570, v = 400 * 1/4 + 240 = 340.
  const auto c2 = V<T>(1, 1, 1);
  const auto qy = V<T>(kS, 0, kS, 0);
  const auto pose2 = geomloss::world_to_camera(c2.data(), qy.data());
  const double g2[3] = {-3, 2, 3};
  ASSERT_TRUE(geomloss::project_point(pose2, K, g2, 1e-6, uv));
  EXPECT_TRUE(Close(uv[0], 570) && Close(uv[1], 340));
  // The same camera does not see (5, 1, 1): R (4, 0, 0) = (0, 0, -4) is behind it.
  const double g3[3] = {5, 1, 1};
  EXPECT_FALSE(geomloss::project_point(pose2, K, g3, 1e-6, uv));
}

TYPED_TEST(ProjectionTyped, ProjectPointRejectsPointsNotInFront) {
  using T = TypeParam;
  const PinholeIntrinsics K = test_intrinsics();
  const auto c = V<T>(0, 0, 0);
  const auto one = V<T>(1, 0, 0, 0);
  const auto pose = geomloss::world_to_camera(c.data(), one.data());
  T uv[2] = {T(-7), T(-7)};
  const double behind[3] = {0.1, 0.2, -1};
  EXPECT_FALSE(geomloss::project_point(pose, K, behind, 1e-6, uv));
  // uv is left unset.
  EXPECT_EQ(val(uv[0]), -7.0);
  EXPECT_EQ(val(uv[1]), -7.0);
  // Depth exactly 0 (in the camera plane) and exactly min_depth: not strictly in front.
  const double plane[3] = {1, 1, 0};
  EXPECT_FALSE(geomloss::project_point(pose, K, plane, 0.0, uv));
  const double at_min[3] = {0, 0, 0.5};
  EXPECT_FALSE(geomloss::project_point(pose, K, at_min, 0.5, uv));
  EXPECT_EQ(val(uv[0]), -7.0);
  const double above_min[3] = {0, 0, 0.5001};
  EXPECT_TRUE(geomloss::project_point(pose, K, above_min, 0.5, uv));
  EXPECT_TRUE(Close(uv[0], 320) && Close(uv[1], 240));
}

// ---------------------------------------------------------------------------------------
// Image bounds.

TEST(WithinBounds, InclusiveRectangleAndMargin) {
  const ImageBounds b = ImageBounds::pixels(640, 480);
  EXPECT_TRUE(geomloss::within_bounds(0, 0, b, 0));
  EXPECT_TRUE(geomloss::within_bounds(640, 480, b, 0));  // edges are inside
  EXPECT_TRUE(geomloss::within_bounds(320, 240, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(-0.1, 10, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(640.1, 10, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(10, -0.1, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(10, 480.1, b, 0));
  // A margin of 5 widens every side to [-5, 645] x [-5, 485].
  EXPECT_TRUE(geomloss::within_bounds(-5, -5, b, 5));
  EXPECT_TRUE(geomloss::within_bounds(645, 485, b, 5));
  EXPECT_TRUE(geomloss::within_bounds(-0.1, 480.1, b, 5));
  EXPECT_FALSE(geomloss::within_bounds(-5.1, 0, b, 5));
  EXPECT_FALSE(geomloss::within_bounds(645.1, 0, b, 5));
  EXPECT_FALSE(geomloss::within_bounds(0, -5.1, b, 5));
  EXPECT_FALSE(geomloss::within_bounds(0, 485.1, b, 5));
}

TEST(WithinBounds, InfiniteSidesAreNotTested) {
  constexpr double inf = ImageBounds::kInfinity;
  // u unbounded, v still tested.
  const ImageBounds b{-inf, inf, 0, 480};
  EXPECT_TRUE(geomloss::within_bounds(-1e6, 10, b, 0));
  EXPECT_TRUE(geomloss::within_bounds(1e6, 10, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(0, 500, b, 0));
  EXPECT_FALSE(geomloss::within_bounds(0, -1, b, 0));
  // One side only: v <= 480, any v below.
  const ImageBounds below{0, 640, -inf, 480};
  EXPECT_TRUE(geomloss::within_bounds(10, -1e6, below, 0));
  EXPECT_FALSE(geomloss::within_bounds(10, 481, below, 0));
  EXPECT_FALSE(geomloss::within_bounds(-1, 0, below, 0));
  // The default: everything is inside, a NaN too (no side tests it).
  const ImageBounds none{};
  EXPECT_TRUE(geomloss::within_bounds(-1e9, 1e9, none, 0));
  EXPECT_TRUE(geomloss::within_bounds(1e9, -1e9, none, 0));
  EXPECT_TRUE(geomloss::within_bounds(std::nan(""), 0, none, 0));
  // A NaN is outside a finite side.
  EXPECT_FALSE(geomloss::within_bounds(std::nan(""), 10, ImageBounds::pixels(640, 480), 0));
}

// The paper's K = I clips at the real image's border: by hand for fx = 500, fy = 400,
// cx = 320, cy = 240, a 640 x 480 image spans u in [-0.64, 0.64], v in [-0.6, 0.6]; a point
// whose real pixel is inside has normalised coordinates inside, and the reverse.
TEST(WithinBounds, NormalisedBoundsOfTheRealImage) {
  const PinholeIntrinsics K{500, 400, 320, 240};
  const ImageBounds n = ImageBounds::normalised(K, 640, 480);
  EXPECT_DOUBLE_EQ(n.u_min, -0.64);
  EXPECT_DOUBLE_EQ(n.u_max, 0.64);
  EXPECT_DOUBLE_EQ(n.v_min, -0.6);
  EXPECT_DOUBLE_EQ(n.v_max, 0.6);
  const ImageBounds px = ImageBounds::pixels(640, 480);
  for (double u : {-5.0, 0.0, 1.0, 319.5, 639.0, 640.0, 641.0}) {
    for (double v : {-1.0, 0.0, 240.0, 480.0, 480.5}) {
      const double nu = (u - K.cx) / K.fx, nv = (v - K.cy) / K.fy;
      EXPECT_EQ(geomloss::within_bounds(nu, nv, n, 0), geomloss::within_bounds(u, v, px, 0)) << u << " " << v;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Against ceres/rotation.h (double).

TEST(ProjectionVsCeres, TransformIsRotationOfOffsetFromCentre) {
  std::mt19937 rng(31);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 50; ++trial) {
    const double c[3] = {normal(rng), normal(rng), normal(rng)};
    const double q[4] = {normal(rng), normal(rng), normal(rng), normal(rng)};  // not unit
    const double g[3] = {normal(rng), normal(rng), normal(rng)};
    const auto pose = geomloss::world_to_camera(c, q);
    double ours[3];
    geomloss::transform_point(pose, g, ours);
    // R(q) (g - c) by ceres.
    const double d[3] = {g[0] - c[0], g[1] - c[1], g[2] - c[2]};
    double theirs[3];
    ceres::QuaternionRotatePoint(q, d, theirs);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-12);
    // t = -R c, with R from ceres.
    double R[9];
    ceres::QuaternionToRotation(q, R);  // row-major through the pointer API
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(pose.R[3 * r + k], R[3 * r + k], 1e-13);
      EXPECT_NEAR(pose.t[r], -(R[3 * r] * c[0] + R[3 * r + 1] * c[1] + R[3 * r + 2] * c[2]),
                  1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Jet derivative of a projection with respect to the pose (centre 3 + quaternion 4).

TEST(ProjectionJet, PixelDerivativeWrtPoseMatchesCentralDifferences) {
  const PinholeIntrinsics K = test_intrinsics();
  std::mt19937 rng(32);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::array<double, 7> x;
    for (int i = 0; i < 3; ++i) x[i] = normal(rng);
    for (int i = 3; i < 7; ++i) x[i] = normal(rng);
    // A point 3..8 in front of the camera, near the axis.
    const auto pose = geomloss::world_to_camera(x.data(), x.data() + 3);
    const double pc[3] = {uniform(rng), uniform(rng), 5.5 + 2.5 * uniform(rng)};
    double g[3];
    for (int k = 0; k < 3; ++k) {  // g = R^T p_cam + c
      g[k] = pose.R[k] * pc[0] + pose.R[3 + k] * pc[1] + pose.R[6 + k] * pc[2] + x[k];
    }
    const auto f = [&](auto* p) {
      using T = std::decay_t<decltype(p[0])>;
      const auto cam = geomloss::world_to_camera(p, p + 3);
      std::array<T, 2> uv;
      EXPECT_TRUE(geomloss::project_point(cam, K, g, 1e-6, uv.data()));
      return uv;
    };
    expect_jacobian_matches_central_differences<7, 2>(f, x, 1e-6, 1e-6);
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

}  // namespace
