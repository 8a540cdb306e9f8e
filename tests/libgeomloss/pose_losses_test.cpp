// Tests of geomloss/pose_losses.h: hand-computed values for double, float and Jet, the
// invariances of the orientation loss, and Jet derivatives (analytic for the homoscedastic
// loss, central differences for the others).
#include "geomloss/pose_losses.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core_test_support.h"

namespace {

using geomloss::Norm;
using geomloss_test::Close;
using geomloss_test::expect_gradient_matches_central_differences;
using geomloss_test::val;

template <typename T, typename... A>
std::array<T, sizeof...(A)> V(A... a) {
  return {T(static_cast<double>(a))...};
}

template <typename T>
class PoseLossesTyped : public ::testing::Test {};
TYPED_TEST_SUITE(PoseLossesTyped, geomloss_test::ScalarTypes, geomloss_test::ScalarTypeNames);

TYPED_TEST(PoseLossesTyped, PositionLossHandValues) {
  using T = TypeParam;
  // label - pred = (4, 6, 3) - (1, 2, 3) = (3, 4, 0).
  const auto pred = V<T>(1, 2, 3);
  const double label[3] = {4, 6, 3};
  EXPECT_TRUE(Close(geomloss::position_loss(pred.data(), label, Norm::l1()), 7));
  EXPECT_TRUE(Close(geomloss::position_loss(pred.data(), label, Norm::l2()), 5));
  EXPECT_TRUE(Close(geomloss::position_loss(pred.data(), label, Norm::squared_l2()), 25));
  EXPECT_TRUE(Close(geomloss::position_loss(pred.data(), label, Norm::huber(1)), 4.5));
  // A label of the prediction's own type, and the same point: 0.
  const auto same = V<T>(1, 2, 3);
  EXPECT_EQ(val(geomloss::position_loss(pred.data(), same.data(), Norm::l2())), 0.0);
  // Float labels read through T.
  const float flabel[3] = {1, 2, -1};
  EXPECT_TRUE(Close(geomloss::position_loss(pred.data(), flabel, Norm::l1()), 4));
}

TYPED_TEST(PoseLossesTyped, OrientationLossHandValues) {
  using T = TypeParam;
  auto loss = [](std::array<double, 4> pred, std::array<double, 4> label, const Norm& norm) {
    const auto p = V<T>(pred[0], pred[1], pred[2], pred[3]);
    return geomloss::orientation_loss(p.data(), label.data(), norm);
  };
  // Same rotation, prediction scaled by 3: 0.
  EXPECT_EQ(val(loss({3, 0, 0, 0}, {1, 0, 0, 0}, Norm::l1())), 0.0);
  // pred (0, 3, 0, 0) -> (0, 1, 0, 0); label (1, 0, 0, 0): r = (1, -1, 0, 0).
  EXPECT_TRUE(Close(loss({0, 3, 0, 0}, {1, 0, 0, 0}, Norm::l1()), 2));
  EXPECT_TRUE(Close(loss({0, 3, 0, 0}, {1, 0, 0, 0}, Norm::l2()), std::sqrt(2.0)));
  EXPECT_TRUE(Close(loss({0, 3, 0, 0}, {1, 0, 0, 0}, Norm::squared_l2()), 2));
  // The label (-1, 0, 0, 0) is put on w >= 0 first: the same values.
  EXPECT_TRUE(Close(loss({0, 3, 0, 0}, {-1, 0, 0, 0}, Norm::l1()), 2));
  EXPECT_EQ(val(loss({3, 0, 0, 0}, {-1, 0, 0, 0}, Norm::l1())), 0.0);
  // Label (0, 0, 0, -2) -> unit (0, 0, 0, -1) -> tie rule (0, 0, 0, 1).
  EXPECT_TRUE(Close(loss({0, 0, 0, 5}, {0, 0, 0, -2}, Norm::l1()), 0));
  // The prediction is not canonicalised: (0, 0, 0, -1) vs (0, 0, 0, 1) gives r = (0,0,0,2).
  EXPECT_TRUE(Close(loss({0, 0, 0, -1}, {0, 0, 0, -2}, Norm::l1()), 2));
  EXPECT_TRUE(Close(loss({-1, 0, 0, 0}, {1, 0, 0, 0}, Norm::l2()), 2));
  // Label (1, 1, 1, 1) -> (1/2, 1/2, 1/2, 1/2); pred (2, 0, 0, 0) -> (1, 0, 0, 0):
  // r = (-1/2, 1/2, 1/2, 1/2), L1 = 2, L2 = 1.
  EXPECT_TRUE(Close(loss({2, 0, 0, 0}, {1, 1, 1, 1}, Norm::l1()), 2));
  EXPECT_TRUE(Close(loss({2, 0, 0, 0}, {1, 1, 1, 1}, Norm::l2()), 1));
  // pred (1, 2, 2, 4) -> (0.2, 0.4, 0.4, 0.8); label identity: r = (0.8, -0.4, -0.4, -0.8),
  // L1 = 2.4, L2^2 = 0.64 + 0.16 + 0.16 + 0.64 = 1.6.
  EXPECT_TRUE(Close(loss({1, 2, 2, 4}, {1, 0, 0, 0}, Norm::l1()), 2.4));
  EXPECT_TRUE(Close(loss({1, 2, 2, 4}, {1, 0, 0, 0}, Norm::squared_l2()), 1.6));
  EXPECT_TRUE(Close(loss({1, 2, 2, 4}, {1, 0, 0, 0}, Norm::l2()), std::sqrt(1.6)));
}

TYPED_TEST(PoseLossesTyped, OrientationLossInvariances) {
  using T = TypeParam;
  std::mt19937 rng(21);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    std::array<double, 4> qp, ql;
    for (int i = 0; i < 4; ++i) {
      qp[i] = normal(rng);
      ql[i] = normal(rng);
    }
    if (ql[0] < 0.1 && ql[0] > -0.1) ql[0] = 0.5;  // keep off the w == 0 tie
    std::array<T, 4> p, p2;
    std::array<double, 4> ml, l3;
    for (int i = 0; i < 4; ++i) {
      p[i] = T(qp[i]);
      p2[i] = T(2 * qp[i]);
      ml[i] = -ql[i];
      l3[i] = 3 * ql[i];
    }
    for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::huber(0.3)}) {
      const double base = val(geomloss::orientation_loss(p.data(), ql.data(), norm));
      // q_pred and 2 q_pred: the prediction is normalised inside.
      EXPECT_TRUE(Close(geomloss::orientation_loss(p2.data(), ql.data(), norm), base, 4));
      // label and -label: the label is canonicalised.
      EXPECT_TRUE(Close(geomloss::orientation_loss(p.data(), ml.data(), norm), base, 4));
      // 3 label: the label is normalised.
      EXPECT_TRUE(Close(geomloss::orientation_loss(p.data(), l3.data(), norm), base, 4));
    }
  }
}

TYPED_TEST(PoseLossesTyped, OrientationLossRejectsZeroQuaternions) {
  using T = TypeParam;
  const auto zero = V<T>(0, 0, 0, 0);
  const auto one = V<T>(1, 0, 0, 0);
  const double zero_label[4] = {0, 0, 0, 0};
  const double one_label[4] = {1, 0, 0, 0};
  EXPECT_THROW(geomloss::orientation_loss(zero.data(), one_label, Norm::l1()),
               std::invalid_argument);
  EXPECT_THROW(geomloss::orientation_loss(one.data(), zero_label, Norm::l1()),
               std::invalid_argument);
}

TYPED_TEST(PoseLossesTyped, BetaWeightedLoss) {
  using T = TypeParam;
  // 1.5 + 500 * 0.01 = 6.5.
  EXPECT_TRUE(Close(geomloss::beta_weighted_loss(T(1.5), T(0.01), 500), 6.5));
  EXPECT_TRUE(Close(geomloss::beta_weighted_loss(T(1.5), T(0.01), 0), 1.5));
  EXPECT_TRUE(Close(geomloss::beta_weighted_loss(T(0), T(2), 250), 500));
}

TYPED_TEST(PoseLossesTyped, HomoscedasticLossHandValues) {
  using T = TypeParam;
  // s = 0: L_x + L_q.
  EXPECT_TRUE(Close(geomloss::homoscedastic_loss(T(2), T(0.5), T(0), T(0)), 2.5));
  // The paper's initialisation s_x = 0, s_q = -3: 2 * 1 + 0 + 0.5 e^3 - 3 = 0.5 e^3 - 1,
  // e^3 = 20.085536923187668.
  EXPECT_TRUE(Close(geomloss::homoscedastic_loss(T(2), T(0.5), T(0), T(-3)),
                    0.5 * 20.085536923187668 - 1));
  // s_x = ln 2, s_q = ln 4: 2/2 + ln 2 + 0.5/4 + ln 4 = 1.125 + 3 ln 2.
  EXPECT_TRUE(Close(geomloss::homoscedastic_loss(T(2), T(0.5), T(std::log(2.0)),
                                                 T(std::log(4.0))),
                    1.125 + 3 * 0.69314718055994531));
}

// ---------------------------------------------------------------------------------------
// Jet derivatives.

TEST(PoseLossesJet, HomoscedasticGradientIsAnalytic) {
  using J = ceres::Jet<double, 4>;
  for (const auto& x : std::array<std::array<double, 4>, 4>{
           {{2, 0.5, 0, -3}, {1.3, 0.02, 0.7, -2}, {0.1, 4, -1, 2}, {3, 3, std::log(3.0), 0}}}) {
    const J lx(x[0], 0), lq(x[1], 1), sx(x[2], 2), sq(x[3], 3);
    const J loss = geomloss::homoscedastic_loss(lx, lq, sx, sq);
    EXPECT_NEAR(loss.a, x[0] * std::exp(-x[2]) + x[2] + x[1] * std::exp(-x[3]) + x[3], 1e-12);
    // d/dL = exp(-s), d/ds = -L exp(-s) + 1.
    EXPECT_NEAR(loss.v[0], std::exp(-x[2]), 1e-12);
    EXPECT_NEAR(loss.v[1], std::exp(-x[3]), 1e-12);
    EXPECT_NEAR(loss.v[2], -x[0] * std::exp(-x[2]) + 1, 1e-12);
    EXPECT_NEAR(loss.v[3], -x[1] * std::exp(-x[3]) + 1, 1e-12);
  }
  // At s = ln L the loss is stationary in s: 3 exp(-ln 3) = 1.
  const J s(std::log(3.0), 0);
  const J at_min = geomloss::homoscedastic_loss(J(3.0), J(1.0), s, J(0.0));
  EXPECT_NEAR(at_min.v[0], 0.0, 1e-15);
}

TEST(PoseLossesJet, BetaWeightedGradient) {
  using J = ceres::Jet<double, 2>;
  const J loss = geomloss::beta_weighted_loss(J(1.5, 0), J(0.01, 1), 500);
  EXPECT_EQ(loss.v[0], 1.0);
  EXPECT_EQ(loss.v[1], 500.0);
}

TEST(PoseLossesJet, PositionLossMatchesCentralDifferences) {
  const double label[3] = {0.4, -1.1, 2.0};
  for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(0.5)}) {
    SCOPED_TRACE(norm.name());
    expect_gradient_matches_central_differences<3>(
        [&](auto* p) { return geomloss::position_loss(p, label, norm); }, {1.0, 0.5, -0.3});
  }
  // L2: d/dx_pred = -(label - pred)/|label - pred| = (pred - label)/|.|, here (3, 4, 0) / 5
  // with pred - label = (3, 4, 0).
  using J = ceres::Jet<double, 3>;
  const J pred[3] = {J(3.4, 0), J(2.9, 1), J(2.0, 2)};
  const J l2 = geomloss::position_loss(pred, label, Norm::l2());
  EXPECT_NEAR(l2.a, 5, 1e-12);
  EXPECT_NEAR(l2.v[0], 0.6, 1e-12);
  EXPECT_NEAR(l2.v[1], 0.8, 1e-12);
  EXPECT_NEAR(l2.v[2], 0.0, 1e-12);
  // Exactly at the label: finite.
  const J at[3] = {J(0.4, 0), J(-1.1, 1), J(2.0, 2)};
  EXPECT_TRUE(geomloss_test::all_finite(geomloss::position_loss(at, label, Norm::l2())));
}

TEST(PoseLossesJet, OrientationLossMatchesCentralDifferences) {
  std::mt19937 rng(22);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 10; ++trial) {
    std::array<double, 4> qp;
    double ql[4];
    for (int i = 0; i < 4; ++i) {
      qp[i] = normal(rng);
      ql[i] = normal(rng);
    }
    for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(0.3)}) {
      SCOPED_TRACE(norm.name());
      expect_gradient_matches_central_differences<4>(
          [&](auto* p) { return geomloss::orientation_loss(p, ql, norm); }, qp);
    }
  }
  // Exactly at the label: finite (L2 at zero residual).
  using J = ceres::Jet<double, 4>;
  const double label[4] = {0.5, 0.5, -0.5, 0.5};
  const J pred[4] = {J(1.0, 0), J(1.0, 1), J(-1.0, 2), J(1.0, 3)};
  const J loss = geomloss::orientation_loss(pred, label, Norm::l2());
  EXPECT_NEAR(loss.a, 0.0, 1e-15);
  EXPECT_TRUE(geomloss_test::all_finite(loss));
}

}  // namespace
