// Hamilton quaternions stored as q[4] = (w, x, y, z), the order of COLMAP, NVM and
// ceres/rotation.h. A pose quaternion rotates world into camera coordinates.
// Every function is templated on the scalar T (float, double, ceres::Jet).
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geomloss/scalar.h"

namespace geomloss {

template <typename T>
T quaternion_squared_norm(const T q[4]) {
  return q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
}

template <typename T>
T quaternion_norm(const T q[4]) {
  return safe_sqrt(quaternion_squared_norm(q));
}

// True when q is a rotation that can be computed: |q|^2 (its value part) is positive and
// finite. A zero quaternion, one with a NaN or infinite entry, or one so small or large that
// |q|^2 underflows to 0 or overflows (R(q) divides by it) is not. Readers reject such q at
// the file's offset; the Ceres costs return false for them.
template <typename T>
bool is_usable_quaternion(const T q[4]) {
  const double n2 = static_cast<double>(value_of(quaternion_squared_norm(q)));
  return n2 > 0 && n2 <= std::numeric_limits<double>::max();
}

// out = q / |q|. Throws std::invalid_argument when |q| is zero or not finite: a zero
// quaternion is no rotation, and silently returning NaN would poison a whole batch.
template <typename T>
void quaternion_normalize(const T q[4], T out[4]) {
  const T n = quaternion_norm(q);
  const auto nv = value_of(n);
  if (!is_usable_quaternion(q)) {
    throw std::invalid_argument("quaternion_normalize: quaternion norm is " + std::to_string(nv) +
                                "; expected a finite, non-zero quaternion (w, x, y, z)");
  }
  for (int i = 0; i < 4; ++i) out[i] = q[i] / n;
}

// The representative of {q, -q} on the w >= 0 hemisphere (paper 3.3.1). When w == 0 both
// signs lie on the boundary; the first non-zero of (x, y, z) is then made positive so the
// choice is deterministic.
template <typename T>
void quaternion_canonical_hemisphere(const T q[4], T out[4]) {
  bool negate = value_of(q[0]) < 0;
  if (value_of(q[0]) == 0) {
    for (int i = 1; i < 4; ++i) {
      if (value_of(q[i]) != 0) {
        negate = value_of(q[i]) < 0;
        break;
      }
    }
  }
  for (int i = 0; i < 4; ++i) out[i] = negate ? -q[i] : q[i];
}

template <typename T>
void quaternion_conjugate(const T q[4], T out[4]) {
  out[0] = q[0];
  out[1] = -q[1];
  out[2] = -q[2];
  out[3] = -q[3];
}

// out = a * b (Hamilton product): rotating by b, then by a. out may not alias a or b.
template <typename T>
void quaternion_product(const T a[4], const T b[4], T out[4]) {
  out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
  out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
  out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
  out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

// Row-major 3x3 rotation matrix of q. q need not be unit: the matrix is divided by |q|^2,
// so q and s*q (s != 0) give the same rotation. Throws on a zero quaternion.
template <typename T>
void quaternion_to_rotation_matrix(const T q[4], T R[9]) {
  const T n2 = quaternion_squared_norm(q);
  if (!(value_of(n2) > 0)) {
    throw std::invalid_argument("quaternion_to_rotation_matrix: zero quaternion");
  }
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  const T s = T(2) / n2;
  R[0] = T(1) - s * (y * y + z * z);
  R[1] = s * (x * y - w * z);
  R[2] = s * (x * z + w * y);
  R[3] = s * (x * y + w * z);
  R[4] = T(1) - s * (x * x + z * z);
  R[5] = s * (y * z - w * x);
  R[6] = s * (x * z - w * y);
  R[7] = s * (y * z + w * x);
  R[8] = T(1) - s * (x * x + y * y);
}

// The unit quaternion (w >= 0) of a row-major rotation matrix, by Shepperd's method: the
// largest of the four diagonal combinations is used as the pivot, so it is accurate for
// every rotation, 180 degrees included.
template <typename T>
void rotation_matrix_to_quaternion(const T R[9], T q[4]) {
  using std::sqrt;
  const T trace = R[0] + R[4] + R[8];
  const auto tv = value_of(trace);
  const auto r00 = value_of(R[0]), r11 = value_of(R[4]), r22 = value_of(R[8]);
  T out[4];
  if (tv >= r00 && tv >= r11 && tv >= r22) {
    const T s = sqrt(T(1) + trace) * T(2);  // s = 4 w
    out[0] = s / T(4);
    out[1] = (R[7] - R[5]) / s;
    out[2] = (R[2] - R[6]) / s;
    out[3] = (R[3] - R[1]) / s;
  } else if (r00 >= r11 && r00 >= r22) {
    const T s = sqrt(T(1) + R[0] - R[4] - R[8]) * T(2);  // s = 4 x
    out[0] = (R[7] - R[5]) / s;
    out[1] = s / T(4);
    out[2] = (R[1] + R[3]) / s;
    out[3] = (R[2] + R[6]) / s;
  } else if (r11 >= r22) {
    const T s = sqrt(T(1) + R[4] - R[0] - R[8]) * T(2);  // s = 4 y
    out[0] = (R[2] - R[6]) / s;
    out[1] = (R[1] + R[3]) / s;
    out[2] = s / T(4);
    out[3] = (R[5] + R[7]) / s;
  } else {
    const T s = sqrt(T(1) + R[8] - R[0] - R[4]) * T(2);  // s = 4 z
    out[0] = (R[3] - R[1]) / s;
    out[1] = (R[2] + R[6]) / s;
    out[2] = (R[5] + R[7]) / s;
    out[3] = s / T(4);
  }
  T unit[4];
  quaternion_normalize(out, unit);
  quaternion_canonical_hemisphere(unit, q);
}

// out = R(q) p for a unit quaternion q (no normalisation: the caller guarantees |q| = 1).
// Uses p + 2 w (v x p) + 2 v x (v x p), 18 multiplications instead of a full matrix.
template <typename T>
void unit_quaternion_rotate_point(const T q[4], const T p[3], T out[3]) {
  const T& w = q[0];
  const T vx = q[1], vy = q[2], vz = q[3];
  const T cx = vy * p[2] - vz * p[1];  // c = v x p
  const T cy = vz * p[0] - vx * p[2];
  const T cz = vx * p[1] - vy * p[0];
  const T dx = vy * cz - vz * cy;  // d = v x c
  const T dy = vz * cx - vx * cz;
  const T dz = vx * cy - vy * cx;
  out[0] = p[0] + T(2) * (w * cx + dx);
  out[1] = p[1] + T(2) * (w * cy + dy);
  out[2] = p[2] + T(2) * (w * cz + dz);
}

// out = R(q / |q|) p for any non-zero q. Throws on a zero quaternion.
template <typename T>
void quaternion_rotate_point(const T q[4], const T p[3], T out[3]) {
  T unit[4];
  quaternion_normalize(q, unit);
  unit_quaternion_rotate_point(unit, p, out);
}

// Geodesic angle between the rotations of q1 and q2, in radians, in [0, pi]:
// 2 atan2(|vec(q1* q2)|, |w(q1* q2)|). q and -q are the same rotation and give 0; neither
// input needs to be unit (atan2 is scale invariant). Unlike 2 acos(|<q1, q2>|), the slope
// stays finite near 0 and near pi. When vec(q1* q2) is exactly zero the subgradient 0 is
// returned; for general q1 == q2 rounding leaves a ~1e-17 vector part, and the slope is then
// a finite unit-length direction, never NaN.
template <typename T>
T quaternion_angle_rad(const T q1[4], const T q2[4]) {
  using std::abs;
  using std::atan2;
  T c[4], d[4];
  quaternion_conjugate(q1, c);
  quaternion_product(c, q2, d);
  const T vec_norm = safe_sqrt(d[1] * d[1] + d[2] * d[2] + d[3] * d[3]);
  return T(2) * atan2(vec_norm, abs(d[0]));
}

template <typename T>
T quaternion_angle_deg(const T q1[4], const T q2[4]) {
  return quaternion_angle_rad(q1, q2) * T(180.0 / 3.14159265358979323846);
}

}  // namespace geomloss
