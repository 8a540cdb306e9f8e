// Tests of geomloss/reprojection.h: hand-computed residuals and image losses for double,
// float and Jet, every exclusion rule, the empty case, and the Jet derivative of the image
// loss with respect to the 7 pose parameters against central differences.
#include "geomloss/reprojection.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "core_test_support.h"

namespace {

using geomloss::ImageBounds;
using geomloss::Norm;
using geomloss::PinholeIntrinsics;
using geomloss::ReprojectionOptions;
using geomloss::WorldToCamera;
using geomloss_test::Close;
using geomloss_test::val;

// fx = fy = 100, principal point (320, 240), a 640 x 480 image.
PinholeIntrinsics hand_K() {
  PinholeIntrinsics K;
  K.fx = 100;
  K.fy = 100;
  K.cx = 320;
  K.cy = 240;
  return K;
}
const ImageBounds kBounds = ImageBounds::pixels(640, 480);

// A camera with identity orientation (looking down world +z) at centre c.
template <typename T>
WorldToCamera<T> camera_at(double x, double y, double z) {
  const T c[3] = {T(x), T(y), T(z)};
  const T q[4] = {T(1), T(0), T(0), T(0)};
  return geomloss::world_to_camera(c, q);
}

ReprojectionOptions with_norm(const Norm& norm) {
  ReprojectionOptions options;
  options.norm = norm;
  return options;
}

// The three hand points. Label camera at the origin, predicted camera at (0.1, -0.2, 0),
// both with identity orientation; u = 100 X/Z + 320, v = 100 Y/Z + 240.
//   g1 = (0, 0, 10):  label (320, 240); pred (-0.1, 0.2, 10) -> (319, 242);   r = (-1, 2)
//   g2 = (1, 2, 5):   label (340, 280); pred (0.9, 2.2, 5)   -> (338, 284);   r = (-2, 4)
//   g3 = (-2, 1, 4):  label (270, 265); pred (-2.1, 1.2, 4)  -> (267.5, 270); r = (-2.5, 5)
const double kHandPoints[9] = {0, 0, 10, 1, 2, 5, -2, 1, 4};
const double kHandResiduals[3][2] = {{-1, 2}, {-2, 4}, {-2.5, 5}};

template <typename T>
class ReprojectionTyped : public ::testing::Test {};
TYPED_TEST_SUITE(ReprojectionTyped, geomloss_test::ScalarTypes, geomloss_test::ScalarTypeNames);

TYPED_TEST(ReprojectionTyped, ResidualHandValues) {
  using T = TypeParam;
  const auto pred = camera_at<T>(0.1, -0.2, 0);
  const auto label = camera_at<double>(0, 0, 0);
  for (int i = 0; i < 3; ++i) {
    T r[2];
    ASSERT_TRUE(geomloss::reprojection_residual(pred, label, hand_K(), kBounds,
                                                kHandPoints + 3 * i, ReprojectionOptions{}, r));
    // r = pi(pred) - pi(label).
    EXPECT_TRUE(Close(r[0], kHandResiduals[i][0], 10)) << "point " << i;
    EXPECT_TRUE(Close(r[1], kHandResiduals[i][1], 10)) << "point " << i;
  }
}

TYPED_TEST(ReprojectionTyped, ImageLossHandMeans) {
  using T = TypeParam;
  const auto pred = camera_at<T>(0.1, -0.2, 0);
  const auto label = camera_at<double>(0, 0, 0);
  std::int64_t used = -1;
  // L1 = |du| + |dv|: 3, 6, 7.5 -> mean 16.5 / 3 = 5.5.
  EXPECT_TRUE(Close(geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                      kHandPoints, 3, with_norm(Norm::l1()),
                                                      &used),
                    5.5, 10));
  EXPECT_EQ(used, 3);
  // The first two only: (3 + 6) / 2 = 4.5.
  EXPECT_TRUE(Close(geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                      kHandPoints, 2, with_norm(Norm::l1()),
                                                      &used),
                    4.5, 10));
  EXPECT_EQ(used, 2);
  // L2: sqrt 5, 2 sqrt 5, 2.5 sqrt 5 -> mean 5.5 sqrt(5) / 3.
  EXPECT_TRUE(Close(geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                      kHandPoints, 3, with_norm(Norm::l2()),
                                                      &used),
                    5.5 * std::sqrt(5.0) / 3, 10));
  // Squared L2: 5, 20, 31.25 -> mean 18.75.
  EXPECT_TRUE(Close(geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                      kHandPoints, 3,
                                                      with_norm(Norm::squared_l2()), &used),
                    18.75, 10));
  // Huber(delta = 5) on |r| = sqrt 5 (inside: 2.5), 2 sqrt 5 (inside: 10),
  // 2.5 sqrt 5 = 5.59 (outside: 5 (2.5 sqrt 5 - 2.5)) -> mean of the three.
  const double huber = (2.5 + 10 + 5 * (2.5 * std::sqrt(5.0) - 2.5)) / 3;
  EXPECT_TRUE(Close(geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                      kHandPoints, 3,
                                                      with_norm(Norm::huber(5)), &used),
                    huber, 10));
}

TYPED_TEST(ReprojectionTyped, ExclusionRules) {
  using T = TypeParam;
  const PinholeIntrinsics K = hand_K();
  const ReprojectionOptions options;
  T r[2] = {T(-7), T(-7)};
  const double ahead[3] = {0, 0, 10};
  // Behind the predicted camera (pred at z = 12 looks down +z; the point is 2 behind it).
  EXPECT_FALSE(geomloss::reprojection_residual(camera_at<T>(0, 0, 12), camera_at<double>(0, 0, 0),
                                               K, kBounds, ahead, options, r));
  // Behind the label camera.
  EXPECT_FALSE(geomloss::reprojection_residual(camera_at<T>(0, 0, 0), camera_at<double>(0, 0, 12),
                                               K, kBounds, ahead, options, r));
  EXPECT_EQ(val(r[0]), -7.0);  // r is left unset
  // g = (3, 0, 1). Pred at (-0.5, 0, 0): 100 * 3.5 + 320 = 670 > 640, outside: excluded
  // although the label's 620 is inside.
  const double side[3] = {3, 0, 1};
  EXPECT_FALSE(geomloss::reprojection_residual(camera_at<T>(-0.5, 0, 0),
                                               camera_at<double>(0, 0, 0), K, kBounds, side,
                                               options, r));
  // Swapped: only the prediction is bounds-tested, so a label outside the image is used:
  // r = 620 - 670 = -50.
  ASSERT_TRUE(geomloss::reprojection_residual(camera_at<T>(0, 0, 0),
                                              camera_at<double>(-0.5, 0, 0), K, kBounds, side,
                                              options, r));
  EXPECT_TRUE(Close(r[0], -50, 10));
  EXPECT_TRUE(Close(r[1], 0, 10));
  // Pred at (-0.22, 0, 0): u = 100 * 3.22 + 320 = 642, 2 px outside the image.
  // margin 0 or 1: excluded; margin 5: accepted with r = 642 - 620 = 22.
  ReprojectionOptions m;
  for (double margin : {0.0, 1.0}) {
    m.margin = margin;
    EXPECT_FALSE(geomloss::reprojection_residual(camera_at<T>(-0.22, 0, 0),
                                                 camera_at<double>(0, 0, 0), K, kBounds, side,
                                                 m, r))
        << "margin " << margin;
  }
  m.margin = 5;
  ASSERT_TRUE(geomloss::reprojection_residual(camera_at<T>(-0.22, 0, 0),
                                              camera_at<double>(0, 0, 0), K, kBounds, side, m,
                                              r));
  EXPECT_TRUE(Close(r[0], 22, 10));
  // Bounds disabled (width, height <= 0): accepted however far out.
  EXPECT_TRUE(geomloss::reprojection_residual(camera_at<T>(-50, 0, 0), camera_at<double>(0, 0, 0),
                                              K, ImageBounds{}, side, options, r));
  // min_depth: a point 0.5 in front of both is used by default, not with min_depth 1.
  const double near[3] = {0, 0, 0.5};
  EXPECT_TRUE(geomloss::reprojection_residual(camera_at<T>(0, 0, 0), camera_at<double>(0, 0, 0),
                                              K, kBounds, near, options, r));
  ReprojectionOptions deep;
  deep.min_depth = 1;
  EXPECT_FALSE(geomloss::reprojection_residual(camera_at<T>(0, 0, 0),
                                               camera_at<double>(0, 0, 0), K, kBounds, near,
                                               deep, r));
}

TYPED_TEST(ReprojectionTyped, ExcludedPointsDoNotCountInTheMean) {
  using T = TypeParam;
  // The three hand points plus one behind both cameras and one outside the predicted image.
  // Pred (0.1, -0.2, 0): (10, 0, 1) -> u = 100 * 9.9 + 320 = 1310, outside.
  std::vector<double> points(kHandPoints, kHandPoints + 9);
  points.insert(points.end(), {0, 0, -5, 10, 0, 1});
  std::int64_t used = -1;
  const T loss = geomloss::image_reprojection_loss(camera_at<T>(0.1, -0.2, 0),
                                                   camera_at<double>(0, 0, 0), hand_K(), kBounds,
                                                   points.data(), 5, with_norm(Norm::l1()), &used);
  EXPECT_EQ(used, 3);
  EXPECT_TRUE(Close(loss, 5.5, 10));
}

TYPED_TEST(ReprojectionTyped, NoUsedPointsGivesZeroNotNaN) {
  using T = TypeParam;
  std::int64_t used = -1;
  // Every point behind both cameras.
  const double behind[6] = {0, 0, -1, 1, 1, -3};
  const T loss = geomloss::image_reprojection_loss(camera_at<T>(0.1, 0, 0),
                                                   camera_at<double>(0, 0, 0), hand_K(), kBounds,
                                                   behind, 2, ReprojectionOptions{}, &used);
  EXPECT_EQ(used, 0);
  EXPECT_EQ(val(loss), 0.0);
  // No points at all.
  used = -1;
  const T empty = geomloss::image_reprojection_loss(camera_at<T>(0.1, 0, 0),
                                                    camera_at<double>(0, 0, 0), hand_K(),
                                                    kBounds, static_cast<const double*>(nullptr),
                                                    0, ReprojectionOptions{}, &used);
  EXPECT_EQ(used, 0);
  EXPECT_EQ(val(empty), 0.0);
}

TYPED_TEST(ReprojectionTyped, IdenticalPosesGiveZero) {
  using T = TypeParam;
  const double c[3] = {0.3, -0.1, 0.2};
  const double q[4] = {0.9, 0.1, -0.2, 0.05};
  const T cT[3] = {T(c[0]), T(c[1]), T(c[2])};
  const T qT[4] = {T(q[0]), T(q[1]), T(q[2]), T(q[3])};
  const auto pred = geomloss::world_to_camera(cT, qT);
  const auto label = geomloss::world_to_camera(c, q);
  // Points 4..8 in front of this camera, near the axis (g = R^T p + c).
  std::vector<double> points;
  for (int i = 0; i < 6; ++i) {
    const double p[3] = {0.2 * (i - 3), 0.1 * (i % 3 - 1), 4.0 + i * 0.8};
    for (int k = 0; k < 3; ++k) {
      points.push_back(label.R[k] * p[0] + label.R[3 + k] * p[1] + label.R[6 + k] * p[2] + c[k]);
    }
  }
  for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(), Norm::tukey()}) {
    std::int64_t used = -1;
    const T loss = geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds,
                                                     points.data(), 6, with_norm(norm), &used);
    EXPECT_EQ(used, 6) << norm.name();
    EXPECT_TRUE(Close(loss, 0.0, 1000)) << norm.name();
  }
}

// Mixed scalar types: float label, float points, double prediction.
TEST(Reprojection, MixedScalarTypes) {
  const auto pred = camera_at<double>(0.1, -0.2, 0);
  const auto label = camera_at<float>(0, 0, 0);
  const float points[9] = {0, 0, 10, 1, 2, 5, -2, 1, 4};
  std::int64_t used = -1;
  const double loss = geomloss::image_reprojection_loss(pred, label, hand_K(), kBounds, points, 3,
                                                        with_norm(Norm::l1()), &used);
  EXPECT_EQ(used, 3);
  EXPECT_NEAR(loss, 5.5, 1e-4);
}

// ---------------------------------------------------------------------------------------
// Jet derivative of the image loss wrt the predicted pose: p[0..2] the centre, p[3..6] the
// quaternion (w, x, y, z, not necessarily unit).

struct Scene {
  PinholeIntrinsics K;
  ImageBounds bounds = ImageBounds::pixels(640, 480);
  WorldToCamera<double> label;
  std::vector<double> points;
  std::array<double, 7> pred;  // centre, quaternion
};

// A random label camera, n points well inside its image (u in [120, 520], v in [100, 380],
// depth 4..10), and a prediction a few centimetres and about a degree away.
Scene random_scene(std::mt19937& rng, int n) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0, 1);
  Scene s;
  s.K.fx = 500;
  s.K.fy = 480;
  s.K.cx = 320;
  s.K.cy = 240;
  double c[3], q[4];
  for (double& v : c) v = normal(rng);
  for (double& v : q) v = normal(rng);
  s.label = geomloss::world_to_camera(c, q);
  for (int i = 0; i < n; ++i) {
    const double u = 120 + 400 * uniform(rng), v = 100 + 280 * uniform(rng);
    const double z = 4 + 6 * uniform(rng);
    const double p[3] = {(u - s.K.cx) / s.K.fx * z, (v - s.K.cy) / s.K.fy * z, z};
    for (int k = 0; k < 3; ++k) {
      s.points.push_back(s.label.R[k] * p[0] + s.label.R[3 + k] * p[1] + s.label.R[6 + k] * p[2] +
                         c[k]);
    }
  }
  const double scale = 0.5 + uniform(rng);  // the predicted quaternion's length
  for (int k = 0; k < 3; ++k) s.pred[k] = c[k] + 0.05 * normal(rng);
  for (int k = 0; k < 4; ++k) s.pred[3 + k] = scale * (q[k] + 0.01 * normal(rng));
  return s;
}

// c = -R^T t.
std::array<double, 3> camera_centre(const WorldToCamera<double>& pose) {
  std::array<double, 3> c;
  for (int k = 0; k < 3; ++k) {
    c[k] = -(pose.R[k] * pose.t[0] + pose.R[3 + k] * pose.t[1] + pose.R[6 + k] * pose.t[2]);
  }
  return c;
}

void check_loss_derivative(const Scene& s, const Norm& norm) {
  const ReprojectionOptions options = with_norm(norm);
  const auto n = static_cast<std::int64_t>(s.points.size() / 3);
  const auto f = [&](auto* p) {
    const auto pred = geomloss::world_to_camera(p, p + 3);
    std::int64_t used = -1;
    const auto loss = geomloss::image_reprojection_loss(pred, s.label, s.K, s.bounds,
                                                        s.points.data(), n, options, &used);
    EXPECT_EQ(used, n) << "the used set changed";
    return loss;
  };
  geomloss_test::expect_gradient_matches_central_differences<7>(f, s.pred, 1e-6, 1e-6);
}

TEST(ReprojectionJet, ImageLossDerivativeWrtPoseMatchesCentralDifferences) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 10; ++trial) {
    const Scene s = random_scene(rng, 3 + trial);
    for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(3),
                             Norm::tukey(8)}) {
      SCOPED_TRACE(norm.name() + " trial " + std::to_string(trial));
      check_loss_derivative(s, norm);
    }
  }
}

TEST(ReprojectionJet, ExcludedPointsContributeNoDerivative) {
  // Adding a point behind both cameras changes neither the loss nor its gradient.
  std::mt19937 rng(42);
  Scene s = random_scene(rng, 4);
  using J = ceres::Jet<double, 7>;
  J p[7];
  for (int i = 0; i < 7; ++i) p[i] = J(s.pred[i], i);
  const auto pred = geomloss::world_to_camera(p, p + 3);
  std::int64_t used = -1;
  const J base = geomloss::image_reprojection_loss(pred, s.label, s.K, s.bounds, s.points.data(),
                                                   4, ReprojectionOptions{}, &used);
  EXPECT_EQ(used, 4);
  // The camera centre minus 3 times its viewing direction (row 3 of R) is behind it.
  const std::array<double, 3> c = camera_centre(s.label);
  for (int k = 0; k < 3; ++k) s.points.push_back(c[k] - 3 * s.label.R[6 + k]);
  const J more = geomloss::image_reprojection_loss(pred, s.label, s.K, s.bounds, s.points.data(),
                                                   5, ReprojectionOptions{}, &used);
  EXPECT_EQ(used, 4);
  EXPECT_NEAR(more.a, base.a, 1e-12);
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(more.v[i], base.v[i], 1e-12);
}

TEST(ReprojectionJet, IdenticalPosesHaveFiniteDerivative) {
  // Zero residuals: L1 and L2 have kinks there; the Jet must still be finite.
  std::mt19937 rng(43);
  Scene s = random_scene(rng, 5);
  const std::array<double, 3> c = camera_centre(s.label);
  // Recover the label quaternion from its matrix.
  double ql[4];
  geomloss::rotation_matrix_to_quaternion(s.label.R, ql);
  using J = ceres::Jet<double, 7>;
  J p[7];
  for (int i = 0; i < 3; ++i) p[i] = J(c[i], i);
  for (int i = 0; i < 4; ++i) p[3 + i] = J(ql[i], 3 + i);
  const auto pred = geomloss::world_to_camera(p, p + 3);
  for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::huber(), Norm::tukey()}) {
    std::int64_t used = -1;
    const J loss = geomloss::image_reprojection_loss(pred, s.label, s.K, s.bounds,
                                                     s.points.data(), 5, with_norm(norm), &used);
    EXPECT_EQ(used, 5);
    EXPECT_NEAR(loss.a, 0.0, 1e-9) << norm.name();
    EXPECT_TRUE(geomloss_test::all_finite(loss)) << norm.name() << ": " << loss;
  }
}

}  // namespace
