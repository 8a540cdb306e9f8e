#include "geomloss/synthetic/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geomloss/util/parallel_for.h"
#include "raycast.h"

namespace geomloss::synthetic {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kRayTMin = 1e-4f;

// Rotated 2 x 2 grid sub-pixel offsets.
constexpr float kSubX[4] = {0.375f, 0.875f, 0.125f, 0.625f};
constexpr float kSubY[4] = {0.125f, 0.375f, 0.625f, 0.875f};

struct CameraRays {
  float c2w[9];  // camera-to-world rotation R^T, row-major
  float centre[3];
  double centre_d[3];
  float fx, fy, cx, cy;

  CameraRays(const Camera& cam, const Pose& pose) {
    const auto R = pose.rotation();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c2w[i * 3 + j] = static_cast<float>(R[j * 3 + i]);
    }
    for (int i = 0; i < 3; ++i) {
      centre[i] = static_cast<float>(pose.centre[i]);
      centre_d[i] = pose.centre[i];
    }
    fx = static_cast<float>(cam.fx);
    fy = static_cast<float>(cam.fy);
    cx = static_cast<float>(cam.cx);
    cy = static_cast<float>(cam.cy);
  }
  void direction(float u, float v, float d[3]) const {
    const float xn = (u - cx) / fx, yn = (v - cy) / fy;
    for (int i = 0; i < 3; ++i) d[i] = c2w[i * 3] * xn + c2w[i * 3 + 1] * yn + c2w[i * 3 + 2];
  }
};

// Occluder parts at one instant with their conservative pixel bounding boxes under one pose.
struct PlacedSet {
  std::vector<PlacedOccluderPart> parts;
  std::vector<std::array<float, 4>> boxes;  // u0, v0, u1, v1
};

PlacedSet place_and_bound(const Scene& scene, double time, const Camera& cam, const Pose& pose) {
  PlacedSet set;
  set.parts = place_occluders(scene, time);
  const auto R = pose.rotation();
  for (const auto& p : set.parts) {
    const double rx = p.shape == OccluderPart::Shape::kCylinder ? p.radius : p.hx;
    const double ry = p.shape == OccluderPart::Shape::kCylinder ? p.radius : p.hy;
    float u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
    int behind = 0;
    for (int k = 0; k < 8; ++k) {
      const double g[3] = {p.x + (k & 1 ? rx : -rx), p.y + (k & 2 ? ry : -ry), k & 4 ? p.z1 : p.z0};
      double c[3];
      for (int r = 0; r < 3; ++r) {
        c[r] = R[3 * r] * (g[0] - pose.centre[0]) + R[3 * r + 1] * (g[1] - pose.centre[1]) +
               R[3 * r + 2] * (g[2] - pose.centre[2]);
      }
      if (c[2] <= 1e-3) {
        ++behind;
        continue;
      }
      const auto u = static_cast<float>(cam.fx * c[0] / c[2] + cam.cx);
      const auto v = static_cast<float>(cam.fy * c[1] / c[2] + cam.cy);
      u0 = std::min(u0, u);
      u1 = std::max(u1, u);
      v0 = std::min(v0, v);
      v1 = std::max(v1, v);
    }
    if (behind == 8) {
      set.boxes.push_back({1, 1, -1, -1});  // never overlaps
    } else if (behind > 0) {
      set.boxes.push_back({-kInf, -kInf, kInf, kInf});
    } else {
      set.boxes.push_back({u0 - 1.0f, v0 - 1.0f, u1 + 1.0f, v1 + 1.0f});
    }
  }
  return set;
}

struct Shader {
  const Scene& scene;
  const Environment& env;
  float sun[3];
  float spacing;  // angular spacing of the samples (radians, about 0.5 px)
  bool occluders;

  Shader(const Scene& s, const Camera& cam, bool occ) : scene(s), env(s.environment()), occluders(occ) {
    for (int i = 0; i < 3; ++i) sun[i] = static_cast<float>(env.sun_direction[i]);
    spacing = static_cast<float>(0.5 / cam.fx);
  }

  float light(const float n[3]) const {
    const float nd = n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2];
    return env.ambient + env.diffuse * std::max(0.0f, nd) + env.sky_light * std::max(0.0f, n[2]);
  }

  void sky(const float d[3], float out[3]) const {
    if (!env.sky) {
      out[0] = env.background[0];
      out[1] = env.background[1];
      out[2] = env.background[2];
      return;
    }
    const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const float e = d[2] / len;
    const float h = std::sqrt(std::clamp(e, 0.0f, 1.0f));
    for (int c = 0; c < 3; ++c) out[c] = env.sky_horizon[c] + (env.sky_zenith[c] - env.sky_horizon[c]) * h;
    if (e > 0) {
      const float k = 1.0f / (e + 0.12f);
      const float n = fbm(d[0] / len * k, d[1] / len * k, 0.7f, 3, 0x5eed5u);
      float cloud = std::clamp((n - 0.5f) * 4.0f, 0.0f, 1.0f);
      cloud *= 0.85f;
      for (int c = 0; c < 3; ++c) out[c] += (0.96f - out[c]) * cloud;
    }
  }

  // Colour of the ray o + t d. `parts`/`boxes`: the occluders at this instant; (u, v) the
  // sample's pixel coordinates for the occluder boxes.
  // The sky is smooth: it is evaluated once per pixel, along the pixel centre's direction
  // (`sky_dir`), and cached in `sky_cache` (sky_cache[0] < 0: not yet).
  void shade(const detail::RayT<float>& ray, const double od[3], const PlacedSet* occ,
             const std::vector<int>& candidates, float u, float v, const float sky_dir[3], float sky_cache[3],
             float out[3]) const {
    float t_best = kInf;
    const std::int32_t id = detail::traverse(scene, scene.packed_rects(), ray, kRayTMin, t_best);
    if (occluders && occ != nullptr && !candidates.empty()) {
      const double dd[3] = {ray.d[0], ray.d[1], ray.d[2]};
      double best = t_best == kInf ? std::numeric_limits<double>::infinity() : static_cast<double>(t_best);
      int part = -1;
      double normal[3] = {0, 0, 1};
      for (const int ki : candidates) {
        const auto k = static_cast<std::size_t>(ki);
        const auto& b = occ->boxes[k];
        if (u < b[0] || u > b[2] || v < b[1] || v > b[3]) continue;
        double t, n[3];
        if (detail::occluder_part_hit(occ->parts[k], od, dd, kRayTMin, best, t, n)) {
          best = t;
          part = ki;
          normal[0] = n[0];
          normal[1] = n[1];
          normal[2] = n[2];
        }
      }
      if (part >= 0) {
        const float nf[3] = {static_cast<float>(normal[0]), static_cast<float>(normal[1]),
                             static_cast<float>(normal[2])};
        const float l = light(nf);
        const Colour& c = occ->parts[static_cast<std::size_t>(part)].colour;
        const float dist = static_cast<float>(best) * std::sqrt(dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2]);
        for (int i = 0; i < 3; ++i) out[i] = c[i] * l;
        fog(dist, out);
        return;
      }
    }
    if (id == kNoSurface) {
      if (sky_cache[0] < 0) sky(sky_dir, sky_cache);
      out[0] = sky_cache[0];
      out[1] = sky_cache[1];
      out[2] = sky_cache[2];
      return;
    }
    const Surface& s = scene.surfaces()[static_cast<std::size_t>(id)];
    const Rect& r = s.rect;
    const auto& pr = scene.packed_rects()[static_cast<std::size_t>(id)];
    const float pu = ray.o[pr.u_axis] + t_best * ray.d[pr.u_axis];
    const float pv = ray.o[pr.v_axis] + t_best * ray.d[pr.v_axis];
    const Texture& tex = scene.textures()[static_cast<std::size_t>(s.texture)];
    const float ss = (r.s_flip ? pr.u1 - pu : pu - pr.u0) * static_cast<float>(tex.scale_s);
    const float tt = (r.t_flip ? pr.v1 - pv : pv - pr.v0) * static_cast<float>(tex.scale_t);
    const float dlen = std::sqrt(ray.d[0] * ray.d[0] + ray.d[1] * ray.d[1] + ray.d[2] * ray.d[2]);
    const float dist = t_best * dlen;
    const float cosine = std::max(std::abs(ray.d[pr.axis]) / dlen, 0.25f);
    const float texels = dist * spacing / cosine * static_cast<float>(tex.scale_s);
    const float lod = texels > 1.0f ? std::log2(texels) : 0.0f;
    float albedo[3];
    tex.sample(ss, tt, lod, albedo);
    float n[3] = {0, 0, 0};
    n[pr.axis] = ray.d[pr.axis] > 0 ? -1.0f : 1.0f;
    const float l = light(n);
    for (int i = 0; i < 3; ++i) out[i] = albedo[i] * l;
    fog(dist, out);
  }

  void fog(float dist, float out[3]) const {
    if (!(env.fog_distance > 0)) return;
    const float f = 1.0f - std::exp(-dist / env.fog_distance);
    for (int i = 0; i < 3; ++i) out[i] += (env.sky_horizon[i] - out[i]) * f;
  }
};

}  // namespace

Eigen::Vector3d pixel_ray(const Camera& camera, const Pose& pose, double u, double v) {
  const auto R = pose.rotation();
  const double xn = (u - camera.cx) / camera.fx, yn = (v - camera.cy) / camera.fy;
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) d[i] = R[i] * xn + R[3 + i] * yn + R[6 + i];
  return d;
}

std::vector<PlacedOccluderPart> place_occluders(const Scene& scene, double time) {
  std::vector<PlacedOccluderPart> out;
  const auto& occ = scene.occluders();
  for (std::size_t k = 0; k < occ.size(); ++k) {
    const Eigen::Vector2d p = occ[k].position(time);
    for (const auto& part : occ[k].parts) {
      PlacedOccluderPart q;
      q.shape = part.shape;
      q.x = p.x() + part.dx;
      q.y = p.y() + part.dy;
      q.radius = part.radius;
      q.hx = part.hx;
      q.hy = part.hy;
      q.z0 = part.z0;
      q.z1 = part.z1;
      q.colour = part.colour;
      q.id = kOccluderIdBase + static_cast<std::int32_t>(k);
      out.push_back(q);
    }
  }
  return out;
}

double intersect_occluders(const std::vector<PlacedOccluderPart>& parts, const Eigen::Vector3d& o,
                           const Eigen::Vector3d& d, double t_min, double t_max, std::int32_t* id) {
  const double od[3] = {o.x(), o.y(), o.z()}, dd[3] = {d.x(), d.y(), d.z()};
  double best = t_max;
  bool hit = false;
  for (const auto& p : parts) {
    double t, n[3];
    if (detail::occluder_part_hit(p, od, dd, t_min, best, t, n)) {
      best = t;
      hit = true;
      if (id != nullptr) *id = p.id;
    }
  }
  return hit ? best : std::numeric_limits<double>::infinity();
}

Render render(const Scene& scene, const Camera& camera, const Frame& frame, const RenderOptions& options) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0)) {
    throw std::invalid_argument("render: camera " + std::to_string(camera.width) + " x " +
                                std::to_string(camera.height) + " with fx " + std::to_string(camera.fx) +
                                " is not a valid pinhole camera");
  }
  const Nuisances& nz = options.nuisances;
  const int W = camera.width, H = camera.height;
  Render out;
  out.width = W;
  out.height = H;
  out.nuisances = nz;
  out.image = RgbImage(W, H);
  out.depth.assign(static_cast<std::size_t>(W) * H, kInf);
  out.surface.assign(static_cast<std::size_t>(W) * H, kNoSurface);

  // Time samples: the frame's pose for all four sub-pixel rays, or (motion blur) a distinct
  // instant of the exposure for each of the 4 * blur_samples rays of a pixel.
  const bool blur = nz.motion_blur && options.blur_samples > 0;
  const int n_time = blur ? options.blur_samples : 1;
  const int n_instants = blur ? 4 * n_time : 1;
  std::vector<CameraRays> cams;
  std::vector<PlacedSet> occ;
  for (int k = 0; k < n_instants; ++k) {
    Pose pose = frame.pose;
    double time = frame.time;
    if (blur) {
      const double s = (k + 0.5) / n_instants;
      pose = interpolate(frame.exposure_start, frame.exposure_end, s);
      time = frame.time + (s - 0.5) * frame.exposure_s;
    }
    cams.emplace_back(camera, pose);
    occ.push_back(nz.occluders ? place_and_bound(scene, time, camera, pose) : PlacedSet{});
  }
  const CameraRays nominal(camera, frame.pose);
  const PlacedSet nominal_occ = nz.occluders ? place_and_bound(scene, frame.time, camera, frame.pose) : PlacedSet{};

  const Shader shader(scene, camera, nz.occluders);
  const Lighting& lt = frame.lighting;
  const bool relight = nz.lighting;
  const float inv_samples = 1.0f / static_cast<float>(4 * n_time);

  util::parallel_for(H, options.threads, [&](int row) {
    Rng rng(hash_seed({options.seed, static_cast<std::uint64_t>(frame.index), static_cast<std::uint64_t>(row)}));
    // The occluder parts whose pixel boxes overlap this row, per instant.
    auto row_candidates = [row](const PlacedSet& set) {
      std::vector<int> idx;
      for (std::size_t k = 0; k < set.boxes.size(); ++k) {
        if (set.boxes[k][1] <= static_cast<float>(row + 1) && set.boxes[k][3] >= static_cast<float>(row)) {
          idx.push_back(static_cast<int>(k));
        }
      }
      return idx;
    };
    std::vector<std::vector<int>> cand(occ.size());
    for (std::size_t k = 0; k < occ.size(); ++k) cand[k] = row_candidates(occ[k]);
    const std::vector<int> nominal_cand = row_candidates(nominal_occ);
    for (int col = 0; col < W; ++col) {
      const std::size_t idx = static_cast<std::size_t>(row) * W + col;
      // Depth and id through the pixel centre at the frame's pose.
      {
        float d[3];
        const float u = col + 0.5f, v = row + 0.5f;
        nominal.direction(u, v, d);
        const auto ray = detail::make_ray(nominal.centre, d);
        float t_best = kInf;
        std::int32_t id = detail::traverse(scene, scene.packed_rects(), ray, kRayTMin, t_best);
        if (nz.occluders && !nominal_cand.empty()) {
          const double dd[3] = {d[0], d[1], d[2]};
          double best = t_best == kInf ? std::numeric_limits<double>::infinity() : static_cast<double>(t_best);
          for (const int ki : nominal_cand) {
            const auto k = static_cast<std::size_t>(ki);
            const auto& b = nominal_occ.boxes[k];
            if (u < b[0] || u > b[2] || v < b[1] || v > b[3]) continue;
            double t, n[3];
            if (detail::occluder_part_hit(nominal_occ.parts[k], nominal.centre_d, dd, kRayTMin, best, t, n)) {
              best = t;
              id = nominal_occ.parts[k].id;
              t_best = static_cast<float>(t);
            }
          }
        }
        out.depth[idx] = t_best;
        out.surface[idx] = id;
      }
      float acc[3] = {0, 0, 0};
      float sky_dir[3], sky_cache[3] = {-1, -1, -1};
      nominal.direction(col + 0.5f, row + 0.5f, sky_dir);
      for (int k = 0; k < n_time; ++k) {
        for (int s = 0; s < 4; ++s) {
          const std::size_t instant = blur ? static_cast<std::size_t>(4 * k + s) : 0;
          const CameraRays& cr = cams[instant];
          const float u = col + kSubX[s], v = row + kSubY[s];
          float d[3];
          cr.direction(u, v, d);
          const auto ray = detail::make_ray(cr.centre, d);
          float c[3];
          shader.shade(ray, cr.centre_d, &occ[instant], cand[instant], u, v, sky_dir, sky_cache, c);
          acc[0] += c[0];
          acc[1] += c[1];
          acc[2] += c[2];
        }
      }
      std::uint8_t* px = out.image.pixel(col, row);
      for (int c = 0; c < 3; ++c) {
        double val = std::clamp(acc[c] * inv_samples, 0.0f, 1.0f);
        if (relight) {
          val = std::clamp(lt.gain * lt.cast[static_cast<std::size_t>(c)] * val, 0.0, 1.0);
          if (lt.gamma != 1.0) val = std::pow(val, lt.gamma);
        }
        double dn = val * 255.0;
        if (nz.noise) {
          const double sigma =
              std::sqrt(options.noise_read_sigma * options.noise_read_sigma + options.noise_shot * dn);
          dn += sigma * rng.normal();
        }
        px[c] = static_cast<std::uint8_t>(std::lround(std::clamp(dn, 0.0, 255.0)));
      }
    }
  });
  return out;
}

}  // namespace geomloss::synthetic
