// Scalar helpers shared by every functor. The functors are templated on T, which may be
// float, double or ceres::Jet<...>; this header stays free of Ceres so that plain code,
// Ceres and LibTorch all include the same maths.
#pragma once

#include <cmath>

namespace geomloss {

// The value part of a scalar: itself for float/double, `.a` for a ceres::Jet. Branches
// (exclusion tests, hemisphere choice) look at values only, so they behave the same for
// every T and never touch derivatives.
inline double value_of(double x) { return x; }
inline float value_of(float x) { return x; }
template <typename J>
auto value_of(const J& jet) -> decltype(jet.a) {
  return jet.a;
}

// sqrt(s) for a squared length s = sum of squares >= 0 whose derivative stays finite at
// s == 0. At exactly zero, sqrt has an infinite slope and a Jet would turn 0 * inf into
// NaN; returning s itself there gives value 0, and since the derivative of a sum of
// squares vanishes where it is zero, a zero derivative (a valid subgradient of the norm).
template <typename T>
T safe_sqrt(const T& s) {
  using std::sqrt;
  if (value_of(s) <= 0) return s;
  return sqrt(s);
}

}  // namespace geomloss
