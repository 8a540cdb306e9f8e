#include "geomloss/synthetic/visibility.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "geomloss/util/parallel_for.h"
#include "raycast.h"

namespace geomloss::synthetic {
namespace {

struct Candidate {
  float score;
  std::int32_t i, j;
};

// Harris corners (local maxima) of one texture level.
std::vector<Candidate> harris_candidates(const Texture::Level& L, int radius, float threshold) {
  const int w = L.width, h = L.height;
  std::vector<Candidate> out;
  if (w < 7 || h < 7) return out;
  std::vector<float> lum(static_cast<std::size_t>(w) * h);
  for (std::size_t k = 0; k < lum.size(); ++k) {
    lum[k] = (0.299f * L.rgb[3 * k] + 0.587f * L.rgb[3 * k + 1] + 0.114f * L.rgb[3 * k + 2]) * (1.0f / 255.0f);
  }
  auto at = [&](int i, int j) { return lum[static_cast<std::size_t>(j) * w + i]; };
  std::vector<float> xx(lum.size(), 0), yy(lum.size(), 0), xy(lum.size(), 0);
  for (int j = 1; j < h - 1; ++j) {
    for (int i = 1; i < w - 1; ++i) {
      const float gx = (at(i + 1, j - 1) + 2 * at(i + 1, j) + at(i + 1, j + 1) - at(i - 1, j - 1) -
                        2 * at(i - 1, j) - at(i - 1, j + 1)) * 0.125f;
      const float gy = (at(i - 1, j + 1) + 2 * at(i, j + 1) + at(i + 1, j + 1) - at(i - 1, j - 1) -
                        2 * at(i, j - 1) - at(i + 1, j - 1)) * 0.125f;
      const std::size_t k = static_cast<std::size_t>(j) * w + i;
      xx[k] = gx * gx;
      yy[k] = gy * gy;
      xy[k] = gx * gy;
    }
  }
  // Separable binomial window [1 4 6 4 1] / 16.
  auto smooth = [&](std::vector<float>& a) {
    std::vector<float> tmp(a.size(), 0);
    for (int j = 0; j < h; ++j) {
      for (int i = 2; i < w - 2; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * w + i;
        tmp[k] = (a[k - 2] + 4 * a[k - 1] + 6 * a[k] + 4 * a[k + 1] + a[k + 2]) * (1.0f / 16.0f);
      }
    }
    for (int j = 2; j < h - 2; ++j) {
      for (int i = 0; i < w; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * w + i;
        const std::size_t s = static_cast<std::size_t>(w);
        a[k] = (tmp[k - 2 * s] + 4 * tmp[k - s] + 6 * tmp[k] + 4 * tmp[k + s] + tmp[k + 2 * s]) * (1.0f / 16.0f);
      }
    }
  };
  smooth(xx);
  smooth(yy);
  smooth(xy);
  std::vector<float> R(lum.size(), 0);
  for (std::size_t k = 0; k < R.size(); ++k) {
    const float tr = xx[k] + yy[k];
    R[k] = xx[k] * yy[k] - xy[k] * xy[k] - 0.04f * tr * tr;
  }
  const int b = std::max(3, radius);
  for (int j = b; j < h - b; ++j) {
    for (int i = b; i < w - b; ++i) {
      const float r = R[static_cast<std::size_t>(j) * w + i];
      if (!(r > threshold)) continue;
      bool is_max = true;
      for (int dj = -radius; dj <= radius && is_max; ++dj) {
        for (int di = -radius; di <= radius; ++di) {
          if (di == 0 && dj == 0) continue;
          const float q = R[static_cast<std::size_t>(j + dj) * w + (i + di)];
          // Ties go to the earlier texel in raster order.
          if (q > r || (q == r && (dj < 0 || (dj == 0 && di < 0)))) {
            is_max = false;
            break;
          }
        }
      }
      if (is_max) out.push_back({r, i, j});
    }
  }
  return out;
}

}  // namespace

std::vector<ScenePoint> sample_scene_points(const Scene& scene, const PointSamplingOptions& options) {
  const auto& surfaces = scene.surfaces();
  const int n = static_cast<int>(surfaces.size());
  std::vector<std::vector<Candidate>> cands(n);
  std::vector<int> level_of(n, 0);
  util::parallel_for(n, options.threads, [&](int s) {
    const Surface& surf = surfaces[static_cast<std::size_t>(s)];
    if (!(surf.point_weight > 0)) return;
    const Texture& tex = scene.textures()[static_cast<std::size_t>(surf.texture)];
    const int top = static_cast<int>(tex.levels.size()) - 1;
    const int level = std::clamp(static_cast<int>(std::lround(std::log2(options.feature_size_m * tex.scale_s))), 0, top);
    level_of[s] = level;
    auto c = harris_candidates(tex.levels[static_cast<std::size_t>(level)], options.suppression_radius,
                               static_cast<float>(options.min_response));
    // Keep only candidates away from the edges.
    const double f = static_cast<double>(1 << level);
    const double m = options.edge_margin_m;
    c.erase(std::remove_if(c.begin(), c.end(),
                           [&](const Candidate& k) {
                             const double a = (k.i + 0.5) * f / tex.scale_s, b = (k.j + 0.5) * f / tex.scale_t;
                             return a < m || b < m || a > surf.rect.width_m() - m || b > surf.rect.height_m() - m;
                           }),
            c.end());
    std::sort(c.begin(), c.end(), [](const Candidate& x, const Candidate& y) {
      if (x.score != y.score) return x.score > y.score;
      if (x.j != y.j) return x.j < y.j;
      return x.i < y.i;
    });
    cands[static_cast<std::size_t>(s)] = std::move(c);
  });

  // Quotas proportional to area * weight, then the shortfall handed to surfaces with spare corners.
  std::vector<double> share(n, 0);
  double total = 0;
  for (int s = 0; s < n; ++s) {
    const Surface& surf = surfaces[static_cast<std::size_t>(s)];
    share[s] = surf.point_weight > 0 ? surf.rect.area() * surf.point_weight : 0;
    total += share[s];
  }
  std::vector<std::size_t> take(n, 0);
  if (total > 0 && options.count > 0) {
    long long shortfall = 0;
    for (int s = 0; s < n; ++s) {
      const auto q = static_cast<long long>(std::llround(options.count * share[s] / total));
      const auto have = static_cast<long long>(cands[s].size());
      take[s] = static_cast<std::size_t>(std::min(q, have));
      shortfall += q - static_cast<long long>(take[s]);
    }
    for (int pass = 0; pass < 4 && shortfall > 0; ++pass) {
      double spare_total = 0;
      for (int s = 0; s < n; ++s) spare_total += static_cast<double>(cands[s].size() - take[s]) * (share[s] > 0);
      if (!(spare_total > 0)) break;
      long long given = 0;
      for (int s = 0; s < n; ++s) {
        if (!(share[s] > 0)) continue;
        const auto spare = static_cast<double>(cands[s].size() - take[s]);
        const auto extra = static_cast<std::size_t>(std::min(spare, std::ceil(shortfall * spare / spare_total)));
        take[s] += extra;
        given += static_cast<long long>(extra);
      }
      shortfall -= given;
    }
  }

  std::vector<ScenePoint> points;
  for (int s = 0; s < n; ++s) {
    if (take[s] == 0) continue;
    auto chosen = std::vector<Candidate>(cands[s].begin(), cands[s].begin() + static_cast<std::ptrdiff_t>(take[s]));
    std::sort(chosen.begin(), chosen.end(), [](const Candidate& x, const Candidate& y) {
      if (x.j != y.j) return x.j < y.j;
      return x.i < y.i;
    });
    const Surface& surf = surfaces[static_cast<std::size_t>(s)];
    const Texture& tex = scene.textures()[static_cast<std::size_t>(surf.texture)];
    const double f = static_cast<double>(1 << level_of[s]);
    for (const Candidate& c : chosen) {
      const double s0 = (c.i + 0.5) * f, t0 = (c.j + 0.5) * f;
      ScenePoint p;
      p.position = surf.rect.point_at(s0 / tex.scale_s, t0 / tex.scale_t);
      p.surface = s;
      float col[3];
      tex.sample_level(0, static_cast<float>(s0), static_cast<float>(t0), col);
      for (int k = 0; k < 3; ++k) {
        p.colour[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::lround(std::clamp(col[k], 0.0f, 1.0f) * 255));
      }
      p.score = c.score;
      points.push_back(p);
    }
  }
  return points;
}

std::vector<PointStatus> classify_points(const Scene& scene, const std::vector<ScenePoint>& points,
                                         const Camera& camera, const Frame& frame, const Render& render,
                                         const VisibilityOptions& options) {
  if (render.width != camera.width || render.height != camera.height ||
      render.depth.size() != static_cast<std::size_t>(camera.width) * camera.height) {
    throw std::invalid_argument("classify_points: the render is " + std::to_string(render.width) + " x " +
                                std::to_string(render.height) + " but the camera is " +
                                std::to_string(camera.width) + " x " + std::to_string(camera.height));
  }
  const auto R = frame.pose.rotation();
  const Eigen::Vector3d& c = frame.pose.centre;
  const double od[3] = {c.x(), c.y(), c.z()};
  const auto parts = render.nuisances.occluders ? place_occluders(scene, frame.time) : std::vector<PlacedOccluderPart>{};
  std::vector<PointStatus> status(points.size(), PointStatus::kVisible);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d d = points[k].position - c;
    const double z = R[6] * d.x() + R[7] * d.y() + R[8] * d.z();
    if (!(z > options.min_depth)) {
      status[k] = PointStatus::kBehindCamera;
      continue;
    }
    const double x = R[0] * d.x() + R[1] * d.y() + R[2] * d.z();
    const double y = R[3] * d.x() + R[4] * d.y() + R[5] * d.z();
    const double u = camera.fx * x / z + camera.cx, v = camera.fy * y / z + camera.cy;
    if (!(u >= 0 && u < camera.width && v >= 0 && v < camera.height)) {
      status[k] = PointStatus::kOutsideImage;
      continue;
    }
    // Exact segment test: anything strictly between the camera and the point (0.1 mm slack).
    const double dd[3] = {d.x(), d.y(), d.z()};
    const auto ray = detail::make_ray(od, dd);
    const double t_end = 1.0 - 1e-4 / d.norm();
    double t_best = t_end;
    if (detail::traverse(scene, scene.surfaces(), ray, 1e-9, t_best, points[k].surface, true) != kNoSurface) {
      status[k] = PointStatus::kOccluded;
      continue;
    }
    if (!parts.empty() &&
        intersect_occluders(parts, c, d, 1e-9, t_end) != std::numeric_limits<double>::infinity()) {
      status[k] = PointStatus::kHiddenByOccluder;
      continue;
    }
    const int col = std::min(camera.width - 1, static_cast<int>(std::floor(u)));
    const int row = std::min(camera.height - 1, static_cast<int>(std::floor(v)));
    const double buffer = render.depth_at(col, row);
    if (render.surface_at(col, row) >= kOccluderIdBase ||
        !(std::abs(buffer - z) <= options.depth_tolerance_abs + options.depth_tolerance_rel * z)) {
      status[k] = PointStatus::kDepthMismatch;
      continue;
    }
  }
  return status;
}

std::vector<Observation> visible_points(const Scene& scene, const std::vector<ScenePoint>& points,
                                        const Camera& camera, const Frame& frame, const Render& render,
                                        const VisibilityOptions& options) {
  const auto status = classify_points(scene, points, camera, frame, render, options);
  const auto R = frame.pose.rotation();
  std::vector<Observation> out;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (status[k] != PointStatus::kVisible) continue;
    const Eigen::Vector3d d = points[k].position - frame.pose.centre;
    const double x = R[0] * d.x() + R[1] * d.y() + R[2] * d.z();
    const double y = R[3] * d.x() + R[4] * d.y() + R[5] * d.z();
    const double z = R[6] * d.x() + R[7] * d.y() + R[8] * d.z();
    Observation o;
    o.point = static_cast<std::uint32_t>(k);
    o.u = camera.fx * x / z + camera.cx;
    o.v = camera.fy * y / z + camera.cy;
    o.depth = z;
    out.push_back(o);
  }
  return out;
}

}  // namespace geomloss::synthetic
