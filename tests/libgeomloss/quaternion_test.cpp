// Tests of geomloss/quaternion.h: hand-computed values for double, float and Jet, ceres/
// rotation.h as a second implementation, and Jet derivatives against central differences.
#include "geomloss/quaternion.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <ceres/rotation.h>

#include "core_test_support.h"

namespace {

using geomloss_test::Close;
using geomloss_test::expect_gradient_matches_central_differences;
using geomloss_test::expect_jacobian_matches_central_differences;
using geomloss_test::val;

constexpr double kPi = 3.14159265358979323846;
const double kS = std::sqrt(0.5);  // cos 45 deg = sin 45 deg

template <typename T>
std::array<T, 4> Q(double w, double x, double y, double z) {
  return {T(w), T(x), T(y), T(z)};
}

template <typename T>
std::array<T, 3> P(double x, double y, double z) {
  return {T(x), T(y), T(z)};
}

// Rotation by `angle` radians about the unit axis n: (cos a/2, sin a/2 n).
std::array<double, 4> axis_angle(double angle, double nx, double ny, double nz) {
  const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
  const double s = std::sin(angle / 2) / n;
  return {std::cos(angle / 2), s * nx, s * ny, s * nz};
}

std::array<double, 4> random_unit_quaternion(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::array<double, 4> q;
  double n2 = 0;
  for (double& c : q) {
    c = normal(rng);
    n2 += c * c;
  }
  for (double& c : q) c /= std::sqrt(n2);
  return q;
}

std::array<double, 3> random_unit_vector(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::array<double, 3> v{normal(rng), normal(rng), normal(rng)};
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (double& c : v) c /= n;
  return v;
}

// +1 when a == b, -1 when a == -b (to within tol), 0 otherwise.
int same_up_to_sign(const std::array<double, 4>& a, const std::array<double, 4>& b,
                    double tol) {
  double dp = 0, dm = 0;
  for (int i = 0; i < 4; ++i) {
    dp = std::max(dp, std::abs(a[i] - b[i]));
    dm = std::max(dm, std::abs(a[i] + b[i]));
  }
  if (dp <= tol) return 1;
  if (dm <= tol) return -1;
  return 0;
}

// ---------------------------------------------------------------------------------------
// Hand-computed values, for double, float and Jet.

template <typename T>
class QuaternionTyped : public ::testing::Test {};
TYPED_TEST_SUITE(QuaternionTyped, geomloss_test::ScalarTypes, geomloss_test::ScalarTypeNames);

TYPED_TEST(QuaternionTyped, NormAndSquaredNorm) {
  using T = TypeParam;
  // 1 + 4 + 4 + 16 = 25, |q| = 5.
  const auto q = Q<T>(1, 2, 2, 4);
  EXPECT_TRUE(Close(geomloss::quaternion_squared_norm(q.data()), 25.0));
  EXPECT_TRUE(Close(geomloss::quaternion_norm(q.data()), 5.0));
  const auto zero = Q<T>(0, 0, 0, 0);
  EXPECT_TRUE(Close(geomloss::quaternion_norm(zero.data()), 0.0));
}

TYPED_TEST(QuaternionTyped, NormalizeHandValues) {
  using T = TypeParam;
  T out[4];
  // (1, 2, 2, 4) / 5.
  const auto q = Q<T>(1, 2, 2, 4);
  geomloss::quaternion_normalize(q.data(), out);
  EXPECT_TRUE(Close(out[0], 0.2));
  EXPECT_TRUE(Close(out[1], 0.4));
  EXPECT_TRUE(Close(out[2], 0.4));
  EXPECT_TRUE(Close(out[3], 0.8));
  // The sign is kept: (0, 0, 0, -3) -> (0, 0, 0, -1), no hemisphere change here.
  const auto r = Q<T>(0, 0, 0, -3);
  geomloss::quaternion_normalize(r.data(), out);
  EXPECT_TRUE(Close(out[0], 0.0));
  EXPECT_TRUE(Close(out[3], -1.0));
  // Tiny but non-zero quaternions are normalisable.
  const auto tiny = Q<T>(0, 3e-10, 0, 4e-10);
  geomloss::quaternion_normalize(tiny.data(), out);
  EXPECT_TRUE(Close(out[1], 0.6));
  EXPECT_TRUE(Close(out[3], 0.8));
}

TYPED_TEST(QuaternionTyped, NormalizeRejectsZeroAndNonFinite) {
  using T = TypeParam;
  T out[4];
  const auto zero = Q<T>(0, 0, 0, 0);
  EXPECT_THROW(geomloss::quaternion_normalize(zero.data(), out), std::invalid_argument);
  try {
    geomloss::quaternion_normalize(zero.data(), out);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("quaternion_normalize"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("non-zero"));
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto with_nan = Q<T>(1, nan, 0, 0);
  EXPECT_THROW(geomloss::quaternion_normalize(with_nan.data(), out), std::invalid_argument);
  const auto all_nan = Q<T>(nan, nan, nan, nan);
  EXPECT_THROW(geomloss::quaternion_normalize(all_nan.data(), out), std::invalid_argument);
  const auto with_inf = Q<T>(inf, 0, 0, 0);
  EXPECT_THROW(geomloss::quaternion_normalize(with_inf.data(), out), std::invalid_argument);
}

TYPED_TEST(QuaternionTyped, CanonicalHemisphere) {
  using T = TypeParam;
  T out[4];
  auto expect = [&](std::array<double, 4> in, std::array<double, 4> want) {
    const auto q = Q<T>(in[0], in[1], in[2], in[3]);
    geomloss::quaternion_canonical_hemisphere(q.data(), out);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(val(out[i]), val(T(want[i]))) << "component " << i;
  };
  // w > 0: unchanged.
  expect({0.5, -0.5, 0.5, -0.5}, {0.5, -0.5, 0.5, -0.5});
  // w < 0: negated, so w > 0.
  expect({-0.5, 0.5, -0.5, 0.5}, {0.5, -0.5, 0.5, -0.5});
  expect({-1, 0, 0, 0}, {1, 0, 0, 0});
  // w == 0 tie: the first non-zero of (x, y, z) is made positive.
  expect({0, 1, 0, 0}, {0, 1, 0, 0});
  expect({0, -1, 0, 0}, {0, 1, 0, 0});
  expect({0, 0, -1, 0}, {0, 0, 1, 0});
  expect({0, 0, 0, -1}, {0, 0, 0, 1});
  expect({0, -0.6, 0.8, 0}, {0, 0.6, -0.8, 0});
  expect({0, 0.6, -0.8, 0}, {0, 0.6, -0.8, 0});
  expect({0, 0, 0.6, -0.8}, {0, 0, 0.6, -0.8});
  expect({0, 0, -0.6, 0.8}, {0, 0, 0.6, -0.8});
  // -0.0 counts as 0 for the tie: (-0, 0, 0, -1) -> (0, 0, 0, 1).
  const auto negzero = Q<T>(-0.0, 0, 0, -1);
  geomloss::quaternion_canonical_hemisphere(negzero.data(), out);
  EXPECT_EQ(val(out[3]), 1.0);
  // q and -q always give the same representative.
  const auto a = Q<T>(0, 0.36, -0.48, 0.8);
  const auto b = Q<T>(-0.0, -0.36, 0.48, -0.8);
  T ca[4], cb[4];
  geomloss::quaternion_canonical_hemisphere(a.data(), ca);
  geomloss::quaternion_canonical_hemisphere(b.data(), cb);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(val(ca[i]), val(cb[i]));
}

TYPED_TEST(QuaternionTyped, Conjugate) {
  using T = TypeParam;
  const auto q = Q<T>(0.1, -0.2, 0.3, -0.4);
  T out[4];
  geomloss::quaternion_conjugate(q.data(), out);
  EXPECT_EQ(val(out[0]), val(T(0.1)));
  EXPECT_EQ(val(out[1]), val(T(0.2)));
  EXPECT_EQ(val(out[2]), val(T(-0.3)));
  EXPECT_EQ(val(out[3]), val(T(0.4)));
}

TYPED_TEST(QuaternionTyped, ProductHandValues) {
  using T = TypeParam;
  T out[4];
  // i j = k, j i = -k, k i = j, i i = -1.
  const auto i = Q<T>(0, 1, 0, 0), j = Q<T>(0, 0, 1, 0), k = Q<T>(0, 0, 0, 1);
  geomloss::quaternion_product(i.data(), j.data(), out);
  EXPECT_TRUE(Close(out[0], 0) && Close(out[1], 0) && Close(out[2], 0) && Close(out[3], 1));
  geomloss::quaternion_product(j.data(), i.data(), out);
  EXPECT_TRUE(Close(out[0], 0) && Close(out[1], 0) && Close(out[2], 0) && Close(out[3], -1));
  geomloss::quaternion_product(k.data(), i.data(), out);
  EXPECT_TRUE(Close(out[0], 0) && Close(out[1], 0) && Close(out[2], 1) && Close(out[3], 0));
  geomloss::quaternion_product(i.data(), i.data(), out);
  EXPECT_TRUE(Close(out[0], -1) && Close(out[1], 0) && Close(out[2], 0) && Close(out[3], 0));
  // (1 + 2i + 3j + 4k)(5 + 6i + 7j + 8k):
  //   w = 5 - 12 - 21 - 32 = -60
  //   x = 1*6 + 2*5 + 3*8 - 4*7 = 12
  //   y = 1*7 - 2*8 + 3*5 + 4*6 = 30
  //   z = 1*8 + 2*7 - 3*6 + 4*5 = 24
  const auto a = Q<T>(1, 2, 3, 4), b = Q<T>(5, 6, 7, 8);
  geomloss::quaternion_product(a.data(), b.data(), out);
  EXPECT_TRUE(Close(out[0], -60));
  EXPECT_TRUE(Close(out[1], 12));
  EXPECT_TRUE(Close(out[2], 30));
  EXPECT_TRUE(Close(out[3], 24));
  // The identity is neutral on both sides.
  const auto one = Q<T>(1, 0, 0, 0);
  geomloss::quaternion_product(one.data(), a.data(), out);
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(Close(out[c], c + 1.0));
  geomloss::quaternion_product(a.data(), one.data(), out);
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(Close(out[c], c + 1.0));
  // q q* = |q|^2 = 1 + 4 + 9 + 16 = 30.
  T conj[4];
  geomloss::quaternion_conjugate(a.data(), conj);
  geomloss::quaternion_product(a.data(), conj, out);
  EXPECT_TRUE(Close(out[0], 30) && Close(out[1], 0) && Close(out[2], 0) && Close(out[3], 0));
}

TYPED_TEST(QuaternionTyped, UnitRotatePointHandValues) {
  using T = TypeParam;
  T out[3];
  auto rotate = [&](std::array<double, 4> qd, std::array<double, 3> pd,
                    std::array<double, 3> want) {
    const auto q = Q<T>(qd[0], qd[1], qd[2], qd[3]);
    const auto p = P<T>(pd[0], pd[1], pd[2]);
    geomloss::unit_quaternion_rotate_point(q.data(), p.data(), out);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(Close(out[c], want[c])) << "component " << c;
  };
  // Identity.
  rotate({1, 0, 0, 0}, {1, 2, 3}, {1, 2, 3});
  // 90 deg about z, q = (cos 45, 0, 0, sin 45): x -> y, y -> -x, z fixed.
  rotate({kS, 0, 0, kS}, {1, 0, 0}, {0, 1, 0});
  rotate({kS, 0, 0, kS}, {0, 1, 0}, {-1, 0, 0});
  rotate({kS, 0, 0, kS}, {0, 0, 1}, {0, 0, 1});
  rotate({kS, 0, 0, kS}, {1, 2, 3}, {-2, 1, 3});
  // -90 deg about z (the conjugate): x -> -y.
  rotate({kS, 0, 0, -kS}, {1, 0, 0}, {0, -1, 0});
  // 90 deg about x: y -> z, z -> -y.
  rotate({kS, kS, 0, 0}, {0, 1, 0}, {0, 0, 1});
  rotate({kS, kS, 0, 0}, {0, 0, 1}, {0, -1, 0});
  // 90 deg about y: z -> x, x -> -z.
  rotate({kS, 0, kS, 0}, {0, 0, 1}, {1, 0, 0});
  rotate({kS, 0, kS, 0}, {1, 0, 0}, {0, 0, -1});
  // 180 deg about y, q = (0, 0, 1, 0): (x, y, z) -> (-x, y, -z).
  rotate({0, 0, 1, 0}, {1, 2, 3}, {-1, 2, -3});
  // -q is the same rotation.
  rotate({0, 0, -1, 0}, {1, 2, 3}, {-1, 2, -3});
  // 120 deg about (1,1,1)/sqrt(3), q = (1/2, 1/2, 1/2, 1/2): the cyclic map x -> y -> z -> x,
  // so 1 e_x + 2 e_y + 3 e_z -> 1 e_y + 2 e_z + 3 e_x = (3, 1, 2).
  rotate({0.5, 0.5, 0.5, 0.5}, {1, 2, 3}, {3, 1, 2});
}

TYPED_TEST(QuaternionTyped, RotatePointNormalisesAnyScale) {
  using T = TypeParam;
  T out[3];
  const auto p = P<T>(1, 2, 3);
  // 3 * (90 deg about z) still maps (1, 2, 3) to (-2, 1, 3).
  const auto q3 = Q<T>(3 * kS, 0, 0, 3 * kS);
  geomloss::quaternion_rotate_point(q3.data(), p.data(), out);
  EXPECT_TRUE(Close(out[0], -2) && Close(out[1], 1) && Close(out[2], 3));
  // 0.01 * (180 deg about y).
  const auto qs = Q<T>(0, 0, -0.01, 0);
  geomloss::quaternion_rotate_point(qs.data(), p.data(), out);
  EXPECT_TRUE(Close(out[0], -1) && Close(out[1], 2) && Close(out[2], -3));
  // The unit-only version does not normalise: with |q|^2 = 4 the result is no rotation
  // (|out| != |p|), which is why the non-unit entry point exists.
  geomloss::unit_quaternion_rotate_point(q3.data(), p.data(), out);
  const double n2 = val(out[0]) * val(out[0]) + val(out[1]) * val(out[1]) +
                    val(out[2]) * val(out[2]);
  EXPECT_GT(std::abs(n2 - 14.0), 1.0);
  const auto zero = Q<T>(0, 0, 0, 0);
  EXPECT_THROW(geomloss::quaternion_rotate_point(zero.data(), p.data(), out),
               std::invalid_argument);
}

TYPED_TEST(QuaternionTyped, RotationMatrixHandValues) {
  using T = TypeParam;
  T R[9];
  // 90 deg about z: columns are the images of e_x = (0,1,0), e_y = (-1,0,0), e_z, so
  // row-major R = [0 -1 0; 1 0 0; 0 0 1].
  const double want_z[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  const auto qz = Q<T>(kS, 0, 0, kS);
  geomloss::quaternion_to_rotation_matrix(qz.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_z[i])) << "entry " << i;
  // Any scale, either sign: 5 q and -q give the same matrix.
  const auto qz5 = Q<T>(5 * kS, 0, 0, 5 * kS);
  geomloss::quaternion_to_rotation_matrix(qz5.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_z[i])) << "entry " << i;
  const auto qzm = Q<T>(-kS, 0, 0, -kS);
  geomloss::quaternion_to_rotation_matrix(qzm.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_z[i])) << "entry " << i;
  // 90 deg about x: e_y -> e_z, e_z -> -e_y: R = [1 0 0; 0 0 -1; 0 1 0].
  const double want_x[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};
  const auto qx = Q<T>(kS, kS, 0, 0);
  geomloss::quaternion_to_rotation_matrix(qx.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_x[i])) << "entry " << i;
  // 90 deg about y: e_z -> e_x, e_x -> -e_z: R = [0 0 1; 0 1 0; -1 0 0].
  const double want_y[9] = {0, 0, 1, 0, 1, 0, -1, 0, 0};
  const auto qy = Q<T>(kS, 0, kS, 0);
  geomloss::quaternion_to_rotation_matrix(qy.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_y[i])) << "entry " << i;
  // 120 deg about (1,1,1): x -> y -> z -> x, R = [0 0 1; 1 0 0; 0 1 0].
  const double want_c[9] = {0, 0, 1, 1, 0, 0, 0, 1, 0};
  const auto qc = Q<T>(0.5, 0.5, 0.5, 0.5);
  geomloss::quaternion_to_rotation_matrix(qc.data(), R);
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(Close(R[i], want_c[i])) << "entry " << i;
  const auto zero = Q<T>(0, 0, 0, 0);
  EXPECT_THROW(geomloss::quaternion_to_rotation_matrix(zero.data(), R), std::invalid_argument);
}

TYPED_TEST(QuaternionTyped, RotationMatrixToQuaternionHandValues) {
  using T = TypeParam;
  T q[4];
  auto expect = [&](std::array<double, 9> Rd, std::array<double, 4> want) {
    std::array<T, 9> R;
    for (int i = 0; i < 9; ++i) R[i] = T(Rd[i]);
    geomloss::rotation_matrix_to_quaternion(R.data(), q);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(Close(q[i], want[i])) << "component " << i;
  };
  expect({1, 0, 0, 0, 1, 0, 0, 0, 1}, {1, 0, 0, 0});
  // 90 deg about z (trace pivot).
  expect({0, -1, 0, 1, 0, 0, 0, 0, 1}, {kS, 0, 0, kS});
  // -90 deg about z.
  expect({0, 1, 0, -1, 0, 0, 0, 0, 1}, {kS, 0, 0, -kS});
  // 120 deg about (1,1,1).
  expect({0, 0, 1, 1, 0, 0, 0, 1, 0}, {0.5, 0.5, 0.5, 0.5});
  // 180 deg about x, y, z: R = diag with one +1; w = 0, the axis component positive.
  expect({1, 0, 0, 0, -1, 0, 0, 0, -1}, {0, 1, 0, 0});
  expect({-1, 0, 0, 0, 1, 0, 0, 0, -1}, {0, 0, 1, 0});
  expect({-1, 0, 0, 0, -1, 0, 0, 0, 1}, {0, 0, 0, 1});
  // 180 deg about n = (1,1,0)/sqrt(2): R = 2 n n^T - I = [0 1 0; 1 0 0; 0 0 -1].
  expect({0, 1, 0, 1, 0, 0, 0, 0, -1}, {0, kS, kS, 0});
  // 180 deg about (1,-1,0)/sqrt(2): R = [0 -1 0; -1 0 0; 0 0 -1]; the tie rule makes x > 0.
  expect({0, -1, 0, -1, 0, 0, 0, 0, -1}, {0, kS, -kS, 0});
  // 180 deg about (0,1,-1)/sqrt(2): R = [-1 0 0; 0 0 -1; 0 -1 0]; y > 0 by the tie rule.
  expect({-1, 0, 0, 0, 0, -1, 0, -1, 0}, {0, 0, kS, -kS});
  // 90 deg about x and about y.
  expect({1, 0, 0, 0, 0, -1, 0, 1, 0}, {kS, kS, 0, 0});
  expect({0, 0, 1, 0, 1, 0, -1, 0, 0}, {kS, 0, kS, 0});
}

TYPED_TEST(QuaternionTyped, AngleHandValues) {
  using T = TypeParam;
  const double fdeg = 10;  // a few ulps of the degree value
  auto angle = [](const std::array<T, 4>& a, const std::array<T, 4>& b) {
    return geomloss::quaternion_angle_deg(a.data(), b.data());
  };
  const auto q = Q<T>(0.5, -0.5, 0.5, 0.5);
  const auto mq = Q<T>(-0.5, 0.5, -0.5, -0.5);
  EXPECT_EQ(val(angle(q, q)), 0.0);
  // q and -q are the same rotation: exactly 0, not 360.
  EXPECT_EQ(val(angle(q, mq)), 0.0);
  const auto one = Q<T>(1, 0, 0, 0);
  const auto z90 = Q<T>(kS, 0, 0, kS);
  EXPECT_TRUE(Close(angle(one, z90), 90.0, fdeg));
  EXPECT_TRUE(Close(angle(z90, one), 90.0, fdeg));
  // 180 deg, both signs of the second quaternion.
  const auto x180 = Q<T>(0, 1, 0, 0);
  const auto mx180 = Q<T>(0, -1, 0, 0);
  EXPECT_TRUE(Close(angle(one, x180), 180.0, fdeg));
  EXPECT_TRUE(Close(angle(one, mx180), 180.0, fdeg));
  // 30 deg and 120 deg about z differ by 90 deg; about the same axis angles subtract.
  const auto a30 = axis_angle(kPi / 6, 0, 0, 1), a120 = axis_angle(2 * kPi / 3, 0, 0, 1);
  const auto q30 = Q<T>(a30[0], a30[1], a30[2], a30[3]);
  const auto q120 = Q<T>(a120[0], a120[1], a120[2], a120[3]);
  EXPECT_TRUE(Close(angle(q30, q120), 90.0, fdeg));
  // -150 deg about z vs +150 deg about z: 300 deg the long way, 60 deg the short way.
  const auto am150 = axis_angle(-5 * kPi / 6, 0, 0, 1), ap150 = axis_angle(5 * kPi / 6, 0, 0, 1);
  const auto qm150 = Q<T>(am150[0], am150[1], am150[2], am150[3]);
  const auto qp150 = Q<T>(ap150[0], ap150[1], ap150[2], ap150[3]);
  EXPECT_TRUE(Close(angle(qm150, qp150), 60.0, fdeg));
  // Scale invariance: 7 q30 vs -0.01 q120 is still 90 deg.
  const auto q30s = Q<T>(7 * a30[0], 7 * a30[1], 7 * a30[2], 7 * a30[3]);
  const auto q120s =
      Q<T>(-0.01 * a120[0], -0.01 * a120[1], -0.01 * a120[2], -0.01 * a120[3]);
  EXPECT_TRUE(Close(angle(q30s, q120s), 90.0, fdeg));
  // The radian version is pi / 2 there.
  EXPECT_TRUE(Close(geomloss::quaternion_angle_rad(q30s.data(), q120s.data()), kPi / 2, fdeg));
}

// ---------------------------------------------------------------------------------------
// ceres/rotation.h as a second implementation (double).

TEST(QuaternionVsCeres, ProductMatchesCeresAndComposesRotations) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const auto a = random_unit_quaternion(rng), b = random_unit_quaternion(rng);
    double ours[4], theirs[4];
    geomloss::quaternion_product(a.data(), b.data(), ours);
    ceres::QuaternionProduct(a.data(), b.data(), theirs);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-14);
    // R(a b) p = R(a) (R(b) p): "rotate by b, then by a".
    const double p[3] = {0.3, -1.2, 2.5};
    double rb[3], rab[3], direct[3];
    geomloss::unit_quaternion_rotate_point(b.data(), p, rb);
    geomloss::unit_quaternion_rotate_point(a.data(), rb, rab);
    geomloss::unit_quaternion_rotate_point(ours, p, direct);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(direct[i], rab[i], 1e-13);
  }
}

TEST(QuaternionVsCeres, RotatePointMatchesCeres) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uniform(-5, 5);
  for (int trial = 0; trial < 50; ++trial) {
    const auto q = random_unit_quaternion(rng);
    const double p[3] = {uniform(rng), uniform(rng), uniform(rng)};
    double ours[3], theirs[3];
    geomloss::unit_quaternion_rotate_point(q.data(), p, ours);
    ceres::UnitQuaternionRotatePoint(q.data(), p, theirs);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-13);
    // Non-unit: scale by 0.37 and flip sign.
    const double qs[4] = {-0.37 * q[0], -0.37 * q[1], -0.37 * q[2], -0.37 * q[3]};
    geomloss::quaternion_rotate_point(qs, p, ours);
    ceres::QuaternionRotatePoint(qs, p, theirs);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(ours[i], theirs[i], 1e-13);
    // And the matrix gives the same point.
    double R[9];
    geomloss::quaternion_to_rotation_matrix(qs, R);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2], ours[r], 1e-13);
    }
  }
}

TEST(QuaternionVsCeres, RotationMatrixIsOrthonormalWithDetOneAndMatchesCeres) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    auto q = random_unit_quaternion(rng);
    const double scale = 0.1 + trial * 0.2;
    for (double& c : q) c *= scale;
    double R[9], C[9];
    geomloss::quaternion_to_rotation_matrix(q.data(), R);
    ceres::QuaternionToRotation(q.data(), ceres::RowMajorAdapter3x3(C));
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(R[i], C[i], 1e-13) << "entry " << i;
    // R R^T = I.
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const double dot = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] +
                           R[3 * i + 2] * R[3 * j + 2];
        EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-13);
      }
    }
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    EXPECT_NEAR(det, 1.0, 1e-13);
  }
}

void expect_round_trip(const std::array<double, 4>& q, double tol) {
  double R[9], back[4];
  geomloss::quaternion_to_rotation_matrix(q.data(), R);
  geomloss::rotation_matrix_to_quaternion(R, back);
  const std::array<double, 4> b{back[0], back[1], back[2], back[3]};
  EXPECT_NEAR(geomloss::quaternion_norm(back), 1.0, 1e-14);
  EXPECT_GE(back[0], 0.0);
  EXPECT_NE(same_up_to_sign(b, q, tol), 0)
      << "q = (" << q[0] << ", " << q[1] << ", " << q[2] << ", " << q[3] << ") came back as ("
      << b[0] << ", " << b[1] << ", " << b[2] << ", " << b[3] << ")";
  // ceres's Shoemake conversion agrees up to sign (ceres does not canonicalise).
  double theirs[4];
  ceres::RotationMatrixToQuaternion(ceres::RowMajorAdapter3x3(static_cast<const double*>(R)),
                                    theirs);
  const std::array<double, 4> t{theirs[0], theirs[1], theirs[2], theirs[3]};
  EXPECT_NE(same_up_to_sign(b, t, tol), 0);
}

TEST(QuaternionVsCeres, RotationMatrixRoundTrip) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 200; ++trial) expect_round_trip(random_unit_quaternion(rng), 1e-13);
}

TEST(QuaternionVsCeres, RotationMatrixRoundTripAt180Degrees) {
  std::mt19937 rng(5);
  // Exactly 180 deg about the axes, the diagonals and random axes (w = 0: the x, y, z
  // pivots), and just below 180 deg (w tiny).
  expect_round_trip(axis_angle(kPi, 1, 0, 0), 1e-15);
  expect_round_trip(axis_angle(kPi, 0, 1, 0), 1e-15);
  expect_round_trip(axis_angle(kPi, 0, 0, 1), 1e-15);
  expect_round_trip(axis_angle(kPi, 1, 1, 1), 1e-14);
  expect_round_trip(axis_angle(kPi, 1, -2, 3), 1e-14);
  for (int trial = 0; trial < 100; ++trial) {
    const auto n = random_unit_vector(rng);
    expect_round_trip(axis_angle(kPi, n[0], n[1], n[2]), 1e-13);
    expect_round_trip(axis_angle(kPi - 1e-7, n[0], n[1], n[2]), 1e-13);
    expect_round_trip(axis_angle(kPi - 1e-3, n[0], n[1], n[2]), 1e-13);
    expect_round_trip(axis_angle(1e-7, n[0], n[1], n[2]), 1e-13);
  }
  // A w = 0 quaternion comes back exactly with the tie rule: first non-zero positive.
  const std::array<double, 4> half{0, -0.6, 0, 0.8};
  double R[9], back[4];
  geomloss::quaternion_to_rotation_matrix(half.data(), R);
  geomloss::rotation_matrix_to_quaternion(R, back);
  EXPECT_NEAR(back[0], 0.0, 1e-15);
  EXPECT_NEAR(back[1], 0.6, 1e-15);
  EXPECT_NEAR(back[2], 0.0, 1e-15);
  EXPECT_NEAR(back[3], -0.8, 1e-15);
}

TEST(QuaternionVsCeres, AngleMatchesRotationMatrixTraceAndAngleAxis) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    const auto a = random_unit_quaternion(rng), b = random_unit_quaternion(rng);
    double Ra[9], Rb[9];
    geomloss::quaternion_to_rotation_matrix(a.data(), Ra);
    geomloss::quaternion_to_rotation_matrix(b.data(), Rb);
    // trace(Ra^T Rb) = 1 + 2 cos(theta).
    double tr = 0;
    for (int i = 0; i < 9; ++i) tr += Ra[i] * Rb[i];
    const double from_trace = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0)) * 180 / kPi;
    const double ours = geomloss::quaternion_angle_deg(a.data(), b.data());
    if (from_trace > 1 && from_trace < 179) {
      EXPECT_NEAR(ours, from_trace, 1e-9);
    }
    // ceres: |angle-axis| of a* b, folded into [0, 180].
    double c[4], d[4], aa[3];
    geomloss::quaternion_conjugate(a.data(), c);
    ceres::QuaternionProduct(c, b.data(), d);
    ceres::QuaternionToAngleAxis(d, aa);
    double theta = std::sqrt(aa[0] * aa[0] + aa[1] * aa[1] + aa[2] * aa[2]) * 180 / kPi;
    if (theta > 180) theta = 360 - theta;
    EXPECT_NEAR(ours, theta, 1e-9);
    // Symmetric, and in [0, 180].
    EXPECT_NEAR(geomloss::quaternion_angle_deg(b.data(), a.data()), ours, 1e-12);
    EXPECT_GE(ours, 0.0);
    EXPECT_LE(ours, 180.0);
  }
}

// ---------------------------------------------------------------------------------------
// Jet derivatives against central differences.

// Angle between q1 = p[0..3] and q2 = p[4..7].
const auto kAngleDeg = [](auto* p) { return geomloss::quaternion_angle_deg(p, p + 4); };

std::array<double, 8> pair_at_angle(std::mt19937& rng, double angle_rad, double s1,
                                    double s2) {
  const auto q1 = random_unit_quaternion(rng);
  const auto n = random_unit_vector(rng);
  const auto r = axis_angle(angle_rad, n[0], n[1], n[2]);
  double q2[4];
  geomloss::quaternion_product(q1.data(), r.data(), q2);
  return {s1 * q1[0], s1 * q1[1], s1 * q1[2], s1 * q1[3],
          s2 * q2[0], s2 * q2[1], s2 * q2[2], s2 * q2[3]};
}

TEST(QuaternionJet, AngleDerivativeAtRandomPairs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.1, kPi - 0.1);
  for (int trial = 0; trial < 30; ++trial) {
    const auto x = pair_at_angle(rng, angle(rng), 0.7, -1.3);
    expect_gradient_matches_central_differences<8>(kAngleDeg, x, 1e-6, 1e-6);
  }
}

TEST(QuaternionJet, AngleDerivativeNearZeroDegrees) {
  std::mt19937 rng(8);
  // Smooth away from exactly 0, but a cone: the step must be small against the angle, and
  // the rounding noise of q1* q2 (~1e-16) divided by the step bounds how close to 0 a
  // difference quotient can be trusted. Errors are measured against the gradient's scale,
  // 360/pi deg per unit (the geodesic cone's slope, see below).
  const double slope = 360 / kPi;
  for (double angle : {1e-2, 1e-3, 1e-4, 1e-5}) {
    for (int trial = 0; trial < 10; ++trial) {
      const auto x = pair_at_angle(rng, angle, 1.0, 1.0);
      expect_gradient_matches_central_differences<8>(kAngleDeg, x, angle * 1e-4, 1e-6, slope);
      // The slope stays bounded: on the unit sphere |d angle / d q2| is 2 rad per unit
      // length, 360/pi deg, whatever the angle.
      const auto jac = geomloss_test::jet_jacobian<8, 1>(
          [](auto* p) {
            using T = std::decay_t<decltype(p[0])>;
            return std::array<T, 1>{kAngleDeg(p)};
          },
          x);
      double g2 = 0;
      for (int i = 4; i < 8; ++i) g2 += jac[0][i] * jac[0][i];
      EXPECT_NEAR(std::sqrt(g2), slope, 1e-6 * slope);
    }
  }
}

TEST(QuaternionJet, AngleDerivativeExactlyAtZeroIsFinite) {
  using J = ceres::Jet<double, 8>;
  // Quaternions whose products are exact, so vec(q1* q2) is exactly 0: the cone's tip,
  // where the documented subgradient is 0.
  const std::array<std::array<double, 4>, 5> exact{{{1, 0, 0, 0},
                                                    {0, 1, 0, 0},
                                                    {0.5, 0.5, -0.5, 0.5},
                                                    {0.6, 0, 0.8, 0},
                                                    {2, 0, 0, 0}}};
  for (const auto& q : exact) {
    for (double sign : {1.0, -1.0}) {
      J p[8];
      for (int i = 0; i < 4; ++i) {
        p[i] = J(q[i], i);
        p[4 + i] = J(sign * q[i], 4 + i);
      }
      const J angle = geomloss::quaternion_angle_deg(p, p + 4);
      EXPECT_EQ(angle.a, 0.0);
      ASSERT_TRUE(geomloss_test::all_finite(angle)) << angle;
      for (int i = 0; i < 8; ++i) EXPECT_EQ(angle.v[i], 0.0);
    }
  }
  // Random unit q vs itself and vs -q: q* q has a rounding residue of ~1e-17 in its vector
  // part, so the value is ~0 and the derivative is some subgradient of the cone: finite and
  // no steeper than the cone, 360/pi deg per unit in q2.
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    const auto q = random_unit_quaternion(rng);
    for (double sign : {1.0, -1.0}) {
      J p[8];
      for (int i = 0; i < 4; ++i) {
        p[i] = J(q[i], i);
        p[4 + i] = J(sign * q[i], 4 + i);
      }
      const J angle = geomloss::quaternion_angle_deg(p, p + 4);
      EXPECT_LT(angle.a, 1e-12);
      ASSERT_TRUE(geomloss_test::all_finite(angle)) << angle;
      double g2 = 0;
      for (int i = 4; i < 8; ++i) g2 += angle.v[i] * angle.v[i];
      EXPECT_LE(std::sqrt(g2), 360 / kPi * (1 + 1e-9));
    }
  }
}

TEST(QuaternionJet, AngleDerivativeNear180Degrees) {
  std::mt19937 rng(10);
  for (double gap : {1e-2, 1e-3, 1e-5}) {
    for (int trial = 0; trial < 10; ++trial) {
      const auto x = pair_at_angle(rng, kPi - gap, 1.0, 2.0);
      expect_gradient_matches_central_differences<8>(kAngleDeg, x, gap * 1e-4, 1e-6,
                                                     360 / kPi);
    }
  }
  // Exactly 180 deg (w of q1* q2 is 0, the kink of |w|): finite.
  using J = ceres::Jet<double, 8>;
  for (int trial = 0; trial < 10; ++trial) {
    const auto x = pair_at_angle(rng, kPi, 1.0, 1.0);
    J p[8];
    for (int i = 0; i < 8; ++i) p[i] = J(x[i], i);
    const J angle = geomloss::quaternion_angle_deg(p, p + 4);
    EXPECT_NEAR(angle.a, 180.0, 1e-6);
    EXPECT_TRUE(geomloss_test::all_finite(angle)) << angle;
  }
  const J one[4] = {J(1.0, 0), J(0.0, 1), J(0.0, 2), J(0.0, 3)};
  const J x180[4] = {J(0.0, 4), J(1.0, 5), J(0.0, 6), J(0.0, 7)};
  const J angle = geomloss::quaternion_angle_deg(one, x180);
  EXPECT_EQ(angle.a, 180.0);
  EXPECT_TRUE(geomloss_test::all_finite(angle)) << angle;
}

TEST(QuaternionJet, AngleIsScaleInvariantToFirstOrder) {
  // d angle / d q1 is orthogonal to q1 (scaling q1 does not change the angle).
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const auto x = pair_at_angle(rng, 1.0, 1.7, 0.4);
    const auto jac = geomloss_test::jet_jacobian<8, 1>(
        [](auto* p) {
          using T = std::decay_t<decltype(p[0])>;
          return std::array<T, 1>{kAngleDeg(p)};
        },
        x);
    double d1 = 0, d2 = 0;
    for (int i = 0; i < 4; ++i) {
      d1 += jac[0][i] * x[i];
      d2 += jac[0][4 + i] * x[4 + i];
    }
    EXPECT_NEAR(d1, 0.0, 1e-10);
    EXPECT_NEAR(d2, 0.0, 1e-10);
  }
}

TEST(QuaternionJet, NormalizeDerivative) {
  const auto f = [](auto* p) {
    using T = std::decay_t<decltype(p[0])>;
    std::array<T, 4> out;
    geomloss::quaternion_normalize(p, out.data());
    return out;
  };
  expect_jacobian_matches_central_differences<4, 4>(f, {0.3, -1.2, 0.5, 2.0});
  expect_jacobian_matches_central_differences<4, 4>(f, {1.0, 0.0, 0.0, 0.0});
  expect_jacobian_matches_central_differences<4, 4>(f, {0.0, 0.0, -0.1, 0.0}, 1e-8);
}

TEST(QuaternionJet, RotatePointDerivative) {
  // q = p[0..3] (not unit), point = p[4..6].
  const auto f = [](auto* p) {
    using T = std::decay_t<decltype(p[0])>;
    std::array<T, 3> out;
    geomloss::quaternion_rotate_point(p, p + 4, out.data());
    return out;
  };
  std::mt19937 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    const auto q = random_unit_quaternion(rng);
    expect_jacobian_matches_central_differences<7, 3>(
        f, {1.5 * q[0], 1.5 * q[1], 1.5 * q[2], 1.5 * q[3], 0.3, -2.0, 1.1});
  }
  // Against ceres's Jet derivative too.
  using J = ceres::Jet<double, 7>;
  const double x[7] = {0.4, -0.3, 0.8, 0.2, 1.0, 2.0, -3.0};
  J p[7];
  for (int i = 0; i < 7; ++i) p[i] = J(x[i], i);
  J ours[3], theirs[3];
  geomloss::quaternion_rotate_point(p, p + 4, ours);
  ceres::QuaternionRotatePoint(p, p + 4, theirs);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(ours[r].a, theirs[r].a, 1e-13);
    for (int i = 0; i < 7; ++i) EXPECT_NEAR(ours[r].v[i], theirs[r].v[i], 1e-12);
  }
}

TEST(QuaternionJet, RotationMatrixDerivative) {
  const auto f = [](auto* p) {
    using T = std::decay_t<decltype(p[0])>;
    std::array<T, 9> R;
    geomloss::quaternion_to_rotation_matrix(p, R.data());
    return R;
  };
  expect_jacobian_matches_central_differences<4, 9>(f, {0.3, -1.2, 0.5, 2.0});
  expect_jacobian_matches_central_differences<4, 9>(f, {1.0, 0.0, 0.0, 0.0});
}

TEST(QuaternionJet, MatrixToQuaternionDerivativeInEveryPivot) {
  // q -> R(q) -> quaternion is the normalisation of q (on w >= 0) in every branch of
  // Shepperd's method; its Jet derivative must match central differences.
  const auto f = [](auto* p) {
    using T = std::decay_t<decltype(p[0])>;
    T R[9];
    geomloss::quaternion_to_rotation_matrix(p, R);
    std::array<T, 4> q;
    geomloss::rotation_matrix_to_quaternion(R, q.data());
    return q;
  };
  expect_jacobian_matches_central_differences<4, 4>(f, {0.9, 0.2, -0.1, 0.3});  // w pivot
  expect_jacobian_matches_central_differences<4, 4>(f, {0.1, 0.9, -0.2, 0.3});  // x pivot
  expect_jacobian_matches_central_differences<4, 4>(f, {0.1, 0.2, -0.9, 0.3});  // y pivot
  expect_jacobian_matches_central_differences<4, 4>(f, {0.1, -0.2, 0.3, 0.9});  // z pivot
}

}  // namespace
