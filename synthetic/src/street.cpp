// The "street" preset: a square 100 m x 50 m lined with buildings (see presets.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "geomloss/synthetic/presets.h"
#include "materials.h"
#include "preset_common.h"
#include "street_textures.h"
#include "trajectory.h"

namespace geomloss::synthetic {
namespace {

using namespace materials;
using namespace street_textures;
using detail::deg;
using detail::kPi;

constexpr double kBuildingDepth = 10;

struct Path {
  Eigen::Vector2d a, b;
};

// Is the box footprint at least `clearance` from every path?
bool clear_of(const std::vector<Path>& paths, double x0, double y0, double x1, double y1, double clearance) {
  for (const Path& p : paths) {
    const int steps = static_cast<int>(std::ceil((p.b - p.a).norm() / 0.2));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d q = p.a + (p.b - p.a) * (static_cast<double>(k) / steps);
      const double dx = std::max({x0 - q.x(), 0.0, q.x() - x1}), dy = std::max({y0 - q.y(), 0.0, q.y() - y1});
      if (std::hypot(dx, dy) < clearance) return false;
    }
  }
  return true;
}

// A row of buildings whose facades lie near the plane p[axis] == nominal, facing `facing`
// (the square is on that side), along [a_min, a_max] on the other horizontal axis.
void add_row(SceneBuilder& b, Rng& rng, int axis, double nominal, int facing, double a_min, double a_max,
             double density) {
  struct Building {
    double a0, a1, face, h;
    FacadeStyle style;
  };
  std::vector<Building> row;
  double a = a_min;
  while (a < a_max - 1e-9) {
    double w = rng.uniform(7.0, 15.0);
    if (a_max - (a + w) < 5.0) w = a_max - a;
    Building bd;
    bd.a0 = a;
    bd.a1 = a + w;
    bd.face = nominal + facing * rng.uniform(0.2, 1.5);
    bd.h = rng.uniform(9.0, 21.0);
    bd.style = random_style(rng);
    row.push_back(bd);
    a += w;
  }
  const double back = nominal - facing * kBuildingDepth;
  for (const Building& bd : row) {
    const FacadeStyle st = bd.style;
    b.add(wall_rect(axis, bd.face, facing, bd.a0, bd.a1, 0, bd.h), [st](Canvas& c) { paint_facade(c, st); }, density,
          1.0f, "facade");
  }
  const int side_axis = 1 - axis;
  for (std::size_t i = 0; i + 1 < row.size(); ++i) {
    const Building& lo = row[i];      // at smaller a
    const Building& hi = row[i + 1];  // at larger a
    const double at = lo.a1;
    // Protruding building: facade nearer the square.
    const bool lo_protrudes = facing * (lo.face - hi.face) > 0;
    const Building& P = lo_protrudes ? lo : hi;
    const Building& R = lo_protrudes ? hi : lo;
    const int towards_R = lo_protrudes ? 1 : -1;
    if (std::abs(P.face - R.face) > 0.05) {
      const FacadeStyle st = P.style;
      b.add(wall_rect(side_axis, at, towards_R, std::min(P.face, R.face), std::max(P.face, R.face), 0, P.h),
            [st](Canvas& c) { paint_side(c, st, false); }, density, 0.7f, "facade side");
    }
    const bool lo_taller = lo.h > hi.h;
    const Building& T = lo_taller ? lo : hi;
    const Building& S = lo_taller ? hi : lo;
    if (T.h - S.h > 0.3) {
      const FacadeStyle st = T.style;
      const int towards_S = lo_taller ? 1 : -1;
      b.add(wall_rect(side_axis, at, towards_S, std::min(R.face, back), std::max(R.face, back), S.h, T.h),
            [st](Canvas& c) { paint_side(c, st, true); }, density, 0.7f, "gable");
    }
  }
}

// A walker filming along `path` at eye height, its speed, sway, bob and pan drawn from traj.
detail::Walk walk_along(const Path& path, Rng& traj) {
  const double speed = traj.uniform(1.2, 1.5);
  const double length = (path.b - path.a).norm();
  const double duration = length / speed;
  const Eigen::Vector2d dir = (path.b - path.a) / length, normal(-dir.y(), dir.x());
  const double heading = std::atan2(dir.y(), dir.x());
  const double eye = traj.uniform(1.55, 1.7);
  const auto lateral = detail::SmoothNoise::make(traj, 0.35, 0.05);
  const auto yaw_jitter = detail::SmoothNoise::make(traj, deg(6), 0.15);
  const auto pitch = detail::SmoothNoise::make(traj, deg(4), 0.1);
  const auto roll = detail::SmoothNoise::make(traj, deg(2), 0.2);
  const double bob_phase = traj.uniform(0, 2 * kPi);
  // The walker films as they go, panning from one side of the street to the other and back
  // (as Cambridge's videos pan across the facades), so each view direction recurs every few
  // metres along every walk. (Views held in one of four directions for seconds at a time
  // left stretches of a walk with, say, no view to the right; PoseNet's street error was
  // 13.6 m with them and 11.5 m with the pan, in one pilot each: a design choice, not a
  // comparison over seeds.) The pan reaches 55-70 deg either side of ahead, so with the 80 deg
  // lens a view to one side still holds some of the street ahead: panning 85-100 deg, views
  // of the two sides shared nothing and COLMAP split 40 spread renders into a model per side.
  const double pan_amplitude = deg(traj.uniform(55, 70)), pan_period = traj.uniform(12, 16);
  const double pan_phase = traj.uniform(0, 2 * kPi);
  auto look = [=](double t) { return pan_amplitude * std::sin(2 * kPi * t / pan_period + pan_phase); };
  auto pose_at = [=](double t) {
    const double along = std::clamp(t, 0.0, duration) * speed;
    const Eigen::Vector2d p = path.a + dir * along + normal * lateral(t);
    const double z = eye + 0.025 * std::sin(2 * kPi * 1.8 * t + bob_phase);
    const double yaw = heading + look(t) + yaw_jitter(t);
    const double pt = deg(3) + pitch(t);
    const Eigen::Vector3d forward(std::cos(pt) * std::cos(yaw), std::cos(pt) * std::sin(yaw), std::sin(pt));
    return look_along({p.x(), p.y(), z}, forward, Eigen::Vector3d::UnitZ(), roll(t));
  };
  return {pose_at, duration};
}

}  // namespace

SyntheticDataset make_street(const PresetOptions& o) {
  Rng rng(hash_seed({o.seed, 0x5747ULL}));
  SceneBuilder b(hash_seed({o.seed, 0x5748ULL}));
  const double ts = o.texel_scale > 0 ? o.texel_scale : 1.0;
  const double facade_density = 32 * ts, ground_density = 24 * ts, object_density = 64 * ts;

  // Training walks along the street in both directions on both sides, and across it; each
  // test walk runs between two training walks, one going its way and one the other (3.3 m
  // from each), as Cambridge's test sequences are other walks through the same street. The first
  // two training walks are the two either side of the first test walk (tests that take fewer
  // walks take the first ones).
  const std::vector<Path> train_paths = {{{-44, -14.3}, {44, -14.3}}, {{44, -7.7}, {-44, -7.7}},
                                         {{44, 14.3}, {-44, 14.3}},   {{-44, 7.7}, {44, 7.7}},
                                         {{-20, -16}, {-20, 16}},     {{22, 16}, {22, -16}}};
  const std::vector<Path> test_paths = {{{-44, -11}, {44, -11}}, {{44, 11}, {-44, 11}}, {{-44, 11}, {44, 11}}};
  std::vector<Path> all_paths = train_paths;
  all_paths.insert(all_paths.end(), test_paths.begin(), test_paths.end());

  // Ground and the four rows of buildings.
  b.add(floor_rect(0, 1, -kHalfX, kHalfX, -kHalfY, kHalfY), paint_ground, ground_density, 0.35f, "ground");
  add_row(b, rng, 1, kHalfY, -1, -kHalfX, kHalfX, facade_density);
  add_row(b, rng, 1, -kHalfY, 1, -kHalfX, kHalfX, facade_density);
  add_row(b, rng, 0, kHalfX, -1, -kHalfY - kBuildingDepth, kHalfY + kBuildingDepth, facade_density);
  add_row(b, rng, 0, -kHalfX, 1, -kHalfY - kBuildingDepth, kHalfY + kBuildingDepth, facade_density);

  // Boxes are placed only clear of the camera paths and of each other (touching is fine).
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> placed;
  auto box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi, std::function<Painter(int)> painter, float weight,
                 const char* name, unsigned faces = 0x2f) {
    if (!clear_of(all_paths, lo.x(), lo.y(), hi.x(), hi.y(), 1.0)) return false;
    for (const auto& q : placed) {
      const bool overlap = lo.x() < q.second.x() + 0.3 && hi.x() > q.first.x() - 0.3 && lo.y() < q.second.y() + 0.3 &&
                           hi.y() > q.first.y() - 0.3 && lo.z() < q.second.z() - 0.01 && hi.z() > q.first.z() + 0.01;
      if (overlap) return false;
    }
    placed.emplace_back(lo, hi);
    b.add_box(lo, hi, painter, object_density, weight, name, faces);
    return true;
  };

  // A colonnade on the north side.
  {
    const Colour stone = rgb(0.8f, 0.77f, 0.7f);
    for (double x = -36; x <= -12 + 1e-9; x += 4) {
      const bool poster = rng.chance(0.3);
      box({x - 0.25, 19.75, 0}, {x + 0.25, 20.25, 4.5},
          [stone, poster](int face) -> Painter {
            return [stone, poster, face](Canvas& c) { paint_pillar_face(c, stone, poster && face != 5); };
          },
          1.0f, "pillar");
    }
    box({-36.6, 19.6, 4.5}, {-11.4, 20.4, 5.2},
        [stone](int) -> Painter {
          return [stone](Canvas& c) {
            blocks(c, 0, 0, c.width_m(), c.height_m(), stone, scale(stone, 0.7f), 1.5, 0.35, 0.015, 0.5, 0.05f);
            weathering(c, 0.2f);
          };
        },
        1.0f, "beam", 0x3f);
  }
  // Lamp posts.
  for (double x = -42; x <= 42; x += 12) {
    for (double y : {-17.8, 17.8}) {
      const double xx = x + (y > 0 ? 6 : 0);
      if (xx > 45) continue;
      const bool post = box({xx - 0.08, y - 0.08, 0}, {xx + 0.08, y + 0.08, 4.8},
          [](int) -> Painter {
            return [](Canvas& c) {
              c.fill(rgb(0.12f, 0.13f, 0.14f));
              c.rect(0, c.height_m() - 0.5, c.width_m(), c.height_m() - 0.4, rgb(0.6f, 0.55f, 0.2f));
              c.rect(0, 0.8, c.width_m(), 1.6, rgb(0.85f, 0.85f, 0.85f));
              c.text(0.01, 0.9, 0.05, 2, rgb(0.1f, 0.1f, 0.1f));
              weathering(c, 0.2f);
            };
          },
          0.5f, "lamp post");
      if (!post) continue;
      box({xx - 0.25, y - 0.25, 4.8}, {xx + 0.25, y + 0.25, 5.1},
          [](int) -> Painter {
            return [](Canvas& c) {
              c.fill(rgb(0.12f, 0.13f, 0.14f));
              c.rect(0.05, 0.05, c.width_m() - 0.05, c.height_m() - 0.05, rgb(0.9f, 0.88f, 0.7f));
            };
          },
          0.2f, "lamp", 0x3f);
    }
  }
  // Advertising columns, kiosks, benches, planters, bins along both sides.
  for (int side = -1; side <= 1; side += 2) {
    for (const double xc : {-44.0, -5.0, 26.0}) {
      const double x = xc + rng.uniform(-2, 2), y = side * rng.uniform(20.5, 22);
      box({x - 0.6, y - 0.6, 0}, {x + 0.6, y + 0.6, 3.2},
          [](int face) -> Painter {
            return [face](Canvas& c) {
              if (face == 5) {
                c.fill(rgb(0.15f, 0.25f, 0.18f));
              } else {
                paint_posters_all_over(c);
              }
            };
          },
          1.0f, "advertising column");
    }
    for (int k = 0; k < 2; ++k) {
      const double x = (side < 0 ? -25 : 8) + 30 * k + rng.uniform(-3, 3), y = side * rng.uniform(19.5, 21);
      const Colour col = random_paint_colour(rng);
      const int serving_face = side < 0 ? 3 : 2;  // facing the street
      box({x - 1.3, y - 0.9, 0}, {x + 1.3, y + 0.9, 2.7},
          [col, serving_face](int face) -> Painter {
            return [col, serving_face, face](Canvas& c) { paint_kiosk_face(c, col, face == serving_face, face); };
          },
          1.0f, "kiosk");
    }
    for (double x = -46; x < 46; x += rng.uniform(5, 9)) {
      const double y = side * rng.uniform(17.2, 19.0);
      const int kind = rng.below(3);
      if (kind == 0) {
        box({x - 0.9, y - 0.25, 0}, {x + 0.9, y + 0.25, 0.45},
            [](int face) -> Painter { return [face](Canvas& c) { paint_bench_face(c, face); }; }, 1.0f, "bench");
      } else if (kind == 1) {
        box({x - 0.6, y - 0.6, 0}, {x + 0.6, y + 0.6, 0.75},
            [](int face) -> Painter { return [face](Canvas& c) { paint_planter_face(c, face); }; }, 1.0f,
            "planter");
      } else {
        box({x - 0.25, y - 0.25, 0}, {x + 0.25, y + 0.25, 1.0},
            [](int face) -> Painter { return [face](Canvas& c) { paint_bin_face(c, face); }; }, 1.0f, "bin");
      }
    }
  }
  // Parked vans and cars along the road.
  for (int side = -1; side <= 1; side += 2) {
    for (double x = -47 + rng.uniform(0, 4); x < 45; x += rng.uniform(7, 14)) {
      const double len = rng.chance(0.5) ? 5.0 : 4.2;
      if (std::abs(x + 0.5 * len) < 9 || (x + len > -24 && x < -16) || (x + len > 18 && x < 26)) continue;
      const double hgt = len > 4.5 ? 2.2 : 1.5;
      const double y0 = side < 0 ? -3.7 : 1.8, y1 = y0 + 1.9;
      const Colour body = rng.chance(0.4) ? rgb(0.92f, 0.92f, 0.9f) : random_paint_colour(rng);
      box({x, y0, 0.15}, {x + len, y1, 0.15 + hgt},
          [body, len](int face) -> Painter {
            return [body, face, len](Canvas& c) { paint_vehicle_face(c, body, face, len); };
          },
          1.0f, "vehicle", 0x3f);
    }
  }
  // The fountain and its monument in the middle of the road.
  box({-4.0, -2.4, 0}, {4.0, 2.4, 0.6},
      [](int face) -> Painter { return [face](Canvas& c) { paint_fountain_face(c, face); }; }, 1.0f, "fountain");
  box({-0.6, -0.6, 0.6}, {0.6, 0.6, 5.5},
      [](int face) -> Painter { return [face](Canvas& c) { paint_monument_face(c, face); }; }, 1.0f, "monument");

  // Pedestrians.
  for (int k = 0; k < 16; ++k) {
    Occluder p;
    const double lanes[] = {-15.8, -12.5, -9.5, -5.2, 5.2, 9.5, 12.5, 15.8, 16.4};  // between the walks
    if (k < 11) {
      const double y = lanes[rng.below(9)];
      const double x0 = rng.uniform(-45, 20);
      p.a = {x0, y};
      p.b = {std::min(45.0, x0 + rng.uniform(15, 50)), y};
    } else {
      const double x = rng.uniform(-40, 40);
      p.a = {x, -16.5};
      p.b = {x, 16.5};
    }
    p.speed = rng.uniform(1.0, 1.6);
    p.phase_s = rng.uniform(0, 100);
    const double h = rng.uniform(1.6, 1.9);
    const Colour skin = rng.chance(0.5) ? rgb(0.85f, 0.65f, 0.5f) : rgb(0.45f, 0.3f, 0.2f);
    const Colour top = rng.chance(0.5) ? random_paint_colour(rng) : random_plaster_colour(rng);
    const Colour legs = rng.chance(0.6) ? rgb(0.12f, 0.15f, 0.25f) : rgb(0.2f, 0.2f, 0.2f);
    OccluderPart part;
    part.shape = OccluderPart::Shape::kCylinder;
    part.radius = 0.15;
    part.z0 = 0;
    part.z1 = 0.47 * h;
    part.colour = legs;
    p.parts.push_back(part);
    part.radius = 0.22;
    part.z0 = 0.47 * h;
    part.z1 = 0.83 * h;
    part.colour = top;
    p.parts.push_back(part);
    part.radius = 0.1;
    part.z0 = 0.86 * h;
    part.z1 = h;
    part.colour = skin;
    p.parts.push_back(part);
    part.radius = 0.05;
    part.z0 = 0.83 * h;
    part.z1 = 0.86 * h;
    p.parts.push_back(part);
    if (rng.chance(0.4)) {  // a bag
      OccluderPart bag;
      bag.shape = OccluderPart::Shape::kBox;
      bag.dx = 0.3;
      bag.hx = 0.08;
      bag.hy = 0.18;
      bag.z0 = 0.35 * h;
      bag.z1 = 0.55 * h;
      bag.colour = random_paint_colour(rng);
      p.parts.push_back(bag);
    }
    b.add_occluder(p);
  }

  Environment& env = b.environment();
  env.sun_direction = {0.35, -0.55, 0.75};
  env.ambient = 0.58f;
  env.diffuse = 0.42f;
  env.sky_light = 0.08f;
  env.sky = true;
  env.fog_distance = 350;

  detail::PresetRecipe recipe;
  recipe.name = "street";
  recipe.threshold_m = 5;
  recipe.threshold_deg = 10;
  // A wide phone lens (80 deg across, about 21 mm equivalent): with 60 deg COLMAP's largest
  // model held 16 of 40 renders spread over the walks (seed 1), with 80 deg and the pan below
  // 39-40 on seeds 1-3 (synthetic/README.md, "The street through COLMAP").
  recipe.camera = Camera::with_hfov(160, 120, 80);
  recipe.default_points = 30000;
  recipe.feature_size_m = 0.05;
  recipe.train_walks = static_cast<int>(train_paths.size());
  recipe.test_walks = static_cast<int>(test_paths.size());
  recipe.trajectory_salt = 0x7ea1ULL;
  recipe.exposure_s = 0.02;
  return detail::finish_preset(b, recipe, o, [&](bool test, int k, Rng& traj) {
    return walk_along(test ? test_paths[static_cast<std::size_t>(k)] : train_paths[static_cast<std::size_t>(k)], traj);
  });
}

}  // namespace geomloss::synthetic
