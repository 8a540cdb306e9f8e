// Pinhole projection pi(x, q, g) = K R(q) (g - x): x the camera centre, q (w, x, y, z)
// rotating world into camera coordinates, camera looking down +z with x right and y down
// (COLMAP's frame). The paper writes K (R g + x) with x a translation; we keep the centre,
// as PoseNet regresses it, and precompute t = -R x so a point costs one matrix product.
#pragma once

#include <limits>

#include "geomloss/quaternion.h"
#include "geomloss/scalar.h"

namespace geomloss {

// Pixel coordinates u = fx X/Z + cx, v = fy Y/Z + cy. The default is the paper's identity
// K, under which "pixels" are normalised image coordinates.
struct PinholeIntrinsics {
  double fx = 1, fy = 1, cx = 0, cy = 0;
};

// The image rectangle a projection must fall in, [u_min - margin, u_max + margin] x
// [v_min - margin, v_max + margin], in the coordinates K produces: [0, w] x [0, h] with the
// pixel intrinsics of a w x h image; with the paper's identity K, the same image's rectangle
// in normalised coordinates, [-cx/fx, (w - cx)/fx] x [-cy/fy, (h - cy)/fy] (normalised()).
// An infinite side is not tested (the default: no bounds at all).
struct ImageBounds {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  // Four sides, never two sizes: ImageBounds{640, 480} does not compile (use pixels()).
  constexpr ImageBounds() = default;
  constexpr ImageBounds(double u_lo, double u_hi, double v_lo, double v_hi)
      : u_min(u_lo), u_max(u_hi), v_min(v_lo), v_max(v_hi) {}

  double u_min = -kInfinity, u_max = kInfinity, v_min = -kInfinity, v_max = kInfinity;

  // [0, width] x [0, height], pixels.
  static ImageBounds pixels(double width, double height) { return {0, width, 0, height}; }
  // The pixel rectangle of a width x height image of camera K in normalised coordinates.
  static ImageBounds normalised(const PinholeIntrinsics& K, double width, double height) {
    return {-K.cx / K.fx, (width - K.cx) / K.fx, -K.cy / K.fy, (height - K.cy) / K.fy};
  }
};

// World-to-camera transform p_cam = R g + t, R row-major.
template <typename T>
struct WorldToCamera {
  T R[9];
  T t[3];
};

// The transform of a camera with centre c and orientation q (any non-zero scale: q is
// normalised). Throws on a zero quaternion.
template <typename T>
WorldToCamera<T> world_to_camera(const T centre[3], const T q[4]) {
  WorldToCamera<T> pose;
  T unit[4];
  quaternion_normalize(q, unit);
  quaternion_to_rotation_matrix(unit, pose.R);
  for (int r = 0; r < 3; ++r) {
    pose.t[r] = -(pose.R[3 * r] * centre[0] + pose.R[3 * r + 1] * centre[1] +
                  pose.R[3 * r + 2] * centre[2]);
  }
  return pose;
}

// p_cam = R g + t. G is the point's scalar type: a constant (double/float) point times a
// Jet pose costs a scalar-times-Jet product, not a Jet-times-Jet one.
template <typename T, typename G>
void transform_point(const WorldToCamera<T>& pose, const G g[3], T p[3]) {
  for (int r = 0; r < 3; ++r) {
    p[r] = pose.R[3 * r] * g[0] + pose.R[3 * r + 1] * g[1] + pose.R[3 * r + 2] * g[2] + pose.t[r];
  }
}

// Pixel of a camera-frame point with Z != 0 (the caller checks the depth).
template <typename T>
void project_camera_point(const T p[3], const PinholeIntrinsics& K, T uv[2]) {
  const T inv_z = T(1) / p[2];
  uv[0] = p[0] * inv_z * T(K.fx) + T(K.cx);
  uv[1] = p[1] * inv_z * T(K.fy) + T(K.cy);
}

// A NaN coordinate is outside any finite side (and passes an untested one, so a diverged
// prediction still produces a NaN loss rather than silently using no point).
inline bool within_bounds(double u, double v, const ImageBounds& bounds, double margin) {
  auto inside = [margin](double x, double lo, double hi) {
    return (lo == -ImageBounds::kInfinity || x >= lo - margin) && (hi == ImageBounds::kInfinity || x <= hi + margin);
  };
  return inside(u, bounds.u_min, bounds.u_max) && inside(v, bounds.v_min, bounds.v_max);
}

// pi(x, q, g) for a camera given by its transform: returns false, leaving uv unset, when
// the point is not strictly in front of the camera (depth <= min_depth).
template <typename T, typename G>
bool project_point(const WorldToCamera<T>& pose, const PinholeIntrinsics& K, const G g[3],
                   double min_depth, T uv[2]) {
  T p[3];
  transform_point(pose, g, p);
  if (!(value_of(p[2]) > min_depth)) return false;
  project_camera_point(p, K, uv);
  return true;
}

}  // namespace geomloss
