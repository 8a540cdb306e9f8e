// Ray casting internals shared by the scene, the renderer and the visibility test: a BVH walk
// templated on the scalar (float in the renderer's inner loop, double where exactness
// matters), and ray-occluder intersection.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/scene.h"

namespace geomloss::synthetic::detail {

template <typename T>
struct RayT {
  T o[3];
  T d[3];
  T inv[3];
};

template <typename T>
inline RayT<T> make_ray(const T o[3], const T d[3]) {
  RayT<T> r;
  for (int a = 0; a < 3; ++a) {
    r.o[a] = o[a];
    r.d[a] = d[a];
    r.inv[a] = std::abs(d[a]) > T(1e-30) ? T(1) / d[a] : std::numeric_limits<T>::max();
  }
  return r;
}

// Single precision rectangle.
inline bool rect_hit(const Scene::PackedRect& r, const RayT<float>& ray, float t_min, float& t_best) {
  const float da = ray.d[r.axis];
  if (da == 0.0f) return false;
  const float t = (r.offset - ray.o[r.axis]) / da;
  if (!(t > t_min && t < t_best)) return false;
  const float pu = ray.o[r.u_axis] + t * ray.d[r.u_axis];
  if (pu < r.u0 || pu > r.u1) return false;
  const float pv = ray.o[r.v_axis] + t * ray.d[r.v_axis];
  if (pv < r.v0 || pv > r.v1) return false;
  t_best = t;
  return true;
}

// Double precision rectangle.
inline bool rect_hit(const Surface& s, const RayT<double>& ray, double t_min, double& t_best) {
  const Rect& r = s.rect;
  const double da = ray.d[r.axis];
  if (da == 0.0) return false;
  const double t = (r.offset - ray.o[r.axis]) / da;
  if (!(t > t_min && t < t_best)) return false;
  const double pu = ray.o[r.u_axis] + t * ray.d[r.u_axis];
  if (pu < r.u0 || pu > r.u1) return false;
  const double pv = ray.o[r.v_axis] + t * ray.d[r.v_axis];
  if (pv < r.v0 || pv > r.v1) return false;
  t_best = t;
  return true;
}

// Entry parameter of the ray into a node's box, or +inf when it misses within [t_min, t_max].
template <typename T>
inline T box_entry(const Scene::Node& n, const RayT<T>& ray, T t_min, T t_max) {
  T tn = t_min, tf = t_max;
  for (int a = 0; a < 3; ++a) {
    T t1 = (T(n.lo[a]) - ray.o[a]) * ray.inv[a];
    T t2 = (T(n.hi[a]) - ray.o[a]) * ray.inv[a];
    if (t1 > t2) std::swap(t1, t2);
    tn = t1 > tn ? t1 : tn;
    tf = t2 < tf ? t2 : tf;
    if (tn > tf) return std::numeric_limits<T>::infinity();
  }
  return tn;
}

// Closest rectangle hit with t in (t_min, t_best); t_best is updated. `exclude` is a surface
// id that is skipped (or -1). Returns the surface index or kNoSurface. `any`: stop at the
// first hit found (occlusion queries).
template <typename T, typename RectArray>
inline std::int32_t traverse(const Scene& scene, const RectArray& rects, const RayT<T>& ray, T t_min,
                             T& t_best, std::int32_t exclude = -1, bool any = false) {
  const auto& nodes = scene.nodes();
  if (nodes.empty()) return kNoSurface;
  const auto& leaf = scene.leaf_rects();
  std::int32_t found = kNoSurface;
  std::int32_t stack[64];
  int sp = 0;
  if (box_entry(nodes[0], ray, t_min, t_best) == std::numeric_limits<T>::infinity()) return kNoSurface;
  std::int32_t current = 0;
  while (true) {
    const Scene::Node& n = nodes[current];
    if (n.count > 0) {
      for (std::int32_t k = 0; k < n.count; ++k) {
        const std::int32_t id = leaf[n.first + k];
        if (id == exclude) continue;
        if (rect_hit(rects[id], ray, t_min, t_best)) {
          found = id;
          if (any) return found;
        }
      }
    } else {
      const std::int32_t l = n.first, r = n.first + 1;
      const T el = box_entry(nodes[l], ray, t_min, t_best);
      const T er = box_entry(nodes[r], ray, t_min, t_best);
      const bool hl = el != std::numeric_limits<T>::infinity();
      const bool hr = er != std::numeric_limits<T>::infinity();
      if (hl && hr) {
        if (el <= er) {
          stack[sp++] = r;
          current = l;
        } else {
          stack[sp++] = l;
          current = r;
        }
        continue;
      }
      if (hl) {
        current = l;
        continue;
      }
      if (hr) {
        current = r;
        continue;
      }
    }
    // Pop the next node that can still hold a nearer hit.
    bool popped = false;
    while (sp > 0) {
      const std::int32_t cand = stack[--sp];
      if (box_entry(nodes[cand], ray, t_min, t_best) != std::numeric_limits<T>::infinity()) {
        current = cand;
        popped = true;
        break;
      }
    }
    if (!popped) break;
  }
  return found;
}

// Entering intersection of o + t d with one occluder part, t in (t_min, t_max); a ray starting
// inside the part misses it. On a hit returns t and the outward normal.
inline bool occluder_part_hit(const PlacedOccluderPart& p, const double o[3], const double d[3], double t_min,
                              double t_max, double& t_out, double n_out[3]) {
  if (p.shape == OccluderPart::Shape::kCylinder) {
    const double ox = o[0] - p.x, oy = o[1] - p.y;
    const double a = d[0] * d[0] + d[1] * d[1];
    const double b = 2 * (ox * d[0] + oy * d[1]);
    const double c = ox * ox + oy * oy - p.radius * p.radius;
    const bool inside_xy = c < 0;
    if (inside_xy && o[2] >= p.z0 && o[2] <= p.z1) return false;
    double best = t_max;
    bool hit = false;
    if (a > 1e-18 && !inside_xy) {
      const double disc = b * b - 4 * a * c;
      if (disc >= 0) {
        const double t = (-b - std::sqrt(disc)) / (2 * a);
        if (t > t_min && t < best) {
          const double z = o[2] + t * d[2];
          if (z >= p.z0 && z <= p.z1) {
            best = t;
            hit = true;
            n_out[0] = (ox + t * d[0]) / p.radius;
            n_out[1] = (oy + t * d[1]) / p.radius;
            n_out[2] = 0;
          }
        }
      }
    }
    // Caps.
    if (d[2] != 0) {
      for (int cap = 0; cap < 2; ++cap) {
        const double zc = cap == 0 ? p.z1 : p.z0;
        const bool from_outside = cap == 0 ? o[2] > p.z1 : o[2] < p.z0;
        if (!from_outside) continue;
        const double t = (zc - o[2]) / d[2];
        if (!(t > t_min && t < best)) continue;
        const double x = ox + t * d[0], y = oy + t * d[1];
        if (x * x + y * y <= p.radius * p.radius) {
          best = t;
          hit = true;
          n_out[0] = 0;
          n_out[1] = 0;
          n_out[2] = cap == 0 ? 1 : -1;
        }
      }
    }
    if (hit) t_out = best;
    return hit;
  }
  // Box.
  const double lo[3] = {p.x - p.hx, p.y - p.hy, p.z0};
  const double hi[3] = {p.x + p.hx, p.y + p.hy, p.z1};
  if (o[0] >= lo[0] && o[0] <= hi[0] && o[1] >= lo[1] && o[1] <= hi[1] && o[2] >= lo[2] && o[2] <= hi[2]) {
    return false;
  }
  double tn = -std::numeric_limits<double>::infinity(), tf = std::numeric_limits<double>::infinity();
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > tn) {
      tn = t1;
      axis = a;
    }
    if (t2 < tf) tf = t2;
  }
  if (tn > tf || axis < 0 || !(tn > t_min && tn < t_max)) return false;
  t_out = tn;
  n_out[0] = n_out[1] = n_out[2] = 0;
  n_out[axis] = d[axis] > 0 ? -1 : 1;
  return true;
}

}  // namespace geomloss::synthetic::detail
