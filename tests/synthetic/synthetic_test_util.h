// Shared fixtures for the synthetic scene tests: small, fast versions of the presets (low
// texture resolution; the geometry, poses and occluders are those of the full presets).
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/visibility.h"

namespace synthetic_test {

namespace gs = geomloss::synthetic;

inline const gs::SyntheticDataset& small_street() {
  static const gs::SyntheticDataset ds = [] {
    gs::PresetOptions o;
    o.texel_scale = 0.35;
    o.frames_per_sequence = 12;
    return gs::make_street(o);
  }();
  return ds;
}

inline const gs::SyntheticDataset& small_room() {
  static const gs::SyntheticDataset ds = [] {
    gs::PresetOptions o;
    o.texel_scale = 0.5;
    o.frames_per_sequence = 12;
    return gs::make_room(o);
  }();
  return ds;
}

inline std::vector<gs::Frame> all_frames(const gs::SyntheticDataset& ds) {
  std::vector<gs::Frame> frames;
  for (const auto& s : ds.sequences) frames.insert(frames.end(), s.frames.begin(), s.frames.end());
  return frames;
}

// World-to-camera rotation from (w, x, y, z) through Eigen: an implementation independent
// of the library's own quaternion code.
inline Eigen::Matrix3d rotation_of(const gs::Pose& pose) {
  return Eigen::Quaterniond(pose.q[0], pose.q[1], pose.q[2], pose.q[3]).normalized().toRotationMatrix();
}

// Pixel of world point g, or false when it is not in front of the camera.
inline bool project(const gs::Camera& cam, const gs::Pose& pose, const Eigen::Vector3d& g, Eigen::Vector2d* uv,
                    double* depth) {
  const Eigen::Vector3d p = rotation_of(pose) * (g - pose.centre);
  if (!(p.z() > 0)) return false;
  *uv = Eigen::Vector2d(cam.fx * p.x() / p.z() + cam.cx, cam.fy * p.y() / p.z() + cam.cy);
  *depth = p.z();
  return true;
}

// Does the segment from a to b pass through one of the occluders' parts (shrunk by `shrink`)?
// Dense sampling at 2 mm steps over the stretch of the segment that comes within reach of a
// part's axis: an implementation independent of the library's ray-occluder intersection.
inline bool segment_hits_occluders(const std::vector<gs::PlacedOccluderPart>& parts, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, double shrink = 0.002) {
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector2d dxy = d.head<2>();
  for (const auto& part : parts) {
    const double reach = (part.shape == gs::OccluderPart::Shape::kCylinder ? part.radius
                                                                           : std::hypot(part.hx, part.hy)) + 0.01;
    // The parameter range where the segment's ground track is within `reach` of the part.
    double t0 = 0, t1 = 1;
    const Eigen::Vector2d rel = Eigen::Vector2d(part.x, part.y) - a.head<2>();
    if (dxy.squaredNorm() > 1e-18) {
      const double tc = rel.dot(dxy) / dxy.squaredNorm();
      const double dist = (rel - tc * dxy).norm();
      if (dist > reach) continue;
      const double half = std::sqrt(reach * reach - dist * dist) / dxy.norm();
      t0 = std::max(0.0, tc - half);
      t1 = std::min(1.0, tc + half);
      if (t0 >= t1) continue;
    } else if (rel.norm() > reach) {
      continue;
    }
    const int steps = static_cast<int>((t1 - t0) * d.norm() / 0.002) + 2;
    for (int k = 0; k <= steps; ++k) {
      const double t = t0 + (t1 - t0) * k / steps;
      if (t <= 1e-9 || t >= 1 - 1e-9) continue;
      const Eigen::Vector3d p = a + t * d;
      if (p.z() <= part.z0 + shrink || p.z() >= part.z1 - shrink) continue;
      if (part.shape == gs::OccluderPart::Shape::kCylinder) {
        if (std::hypot(p.x() - part.x, p.y() - part.y) < part.radius - shrink) return true;
      } else if (std::abs(p.x() - part.x) < part.hx - shrink && std::abs(p.y() - part.y) < part.hy - shrink) {
        return true;
      }
    }
  }
  return false;
}

inline bool images_equal(const gs::Render& a, const gs::Render& b) {
  return a.image.rgb == b.image.rgb && a.depth == b.depth && a.surface == b.surface;
}

// Frames (indices into all_frames) where an occluder covers at least `min_pixels` pixels.
inline std::vector<std::size_t> frames_with_occluders(const gs::SyntheticDataset& ds, const gs::Camera& cam,
                                                      int min_pixels) {
  std::vector<std::size_t> out;
  const auto frames = all_frames(ds);
  gs::RenderOptions opt;
  opt.nuisances = gs::Nuisances::none();
  opt.nuisances.occluders = true;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const gs::Render r = gs::render(ds.scene, cam, frames[i], opt);
    int n = 0;
    for (auto id : r.surface) n += id >= gs::kOccluderIdBase;
    if (n >= min_pixels) out.push_back(i);
  }
  return out;
}

}  // namespace synthetic_test
