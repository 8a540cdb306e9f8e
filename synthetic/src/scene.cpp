#include "geomloss/synthetic/scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "geomloss/util/parallel_for.h"
#include "raycast.h"

namespace geomloss::synthetic {

Eigen::Vector3d Rect::normal() const {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = facing > 0 ? 1.0 : -1.0;
  return n;
}

Eigen::Vector3d Rect::point_at(double a, double b) const {
  Eigen::Vector3d p;
  p[axis] = offset;
  p[u_axis] = s_flip ? u1 - a : u0 + a;
  p[v_axis] = t_flip ? v1 - b : v0 + b;
  return p;
}

Rect box_face(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int face) {
  if (face < 0 || face > 5) throw std::invalid_argument("box_face: face must be 0..5");
  Rect r;
  r.axis = face / 2;
  r.facing = face % 2 ? 1 : -1;
  r.offset = face % 2 ? hi[r.axis] : lo[r.axis];
  r.u_axis = r.axis == 0 ? 1 : 0;
  r.v_axis = r.axis == 2 ? 1 : 2;
  r.u0 = lo[r.u_axis];
  r.u1 = hi[r.u_axis];
  r.v0 = lo[r.v_axis];
  r.v1 = hi[r.v_axis];
  if (r.axis == 0) {
    r.s_flip = r.facing < 0;  // seen from -x, the viewer's right is -y
    r.t_flip = true;
  } else if (r.axis == 1) {
    r.s_flip = r.facing > 0;  // seen from +y, the viewer's right is -x
    r.t_flip = true;
  } else {
    r.s_flip = false;
    r.t_flip = r.facing > 0;
  }
  if (!(r.u1 > r.u0) || !(r.v1 > r.v0)) throw std::invalid_argument("box_face: empty box");
  return r;
}

Rect wall_rect(int axis, double offset, int facing, double a0, double a1, double z0, double z1) {
  if (axis != 0 && axis != 1) throw std::invalid_argument("wall_rect: axis must be 0 (x) or 1 (y)");
  Rect r;
  r.axis = axis;
  r.facing = facing > 0 ? 1 : -1;
  r.offset = offset;
  r.u_axis = axis == 0 ? 1 : 0;
  r.v_axis = 2;
  r.u0 = a0;
  r.u1 = a1;
  r.v0 = z0;
  r.v1 = z1;
  r.s_flip = axis == 0 ? r.facing < 0 : r.facing > 0;
  r.t_flip = true;
  if (!(r.u1 > r.u0) || !(r.v1 > r.v0)) throw std::invalid_argument("wall_rect: empty rectangle");
  return r;
}

Rect floor_rect(double z, int facing, double x0, double x1, double y0, double y1) {
  Rect r;
  r.axis = 2;
  r.facing = facing > 0 ? 1 : -1;
  r.offset = z;
  r.u_axis = 0;
  r.v_axis = 1;
  r.u0 = x0;
  r.u1 = x1;
  r.v0 = y0;
  r.v1 = y1;
  r.s_flip = false;
  r.t_flip = r.facing > 0;
  if (!(r.u1 > r.u0) || !(r.v1 > r.v0)) throw std::invalid_argument("floor_rect: empty rectangle");
  return r;
}

void Texture::sample_level(int level, float s, float t, float out[3]) const {
  const Level& L = levels[static_cast<std::size_t>(level)];
  const float f = 1.0f / static_cast<float>(1 << level);
  const float x = s * f - 0.5f, y = t * f - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
  const float ax = x - fx0, ay = y - fy0;
  int x1 = x0 + 1, y1 = y0 + 1;
  x0 = std::clamp(x0, 0, L.width - 1);
  x1 = std::clamp(x1, 0, L.width - 1);
  y0 = std::clamp(y0, 0, L.height - 1);
  y1 = std::clamp(y1, 0, L.height - 1);
  const std::uint8_t* p00 = &L.rgb[(static_cast<std::size_t>(y0) * L.width + x0) * 3];
  const std::uint8_t* p10 = &L.rgb[(static_cast<std::size_t>(y0) * L.width + x1) * 3];
  const std::uint8_t* p01 = &L.rgb[(static_cast<std::size_t>(y1) * L.width + x0) * 3];
  const std::uint8_t* p11 = &L.rgb[(static_cast<std::size_t>(y1) * L.width + x1) * 3];
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  constexpr float k = 1.0f / 255.0f;
  for (int c = 0; c < 3; ++c) {
    out[c] = (w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c]) * k;
  }
}

void Texture::sample(float s, float t, float lod, float out[3]) const {
  const int top = static_cast<int>(levels.size()) - 1;
  if (!(lod > 0)) {
    sample_level(0, s, t, out);
    return;
  }
  if (lod >= static_cast<float>(top)) {
    sample_level(top, s, t, out);
    return;
  }
  const int l0 = static_cast<int>(lod);
  const float a = lod - static_cast<float>(l0);
  float c0[3], c1[3];
  sample_level(l0, s, t, c0);
  if (a < 1e-3f) {
    out[0] = c0[0];
    out[1] = c0[1];
    out[2] = c0[2];
    return;
  }
  sample_level(l0 + 1, s, t, c1);
  for (int c = 0; c < 3; ++c) out[c] = c0[c] + (c1[c] - c0[c]) * a;
}

Texture make_texture(const Canvas& canvas) {
  Texture tex;
  tex.scale_s = canvas.scale_x();
  tex.scale_t = canvas.scale_y();
  Texture::Level base;
  base.width = canvas.width();
  base.height = canvas.height();
  base.rgb.resize(canvas.data().size());
  for (std::size_t i = 0; i < base.rgb.size(); ++i) {
    const float v = canvas.data()[i];
    base.rgb[i] = static_cast<std::uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
  }
  tex.levels.push_back(std::move(base));
  while (tex.levels.back().width > 1 || tex.levels.back().height > 1) {
    const Texture::Level& a = tex.levels.back();
    Texture::Level b;
    b.width = std::max(1, (a.width + 1) / 2);
    b.height = std::max(1, (a.height + 1) / 2);
    b.rgb.resize(static_cast<std::size_t>(b.width) * b.height * 3);
    for (int j = 0; j < b.height; ++j) {
      const int ja = std::min(2 * j, a.height - 1), jb = std::min(2 * j + 1, a.height - 1);
      for (int i = 0; i < b.width; ++i) {
        const int ia = std::min(2 * i, a.width - 1), ib = std::min(2 * i + 1, a.width - 1);
        for (int c = 0; c < 3; ++c) {
          const int sum = a.rgb[(static_cast<std::size_t>(ja) * a.width + ia) * 3 + c] +
                          a.rgb[(static_cast<std::size_t>(ja) * a.width + ib) * 3 + c] +
                          a.rgb[(static_cast<std::size_t>(jb) * a.width + ia) * 3 + c] +
                          a.rgb[(static_cast<std::size_t>(jb) * a.width + ib) * 3 + c];
          b.rgb[(static_cast<std::size_t>(j) * b.width + i) * 3 + c] = static_cast<std::uint8_t>((sum + 2) / 4);
        }
      }
    }
    tex.levels.push_back(std::move(b));
  }
  return tex;
}

Eigen::Vector2d Occluder::position(double time) const {
  const double length = (b - a).norm();
  if (!(length > 0) || !(speed > 0)) return a;
  double s = std::fmod((time + phase_s) * speed, 2 * length);
  if (s < 0) s += 2 * length;
  const double f = s <= length ? s / length : 2 - s / length;
  return a + f * (b - a);
}

RayHit Scene::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max) const {
  const double od[3] = {o.x(), o.y(), o.z()}, dd[3] = {d.x(), d.y(), d.z()};
  const auto ray = detail::make_ray(od, dd);
  double t = t_max;
  RayHit hit;
  const std::int32_t id = detail::traverse(*this, surfaces_, ray, t_min, t);
  if (id != kNoSurface) {
    hit.t = t;
    hit.surface = id;
    hit.point = o + t * d;
  }
  return hit;
}

RayHit Scene::intersect_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                                    double t_max) const {
  const double od[3] = {o.x(), o.y(), o.z()}, dd[3] = {d.x(), d.y(), d.z()};
  const auto ray = detail::make_ray(od, dd);
  double t = t_max;
  RayHit hit;
  for (std::size_t i = 0; i < surfaces_.size(); ++i) {
    if (detail::rect_hit(surfaces_[i], ray, t_min, t)) hit.surface = static_cast<std::int32_t>(i);
  }
  if (hit.surface != kNoSurface) {
    hit.t = t;
    hit.point = o + t * d;
  }
  return hit;
}

int SceneBuilder::add(const Rect& rect, Painter painter, double texels_per_metre, float point_weight,
                      std::string material) {
  if (rect.axis < 0 || rect.axis > 2 || rect.u_axis == rect.axis || rect.v_axis == rect.axis ||
      rect.u_axis == rect.v_axis || !(rect.u1 > rect.u0) || !(rect.v1 > rect.v0)) {
    throw std::invalid_argument("SceneBuilder::add: malformed rectangle (material '" + material + "')");
  }
  if (!painter) throw std::invalid_argument("SceneBuilder::add: no painter (material '" + material + "')");
  Job job;
  job.surface.rect = rect;
  job.surface.point_weight = point_weight;
  job.surface.material = std::move(material);
  job.painter = std::move(painter);
  job.texels_per_metre = texels_per_metre;
  jobs_.push_back(std::move(job));
  return static_cast<int>(jobs_.size()) - 1;
}

int SceneBuilder::add_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                          const std::function<Painter(int face)>& painter_for_face, double texels_per_metre,
                          float point_weight, std::string material, unsigned face_mask) {
  int first = -1;
  for (int f = 0; f < 6; ++f) {
    if (!(face_mask & (1u << f))) continue;
    const int id = add(box_face(lo, hi, f), painter_for_face(f), texels_per_metre, point_weight, material);
    if (first < 0) first = id;
  }
  return first;
}

namespace {

struct BuildItem {
  float lo[3], hi[3], centre[3];
  std::int32_t id;
};

void build_node(std::vector<Scene::Node>& nodes, std::vector<std::int32_t>& leaf, std::vector<BuildItem>& items,
                int begin, int end, int node_index) {
  Scene::Node node;
  for (int a = 0; a < 3; ++a) {
    node.lo[a] = std::numeric_limits<float>::max();
    node.hi[a] = -std::numeric_limits<float>::max();
  }
  float clo[3], chi[3];
  for (int a = 0; a < 3; ++a) {
    clo[a] = std::numeric_limits<float>::max();
    chi[a] = -std::numeric_limits<float>::max();
  }
  for (int i = begin; i < end; ++i) {
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = std::min(node.lo[a], items[i].lo[a]);
      node.hi[a] = std::max(node.hi[a], items[i].hi[a]);
      clo[a] = std::min(clo[a], items[i].centre[a]);
      chi[a] = std::max(chi[a], items[i].centre[a]);
    }
  }
  const int count = end - begin;
  if (count <= 4) {
    node.first = static_cast<std::int32_t>(leaf.size());
    node.count = count;
    for (int i = begin; i < end; ++i) leaf.push_back(items[i].id);
    nodes[node_index] = node;
    return;
  }
  // Split by the surface area heuristic over 16 centroid bins per axis; fall back to the
  // median of the longest axis when every centroid is in one bin.
  constexpr int kBins = 16;
  int best_axis = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_bin = 0;  // the split: bins [0, best_bin) go left
  for (int a = 0; a < 3; ++a) {
    const float extent = chi[a] - clo[a];
    if (!(extent > 0)) continue;
    struct Bin {
      float lo[3], hi[3];
      int n = 0;
    } bins[kBins];
    for (auto& b : bins) {
      for (int k = 0; k < 3; ++k) {
        b.lo[k] = std::numeric_limits<float>::max();
        b.hi[k] = -std::numeric_limits<float>::max();
      }
    }
    for (int i = begin; i < end; ++i) {
      const int bi = std::min(kBins - 1, static_cast<int>((items[i].centre[a] - clo[a]) / extent * kBins));
      Bin& b = bins[bi];
      ++b.n;
      for (int k = 0; k < 3; ++k) {
        b.lo[k] = std::min(b.lo[k], items[i].lo[k]);
        b.hi[k] = std::max(b.hi[k], items[i].hi[k]);
      }
    }
    auto area = [](const float lo[3], const float hi[3]) {
      const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
      return dx * dy + dy * dz + dz * dx;
    };
    // Sweep from the right to get the right-hand areas, then from the left.
    double right_area[kBins];
    int right_n[kBins];
    float rlo[3], rhi[3];
    for (int k = 0; k < 3; ++k) {
      rlo[k] = std::numeric_limits<float>::max();
      rhi[k] = -std::numeric_limits<float>::max();
    }
    int rn = 0;
    for (int bi = kBins - 1; bi > 0; --bi) {
      rn += bins[bi].n;
      for (int k = 0; k < 3; ++k) {
        rlo[k] = std::min(rlo[k], bins[bi].lo[k]);
        rhi[k] = std::max(rhi[k], bins[bi].hi[k]);
      }
      right_area[bi] = rn > 0 ? area(rlo, rhi) : 0;
      right_n[bi] = rn;
    }
    float llo[3], lhi[3];
    for (int k = 0; k < 3; ++k) {
      llo[k] = std::numeric_limits<float>::max();
      lhi[k] = -std::numeric_limits<float>::max();
    }
    int ln = 0;
    for (int bi = 0; bi < kBins - 1; ++bi) {
      ln += bins[bi].n;
      for (int k = 0; k < 3; ++k) {
        llo[k] = std::min(llo[k], bins[bi].lo[k]);
        lhi[k] = std::max(lhi[k], bins[bi].hi[k]);
      }
      if (ln == 0 || right_n[bi + 1] == 0) continue;
      const double cost = area(llo, lhi) * ln + right_area[bi + 1] * right_n[bi + 1];
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = a;
        best_bin = bi + 1;
      }
    }
  }
  int mid = begin + count / 2;
  if (best_axis >= 0) {
    const int a = best_axis;
    const float extent = chi[a] - clo[a];
    const auto it = std::partition(items.begin() + begin, items.begin() + end, [&](const BuildItem& x) {
      return std::min(kBins - 1, static_cast<int>((x.centre[a] - clo[a]) / extent * kBins)) < best_bin;
    });
    mid = static_cast<int>(it - items.begin());
    // Keep the order inside each side independent of std::partition's implementation.
    auto by_id = [](const BuildItem& x, const BuildItem& y) { return x.id < y.id; };
    std::sort(items.begin() + begin, items.begin() + mid, by_id);
    std::sort(items.begin() + mid, items.begin() + end, by_id);
  }
  if (mid <= begin || mid >= end) {
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
    }
    mid = begin + count / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [axis](const BuildItem& x, const BuildItem& y) {
                       if (x.centre[axis] != y.centre[axis]) return x.centre[axis] < y.centre[axis];
                       return x.id < y.id;
                     });
  }
  const auto left = static_cast<std::int32_t>(nodes.size());
  nodes.emplace_back();
  nodes.emplace_back();
  node.first = left;
  node.count = 0;
  nodes[node_index] = node;
  build_node(nodes, leaf, items, begin, mid, left);
  build_node(nodes, leaf, items, mid, end, left + 1);
}

}  // namespace

Scene SceneBuilder::build(int threads) {
  Scene scene;
  const int n = static_cast<int>(jobs_.size());
  scene.surfaces_.resize(n);
  scene.textures_.resize(n);
  // Largest canvases first so that the threads finish together.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [this](int a, int b) {
    return jobs_[a].surface.rect.area() * jobs_[a].texels_per_metre * jobs_[a].texels_per_metre >
           jobs_[b].surface.rect.area() * jobs_[b].texels_per_metre * jobs_[b].texels_per_metre;
  });
  util::parallel_for(n, threads, [&](int k) {
    const int i = order[k];
    const Job& job = jobs_[i];
    Canvas canvas(job.surface.rect.width_m(), job.surface.rect.height_m(), job.texels_per_metre,
                  hash_seed({seed_, static_cast<std::uint64_t>(i)}));
    job.painter(canvas);
    scene.textures_[i] = make_texture(canvas);
    scene.surfaces_[i] = job.surface;
    scene.surfaces_[i].texture = i;
  });

  scene.packed_.resize(n);
  std::vector<BuildItem> items(n);
  constexpr float pad = 1e-4f;
  scene.bounds_min_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  scene.bounds_max_ = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const Rect& r = scene.surfaces_[i].rect;
    auto& p = scene.packed_[i];
    p.axis = r.axis;
    p.u_axis = r.u_axis;
    p.v_axis = r.v_axis;
    p.offset = static_cast<float>(r.offset);
    p.u0 = static_cast<float>(r.u0);
    p.u1 = static_cast<float>(r.u1);
    p.v0 = static_cast<float>(r.v0);
    p.v1 = static_cast<float>(r.v1);
    double lo[3], hi[3];
    lo[r.axis] = hi[r.axis] = r.offset;
    lo[r.u_axis] = r.u0;
    hi[r.u_axis] = r.u1;
    lo[r.v_axis] = r.v0;
    hi[r.v_axis] = r.v1;
    for (int a = 0; a < 3; ++a) {
      items[i].lo[a] = static_cast<float>(lo[a]) - pad * (1.0f + std::abs(static_cast<float>(lo[a])) * 1e-3f);
      items[i].hi[a] = static_cast<float>(hi[a]) + pad * (1.0f + std::abs(static_cast<float>(hi[a])) * 1e-3f);
      items[i].centre[a] = static_cast<float>(0.5 * (lo[a] + hi[a]));
      scene.bounds_min_[a] = std::min(scene.bounds_min_[a], lo[a]);
      scene.bounds_max_[a] = std::max(scene.bounds_max_[a], hi[a]);
    }
    items[i].id = i;
  }
  if (n > 0) {
    scene.nodes_.reserve(2 * n);
    scene.nodes_.emplace_back();
    build_node(scene.nodes_, scene.leaf_rects_, items, 0, n, 0);
  } else {
    scene.bounds_min_.setZero();
    scene.bounds_max_.setZero();
  }
  scene.occluders_ = occluders_;
  scene.environment_ = environment_;
  const double sn = scene.environment_.sun_direction.norm();
  if (sn > 0) scene.environment_.sun_direction /= sn;
  return scene;
}

}  // namespace geomloss::synthetic
