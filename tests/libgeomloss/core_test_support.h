// Shared helpers of the header-only core's tests: the scalar types every functor is
// instantiated for, value comparison across those types, and the Jet-versus-central-
// difference derivative check. Test-only; nothing here is part of the library.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>

#include <ceres/jet.h>

#include "geomloss/scalar.h"

namespace geomloss_test {

using Jet4 = ceres::Jet<double, 4>;

// Every functor runs for these three scalars (Sophus/manif habit).
using ScalarTypes = ::testing::Types<double, float, Jet4>;

struct ScalarTypeNames {
  template <typename T>
  static std::string GetName(int) {
    if (std::is_same_v<T, double>) return "double";
    if (std::is_same_v<T, float>) return "float";
    return "Jet";
  }
};

// The value of any scalar as a double (`.a` for a Jet).
template <typename T>
double val(const T& x) {
  return static_cast<double>(geomloss::value_of(x));
}

// Relative tolerance of a value computed in T from O(1) inputs.
template <typename T>
double tol() {
  return std::is_same_v<T, float> ? 2e-5 : 1e-12;
}

// |actual - expected| <= scale * tol<T>() * max(1, |expected|).
template <typename T>
::testing::AssertionResult Close(const T& actual, double expected, double scale = 1.0) {
  const double a = val(actual);
  const double bound = scale * tol<T>() * std::max(1.0, std::abs(expected));
  if (std::abs(a - expected) <= bound) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "value " << a << " differs from expected " << expected
                                       << " by " << std::abs(a - expected) << " > " << bound;
}

template <typename T, std::size_t N>
std::array<T, N> cast(const std::array<double, N>& in) {
  std::array<T, N> out;
  for (std::size_t i = 0; i < N; ++i) out[i] = T(in[i]);
  return out;
}

template <typename T, std::size_t N>
std::array<double, N> values(const std::array<T, N>& in) {
  std::array<double, N> out;
  for (std::size_t i = 0; i < N; ++i) out[i] = val(in[i]);
  return out;
}

template <int N>
bool all_finite(const ceres::Jet<double, N>& j) {
  if (!std::isfinite(j.a)) return false;
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(j.v[i])) return false;
  }
  return true;
}

// Jacobian of f: R^N -> R^M by forward-mode Jets. f is a generic callable taking a
// pointer to N scalars and returning std::array<scalar, M>.
template <int N, std::size_t M, typename F>
std::array<std::array<double, N>, M> jet_jacobian(F&& f, const std::array<double, N>& x) {
  using J = ceres::Jet<double, N>;
  std::array<J, N> xj;
  for (int i = 0; i < N; ++i) xj[i] = J(x[i], i);
  const std::array<J, M> y = f(xj.data());
  std::array<std::array<double, N>, M> jac;
  for (std::size_t m = 0; m < M; ++m) {
    for (int i = 0; i < N; ++i) jac[m][i] = y[m].v[i];
  }
  return jac;
}

// The same Jacobian by central differences of f evaluated in double with step h.
template <int N, std::size_t M, typename F>
std::array<std::array<double, N>, M> central_jacobian(F&& f, const std::array<double, N>& x,
                                                      double h) {
  std::array<std::array<double, N>, M> jac;
  for (int i = 0; i < N; ++i) {
    std::array<double, N> xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const std::array<double, M> fp = f(xp.data());
    const std::array<double, M> fm = f(xm.data());
    for (std::size_t m = 0; m < M; ++m) jac[m][i] = (fp[m] - fm[m]) / (2 * h);
  }
  return jac;
}

// Asserts that the Jet Jacobian of f at x matches central differences:
// |jet - fd| <= rel_tol * max(|fd|, floor) entry by entry. Also asserts the Jet value
// equals the double value and every Jet entry is finite.
template <int N, std::size_t M, typename F>
void expect_jacobian_matches_central_differences(F&& f, const std::array<double, N>& x,
                                                 double h = 1e-6, double rel_tol = 1e-6,
                                                 double floor = 1.0) {
  using J = ceres::Jet<double, N>;
  std::array<J, N> xj;
  for (int i = 0; i < N; ++i) xj[i] = J(x[i], i);
  const std::array<J, M> yj = f(xj.data());
  std::array<double, N> xd = x;
  const std::array<double, M> yd = f(xd.data());
  const auto fd = central_jacobian<N, M>(f, x, h);
  for (std::size_t m = 0; m < M; ++m) {
    ASSERT_TRUE(all_finite(yj[m])) << "output " << m;
    EXPECT_NEAR(yj[m].a, yd[m], 1e-12 * std::max(1.0, std::abs(yd[m]))) << "output " << m;
    for (int i = 0; i < N; ++i) {
      EXPECT_NEAR(yj[m].v[i], fd[m][i], rel_tol * std::max(std::abs(fd[m][i]), floor))
          << "d output " << m << " / d input " << i;
    }
  }
}

// Scalar-valued convenience: f returns one scalar.
template <int N, typename F>
void expect_gradient_matches_central_differences(F&& f, const std::array<double, N>& x,
                                                 double h = 1e-6, double rel_tol = 1e-6,
                                                 double floor = 1.0) {
  auto wrapped = [&](auto* p) {
    using T = std::decay_t<decltype(p[0])>;
    return std::array<T, 1>{f(p)};
  };
  expect_jacobian_matches_central_differences<N, 1>(wrapped, x, h, rel_tol, floor);
}

}  // namespace geomloss_test
