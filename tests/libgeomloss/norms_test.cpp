// Tests of geomloss/norms.h (and the scalar helpers of geomloss/scalar.h it builds on):
// hand-computed values for double, float and Jet, Jet derivatives against the analytic
// gradients and central differences, and Norm::parse.
#include "geomloss/norms.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core_test_support.h"
#include "geomloss/scalar.h"

namespace {

using geomloss::Norm;
using geomloss::NormKind;
using geomloss_test::Close;
using geomloss_test::expect_gradient_matches_central_differences;
using geomloss_test::val;
using ::testing::HasSubstr;

template <typename T, typename... A>
std::array<T, sizeof...(A)> R(A... a) {
  return {T(static_cast<double>(a))...};
}

template <typename T, std::size_t N>
T norm_of(const Norm& norm, const std::array<T, N>& r) {
  return norm(r.data(), static_cast<int>(N));
}

// ---------------------------------------------------------------------------------------
// scalar.h

TEST(Scalar, ValueOf) {
  EXPECT_EQ(geomloss::value_of(2.5), 2.5);
  EXPECT_EQ(geomloss::value_of(2.5f), 2.5f);
  const ceres::Jet<double, 2> j(1.25, 1);
  EXPECT_EQ(geomloss::value_of(j), 1.25);
}

TEST(Scalar, SafeSqrtValuesAndFiniteSlopeAtZero) {
  EXPECT_EQ(geomloss::safe_sqrt(4.0), 2.0);
  EXPECT_EQ(geomloss::safe_sqrt(2.25f), 1.5f);
  EXPECT_EQ(geomloss::safe_sqrt(0.0), 0.0);
  using J = ceres::Jet<double, 1>;
  // d sqrt(s) / ds = 1 / (2 sqrt(s)) = 1/4 at s = 4.
  const J four = geomloss::safe_sqrt(J(4.0, 0));
  EXPECT_EQ(four.a, 2.0);
  EXPECT_DOUBLE_EQ(four.v[0], 0.25);
  // Plain sqrt has an infinite slope at 0 and |r| = sqrt(r^2) at r = 0 becomes 0 * inf =
  // NaN; safe_sqrt returns s itself there, so sqrt(r^2) has value 0 and slope 2 r = 0.
  using std::sqrt;
  EXPECT_FALSE(std::isfinite(sqrt(J(0.0, 0)).v[0]));
  const J r(0.0, 0);
  EXPECT_TRUE(std::isnan(sqrt(r * r).v[0]));
  const J zero = geomloss::safe_sqrt(r * r);
  EXPECT_EQ(zero.a, 0.0);
  EXPECT_EQ(zero.v[0], 0.0);
  // Applied to s itself at 0 the slope is ds/ds = 1: finite, not the infinite one.
  EXPECT_EQ(geomloss::safe_sqrt(J(0.0, 0)).v[0], 1.0);
}

// ---------------------------------------------------------------------------------------
// Hand-computed values, for double, float and Jet.

template <typename T>
class NormsTyped : public ::testing::Test {};
TYPED_TEST_SUITE(NormsTyped, geomloss_test::ScalarTypes, geomloss_test::ScalarTypeNames);

TYPED_TEST(NormsTyped, L1L2AndSquaredL2) {
  using T = TypeParam;
  // r = (3, -4): |3| + |-4| = 7, sqrt(9 + 16) = 5, 25.
  const auto r = R<T>(3, -4);
  EXPECT_TRUE(Close(norm_of(Norm::l1(), r), 7));
  EXPECT_TRUE(Close(norm_of(Norm::l2(), r), 5));
  EXPECT_TRUE(Close(norm_of(Norm::squared_l2(), r), 25));
  // r = (1, -2, 2): 5, 3, 9.
  const auto s = R<T>(1, -2, 2);
  EXPECT_TRUE(Close(norm_of(Norm::l1(), s), 5));
  EXPECT_TRUE(Close(norm_of(Norm::l2(), s), 3));
  EXPECT_TRUE(Close(norm_of(Norm::squared_l2(), s), 9));
  // A single component: |-0.5|.
  const auto one = R<T>(-0.5);
  EXPECT_TRUE(Close(norm_of(Norm::l1(), one), 0.5));
  EXPECT_TRUE(Close(norm_of(Norm::l2(), one), 0.5));
  EXPECT_TRUE(Close(norm_of(Norm::squared_l2(), one), 0.25));
  // Zero residual: 0 for every norm.
  const auto zero = R<T>(0, 0);
  for (const Norm& n : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(), Norm::tukey()}) {
    EXPECT_EQ(val(norm_of(n, zero)), 0.0) << n.name();
  }
}

TYPED_TEST(NormsTyped, HuberBothSidesOfDelta) {
  using T = TypeParam;
  // delta = 1, |r| = 0.5 <= delta: 0.5 * 0.25 = 0.125.
  EXPECT_TRUE(Close(norm_of(Norm::huber(1), R<T>(0.3, -0.4)), 0.125));
  // delta = 1, |r| = 5 > delta: 1 * (5 - 0.5) = 4.5.
  EXPECT_TRUE(Close(norm_of(Norm::huber(1), R<T>(3, -4)), 4.5));
  // delta = 2, |r| = 5: 2 * (5 - 1) = 8.
  EXPECT_TRUE(Close(norm_of(Norm::huber(2), R<T>(3, -4)), 8));
  // delta = 10, |r| = 5 inside: 0.5 * 25 = 12.5.
  EXPECT_TRUE(Close(norm_of(Norm::huber(10), R<T>(3, -4)), 12.5));
  // |r| = delta exactly: 0.5 delta^2 = delta (delta - 0.5 delta) = 0.5 (delta = 1).
  EXPECT_TRUE(Close(norm_of(Norm::huber(1), R<T>(0.6, 0.8)), 0.5));
  // Huber acts on |r|, not per axis: (5, 0) and (3, 4) give the same value.
  EXPECT_TRUE(Close(norm_of(Norm::huber(1), R<T>(5, 0)), 4.5));
  // Just either side of delta = 2 along (0.6, 0.8): values meet at 0.5 * 4 = 2.
  const double e = 1e-4;
  const double inside = val(norm_of(Norm::huber(2), R<T>(1.2 * (1 - e), 1.6 * (1 - e))));
  const double outside = val(norm_of(Norm::huber(2), R<T>(1.2 * (1 + e), 1.6 * (1 + e))));
  // Inside 0.5 (2 (1 - e))^2 = 2 (1 - e)^2, outside 2 (2 (1 + e) - 1) = 2 + 4 e.
  EXPECT_TRUE(Close(T(inside), 2 * (1 - e) * (1 - e), 4));
  EXPECT_TRUE(Close(T(outside), 2 + 4 * e, 4));
}

TYPED_TEST(NormsTyped, TukeyInsideAndOutside) {
  using T = TypeParam;
  // c = 2, |r|^2 = 1: u = 1 - 1/4 = 3/4, c^2/6 (1 - u^3) = (2/3)(1 - 27/64) = 37/96.
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(1, 0)), 37.0 / 96.0));
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(0, -1)), 37.0 / 96.0));
  // c = 2, r = (1, 1): u = 1/2, (2/3)(1 - 1/8) = 7/12.
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(1, 1)), 7.0 / 12.0));
  // At and beyond c: the constant c^2 / 6 = 2/3.
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(2, 0)), 2.0 / 3.0));
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(3, 0)), 2.0 / 3.0));
  EXPECT_TRUE(Close(norm_of(Norm::tukey(2), R<T>(0, -50)), 2.0 / 3.0));
  // Small |r|: with x = |r|^2/c^2, rho = c^2/6 (3x - 3x^2 + x^3) = |r|^2/2 (1 - x + x^2/3),
  // so for c = 4.685, r = 0.01 it is 5e-5 to within 5e-5 * 4.6e-6. The formula's
  // 1 - (1 - x)^3 cancels: in float the absolute error is a few ulps of c^2/6 (~1e-6).
  const double tiny_tol = std::is_same_v<T, float> ? 2e-6 : 1e-15;
  const double c = Norm::kDefaultTukeyC;
  const double x = 1e-4 / (c * c);
  EXPECT_NEAR(val(norm_of(Norm::tukey(), R<T>(0.01, 0))), 5e-5 * (1 - x + x * x / 3), tiny_tol);
  EXPECT_NEAR(val(norm_of(Norm::tukey(), R<T>(0.01, 0))), 5e-5, 5e-5 * 5e-6 + tiny_tol);
}

TYPED_TEST(NormsTyped, DefaultParameters) {
  EXPECT_EQ(Norm::huber().parameter, 1.0);
  EXPECT_EQ(Norm::tukey().parameter, 4.685);
  EXPECT_EQ(Norm().kind, NormKind::kL1);  // the paper's default
  // 0.5 * 0.25 with the default delta 1.
  EXPECT_TRUE(Close(norm_of(Norm::huber(), R<TypeParam>(0.5, 0)), 0.125));
}

// ---------------------------------------------------------------------------------------
// Jet derivatives.

using J3 = ceres::Jet<double, 3>;

std::array<double, 3> gradient(const Norm& norm, std::array<double, 3> r) {
  J3 rj[3] = {J3(r[0], 0), J3(r[1], 1), J3(r[2], 2)};
  const J3 y = norm(rj, 3);
  EXPECT_TRUE(geomloss_test::all_finite(y)) << norm.name() << ": " << y;
  return {y.v[0], y.v[1], y.v[2]};
}

void expect_vec_near(const std::array<double, 3>& a, const std::array<double, 3>& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

TEST(NormsJet, AnalyticGradients) {
  // L1: sign(r).
  expect_vec_near(gradient(Norm::l1(), {3, -4, 0.5}), {1, -1, 1}, 0);
  // L2: r / |r| with |(2, -3, 6)| = 7.
  expect_vec_near(gradient(Norm::l2(), {2, -3, 6}), {2.0 / 7, -3.0 / 7, 6.0 / 7}, 1e-15);
  // Squared L2: 2 r.
  expect_vec_near(gradient(Norm::squared_l2(), {2, -3, 6}), {4, -6, 12}, 1e-15);
  // Huber inside: r; outside: delta r / |r|.
  expect_vec_near(gradient(Norm::huber(10), {2, -3, 6}), {2, -3, 6}, 1e-15);
  expect_vec_near(gradient(Norm::huber(1), {2, -3, 6}), {2.0 / 7, -3.0 / 7, 6.0 / 7}, 1e-15);
  // Tukey inside: r (1 - |r|^2/c^2)^2, c = 14, |r|^2 = 49: u = 3/4, u^2 = 9/16.
  expect_vec_near(gradient(Norm::tukey(14), {2, -3, 6}),
                  {2 * 9.0 / 16, -3 * 9.0 / 16, 6 * 9.0 / 16}, 1e-14);
  // Tukey outside: 0.
  expect_vec_near(gradient(Norm::tukey(1), {2, -3, 6}), {0, 0, 0}, 0);
}

TEST(NormsJet, FiniteDerivativeAtExactlyZeroResidual) {
  // L2 at r = 0: sqrt has an infinite slope there; the norm must return a finite
  // subgradient (0), not NaN. The others are smooth or one-sided there.
  expect_vec_near(gradient(Norm::l2(), {0, 0, 0}), {0, 0, 0}, 0);
  expect_vec_near(gradient(Norm::squared_l2(), {0, 0, 0}), {0, 0, 0}, 0);
  expect_vec_near(gradient(Norm::huber(), {0, 0, 0}), {0, 0, 0}, 0);
  expect_vec_near(gradient(Norm::tukey(), {0, 0, 0}), {0, 0, 0}, 0);
  const auto l1 = gradient(Norm::l1(), {0, 0, 0});
  for (double g : l1) EXPECT_LE(std::abs(g), 1.0);  // a subgradient of |.| at 0
}

TEST(NormsJet, HuberIsC1AtDelta) {
  // Along n = (2, -3, 6)/7 at |r| = delta (1 -+ e): value and gradient meet.
  const double delta = 1.5, e = 1e-9;
  const std::array<double, 3> n{2.0 / 7, -3.0 / 7, 6.0 / 7};
  std::array<double, 3> in, out, at;
  for (int i = 0; i < 3; ++i) {
    in[i] = n[i] * delta * (1 - e);
    out[i] = n[i] * delta * (1 + e);
    at[i] = n[i] * delta;
  }
  const auto gin = gradient(Norm::huber(delta), in);
  const auto gout = gradient(Norm::huber(delta), out);
  const auto gat = gradient(Norm::huber(delta), at);
  // Both equal delta n at the boundary.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(gin[i], delta * n[i], 1e-8);
    EXPECT_NEAR(gout[i], delta * n[i], 1e-8);
    EXPECT_NEAR(gat[i], delta * n[i], 1e-8);
  }
  const double vin = Norm::huber(delta)(in.data(), 3);
  const double vout = Norm::huber(delta)(out.data(), 3);
  EXPECT_NEAR(vin, 0.5 * delta * delta, 1e-8);
  EXPECT_NEAR(vout, 0.5 * delta * delta, 1e-8);
}

TEST(NormsJet, TukeyIsC1AtC) {
  const double c = 2.0, e = 1e-9;
  const std::array<double, 3> n{2.0 / 7, -3.0 / 7, 6.0 / 7};
  std::array<double, 3> in, out;
  for (int i = 0; i < 3; ++i) {
    in[i] = n[i] * c * (1 - e);
    out[i] = n[i] * c * (1 + e);
  }
  expect_vec_near(gradient(Norm::tukey(c), in), {0, 0, 0}, 1e-12);
  expect_vec_near(gradient(Norm::tukey(c), out), {0, 0, 0}, 0);
  EXPECT_NEAR(Norm::tukey(c)(in.data(), 3), c * c / 6, 1e-12);
}

TEST(NormsJet, MatchesCentralDifferencesAwayFromKinks) {
  const std::array<std::array<double, 3>, 4> points{{
      {0.3, -0.2, 0.1}, {2.0, -3.0, 6.0}, {-0.7, 0.4, 1.9}, {5.0, 1.0, -2.0}}};
  for (const Norm& norm : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(1.0),
                           Norm::huber(3.0), Norm::tukey(2.5), Norm::tukey()}) {
    for (const auto& r : points) {
      SCOPED_TRACE(norm.name());
      expect_gradient_matches_central_differences<3>(
          [&](auto* p) { return norm(p, 3); }, r, 1e-6, 1e-6);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Norm::parse and name().

TEST(NormParse, AcceptedStrings) {
  EXPECT_EQ(Norm::parse("l1").kind, NormKind::kL1);
  EXPECT_EQ(Norm::parse("l2").kind, NormKind::kL2);
  EXPECT_EQ(Norm::parse("l2sq").kind, NormKind::kSquaredL2);
  EXPECT_EQ(Norm::parse("squared_l2").kind, NormKind::kSquaredL2);
  const Norm h = Norm::parse("huber");
  EXPECT_EQ(h.kind, NormKind::kHuber);
  EXPECT_EQ(h.parameter, Norm::kDefaultHuberDelta);
  const Norm h25 = Norm::parse("huber:2.5");
  EXPECT_EQ(h25.kind, NormKind::kHuber);
  EXPECT_EQ(h25.parameter, 2.5);
  EXPECT_EQ(Norm::parse("huber:1e-3").parameter, 1e-3);
  const Norm t = Norm::parse("tukey");
  EXPECT_EQ(t.kind, NormKind::kTukey);
  EXPECT_EQ(t.parameter, Norm::kDefaultTukeyC);
  const Norm t3 = Norm::parse("tukey:3");
  EXPECT_EQ(t3.kind, NormKind::kTukey);
  EXPECT_EQ(t3.parameter, 3.0);
}

// Asserts parse(text) throws std::invalid_argument whose message holds every fragment.
void expect_parse_error(const std::string& text, std::initializer_list<std::string> fragments) {
  try {
    Norm::parse(text);
    ADD_FAILURE() << "'" << text << "' was accepted";
  } catch (const std::invalid_argument& e) {
    for (const std::string& f : fragments) EXPECT_THAT(e.what(), HasSubstr(f)) << text;
  }
}

TEST(NormParse, ClearErrors) {
  expect_parse_error("l3", {"unknown norm 'l3'", "expected l1, l2, l2sq, huber[:delta] or tukey[:c]"});
  expect_parse_error("", {"unknown norm ''"});
  expect_parse_error("L1", {"unknown norm 'L1'"});
  expect_parse_error("huber:abc", {"norm 'huber:abc'", "'abc' is not a number"});
  expect_parse_error("huber:", {"is not a number"});
  expect_parse_error("huber:2x", {"'2x' is not a number"});
  expect_parse_error("tukey:1e999", {"is not a number"});
  expect_parse_error("l1:2", {"norm 'l1:2'", "only huber and tukey take a parameter"});
  expect_parse_error("l2sq:1", {"only huber and tukey take a parameter"});
  expect_parse_error("huber:-1", {"huber delta", "must be a finite positive number", "-1"});
  expect_parse_error("huber:0", {"huber delta", "must be a finite positive number"});
  expect_parse_error("huber:nan", {"huber delta", "must be a finite positive number"});
  expect_parse_error("huber:inf", {"huber delta", "must be a finite positive number"});
  expect_parse_error("tukey:-2", {"tukey c", "must be a finite positive number"});
}

TEST(NormParse, FactoriesCheckTheirParameter) {
  EXPECT_THROW(Norm::huber(0), std::invalid_argument);
  EXPECT_THROW(Norm::huber(-1), std::invalid_argument);
  EXPECT_THROW(Norm::huber(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(Norm::huber(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(Norm::tukey(0), std::invalid_argument);
  EXPECT_THROW(Norm::tukey(-4.685), std::invalid_argument);
}

TEST(NormParse, NameRoundTrips) {
  for (const Norm& n : {Norm::l1(), Norm::l2(), Norm::squared_l2(), Norm::huber(2.5),
                        Norm::tukey(3.0), Norm::tukey()}) {
    const Norm back = Norm::parse(n.name());
    EXPECT_EQ(back.kind, n.kind) << n.name();
    EXPECT_NEAR(back.parameter, n.parameter, 1e-6) << n.name();
  }
  EXPECT_EQ(Norm::l1().name(), "l1");
  EXPECT_EQ(Norm::l2().name(), "l2");
  EXPECT_EQ(Norm::squared_l2().name(), "l2sq");
}

}  // namespace
