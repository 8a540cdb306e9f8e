// The "room" preset: an office 4 m x 3 m x 2.5 m (see presets.h).
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "geomloss/synthetic/presets.h"
#include "materials.h"
#include "preset_common.h"
#include "room_textures.h"
#include "trajectory.h"

namespace geomloss::synthetic {
namespace {

using namespace materials;
using namespace room_textures;
using detail::deg;
using detail::kPi;

constexpr double kRoomX = 4.0, kRoomY = 3.0, kRoomZ = 2.5;

// Each sequence walks a loop around the middle of the room twice (7-Scenes' sequences are
// sweeps of one space from around it), the camera in hand panning from ahead along the loop
// to turned in towards the furniture and out towards the walls. Loops differ in size, height
// and direction: each training size and height is walked both ways round, so every view
// direction recurs at every place; a test loop lies between training loops (about 0.2 m from
// the nearest in size and height) and goes both ways round too.
struct Loop {
  double scale, height;
  int direction;  // +1 counter-clockwise seen from above
};

// About two laps of `loop`, the camera in hand: its sway, shake and pan drawn from traj.
detail::Walk walk_loop(const Loop& loop, Rng& traj) {
  const double duration = 80.0;
  const auto nr = detail::SmoothNoise::make(traj, 0.04, 0.05), nz = detail::SmoothNoise::make(traj, 0.04, 0.04);
  const auto npitch = detail::SmoothNoise::make(traj, deg(8), 0.05);
  const auto nroll = detail::SmoothNoise::make(traj, deg(3), 0.08);
  const auto nyaw = detail::SmoothNoise::make(traj, deg(10), 0.08);
  const auto shake_yaw = detail::SmoothNoise::make(traj, deg(0.8), 1.8);
  const auto shake_pitch = detail::SmoothNoise::make(traj, deg(0.8), 2.1);
  const auto shake_pos = detail::SmoothNoise::make(traj, 0.004, 1.5);
  const double phase0 = traj.uniform(0, 2 * kPi);
  const double laps = traj.uniform(1.8, 2.2);  // about two laps per sequence
  const double pan_amplitude = deg(traj.uniform(50, 65)), pan_period = traj.uniform(7, 10);
  const double pan_phase = traj.uniform(0, 2 * kPi);
  auto look = [=](double t) { return pan_amplitude * std::sin(2 * kPi * t / pan_period + pan_phase); };
  auto pose_at = [=](double t) {
    const double a = phase0 + loop.direction * 2 * kPi * laps * t / duration;
    const double rx = 1.05 * loop.scale * (1 + nr(t)), ry = 0.65 * loop.scale * (1 + nr(t + 5.0));
    const Eigen::Vector3d c(2.0 + rx * std::cos(a) + shake_pos(t), 1.25 + ry * std::sin(a) + shake_pos(t + 3.0),
                            loop.height + nz(t));
    // Ahead along the loop: the tangent of the ellipse in the direction of travel.
    const double ahead = std::atan2(loop.direction * ry * std::cos(a), -loop.direction * rx * std::sin(a));
    const double yaw = ahead + look(t) + nyaw(t) + shake_yaw(t);
    const double pitch = deg(-18) + npitch(t) + shake_pitch(t);
    const Eigen::Vector3d forward(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    return look_along(c, forward, Eigen::Vector3d::UnitZ(), nroll(t));
  };
  return {pose_at, duration};
}

}  // namespace

SyntheticDataset make_room(const PresetOptions& o) {
  Rng rng(hash_seed({o.seed, 0x2001ULL}));
  SceneBuilder b(hash_seed({o.seed, 0x2002ULL}));
  const double ts = o.texel_scale > 0 ? o.texel_scale : 1.0;
  const double wall_d = 128 * ts, furn_d = 200 * ts;

  WallPaper wp;
  wp.base = rng.chance(0.5) ? rgb(0.86f, 0.83f, 0.74f) : rgb(0.78f, 0.82f, 0.8f);
  wp.stripe = scale(wp.base, 0.93f);
  wp.dot = scale(wp.base, 0.75f);
  wp.stripe_w = 0.09;

  b.add(floor_rect(0, 1, 0, kRoomX, 0, kRoomY), paint_floor, wall_d, 0.6f, "floor");
  b.add(floor_rect(kRoomZ, -1, 0, kRoomX, 0, kRoomY), paint_ceiling, 80 * ts, 0.3f, "ceiling");
  b.add(wall_rect(1, 0, 1, 0, kRoomX, 0, kRoomZ), [wp](Canvas& c) { paint_window_wall(c, wp); }, wall_d, 1.0f, "wall");
  b.add(wall_rect(1, kRoomY, -1, 0, kRoomX, 0, kRoomZ), [wp](Canvas& c) { paint_board_wall(c, wp); }, wall_d, 1.0f,
        "wall");
  b.add(wall_rect(0, 0, 1, 0, kRoomY, 0, kRoomZ), [wp](Canvas& c) { paint_door_wall(c, wp); }, wall_d, 1.0f, "wall");
  b.add(wall_rect(0, kRoomX, -1, 0, kRoomY, 0, kRoomZ), [wp](Canvas& c) { paint_board_wall_east(c, wp); }, wall_d,
        1.0f, "wall");

  auto box = [&](Eigen::Vector3d lo, Eigen::Vector3d hi, std::function<Painter(int)> painter, const char* name,
                 unsigned faces = 0x2f, float weight = 1.0f) { b.add_box(lo, hi, painter, furn_d, weight, name, faces); };
  const Colour desk_wood = rgb(0.75f, 0.6f, 0.42f), dark_wood = rgb(0.45f, 0.3f, 0.18f);
  const Colour metal = rgb(0.55f, 0.56f, 0.58f);
  auto plain = [](Colour col) {
    return [col](int) -> Painter {
      return [col](Canvas& c) {
        c.fill(col);
        c.noise_all(0.2, 0.06f, 3, static_cast<std::uint32_t>(c.rng().next()));
      };
    };
  };
  auto woody = [](Colour col) {
    return [col](int) -> Painter { return [col](Canvas& c) { paint_wood_face(c, col); }; };
  };

  // Desk with legs, modesty panel and drawer unit.
  box({1.2, 2.3, 0.72}, {2.6, 2.98, 0.76},
      [desk_wood](int face) -> Painter {
        if (face == 5) return paint_desk_top;
        return [desk_wood](Canvas& c) { c.fill(scale(desk_wood, 0.7f)); };
      },
      "desk", 0x3f);
  for (double x : {1.22, 2.53}) {
    for (double y : {2.32, 2.91}) box({x, y, 0}, {x + 0.05, y + 0.05, 0.72}, plain(metal), "desk leg", 0x0f, 0.3f);
  }
  box({1.3, 2.9, 0.3}, {2.05, 2.93, 0.72}, woody(desk_wood), "desk panel", 0x0f);
  box({2.1, 2.35, 0}, {2.5, 2.88, 0.7},
      [desk_wood](int face) -> Painter {
        if (face == 2) return [desk_wood](Canvas& c) { paint_drawers(c, 1, 3, scale(desk_wood, 0.9f)); };
        return [desk_wood](Canvas& c) { paint_wood_face(c, desk_wood); };
      },
      "drawer unit", 0x0f);
  // Monitor, stand, keyboard, mug, books.
  box({1.65, 2.72, 0.86}, {2.15, 2.76, 1.18},
      [](int face) -> Painter {
        if (face == 2) return paint_screen;
        return [](Canvas& c) { c.fill(rgb(0.06f, 0.06f, 0.07f)); };
      },
      "monitor", 0x2f);
  box({1.87, 2.76, 0.775}, {1.93, 2.8, 0.86}, plain(rgb(0.1f, 0.1f, 0.11f)), "monitor stand", 0x0f, 0.2f);
  box({1.8, 2.68, 0.76}, {2.0, 2.85, 0.775}, plain(rgb(0.1f, 0.1f, 0.11f)), "monitor base", 0x2f, 0.2f);
  box({1.7, 2.42, 0.76}, {2.1, 2.57, 0.785},
      [](int face) -> Painter {
        if (face == 5) return paint_keyboard_top;
        return [](Canvas& c) { c.fill(rgb(0.15f, 0.15f, 0.17f)); };
      },
      "keyboard");
  box({2.3, 2.45, 0.76}, {2.38, 2.53, 0.86},
      [](int) -> Painter {
        return [](Canvas& c) {
          c.fill(rgb(0.95f, 0.95f, 0.93f));
          c.circle(0.5 * c.width_m(), 0.4 * c.height_m(), 0.02, rgb(0.7f, 0.1f, 0.1f));
          c.rect(0, 0, c.width_m(), 0.01, rgb(0.3f, 0.2f, 0.15f));
        };
      },
      "mug");
  box({1.3, 2.5, 0.76}, {1.55, 2.85, 0.84},
      [](int face) -> Painter {
        return [face](Canvas& c) {
          if (face == 5) {
            c.poster(0, 0, c.width_m(), c.height_m());
            return;
          }
          const double H = c.height_m();
          Rng& r = c.rng();
          for (double y = 0; y < H; y += 0.02) c.rect(0, y, c.width_m(), y + 0.02, random_paint_colour(r));
          c.noise_all(0.05, 0.1f, 2, static_cast<std::uint32_t>(r.next()));
        };
      },
      "books");
  // Bookshelf against the west wall.
  box({0.0, 0.6, 0}, {0.35, 1.8, 1.9},
      [dark_wood](int face) -> Painter {
        if (face == 1) return paint_bookshelf_front;
        return [dark_wood](Canvas& c) { paint_wood_face(c, dark_wood); };
      },
      "bookshelf", 0x2e);
  // Cabinet against the east wall, with a plant and binders on top.
  box({3.5, 1.0, 0}, {3.98, 2.0, 0.9},
      [](int face) -> Painter {
        if (face == 0) return [](Canvas& c) { paint_drawers(c, 2, 3, rgb(0.85f, 0.85f, 0.83f)); };
        return [](Canvas& c) {
          c.fill(rgb(0.85f, 0.85f, 0.83f));
          c.noise_all(0.3, 0.04f, 3, static_cast<std::uint32_t>(c.rng().next()));
        };
      },
      "cabinet", 0x2d);
  auto pot = [](int face) -> Painter {
    return [face](Canvas& c) {
      c.fill(face == 5 ? rgb(0.3f, 0.2f, 0.12f) : rgb(0.72f, 0.38f, 0.22f));
      c.rect(0, 0, c.width_m(), 0.03, rgb(0.6f, 0.3f, 0.18f));
      c.noise_all(0.05, 0.08f, 2, static_cast<std::uint32_t>(c.rng().next()));
    };
  };
  auto bush = [](int) -> Painter {
    return [](Canvas& c) {
      c.fill(rgb(0.1f, 0.2f, 0.07f));
      foliage(c, 0, 0, c.width_m(), c.height_m(), 0.03);
    };
  };
  box({3.62, 1.15, 0.9}, {3.86, 1.39, 1.12}, pot, "pot");
  box({3.6, 1.13, 1.12}, {3.88, 1.41, 1.42}, bush, "plant");
  box({3.6, 1.6, 0.9}, {3.9, 1.9, 1.2},
      [](int face) -> Painter {
        if (face == 0) return paint_binders;
        return [](Canvas& c) { c.fill(rgb(0.2f, 0.2f, 0.2f)); };
      },
      "binders");
  box({0.5, 0.1, 0}, {0.8, 0.4, 0.35}, pot, "pot");
  box({0.45, 0.05, 0.35}, {0.85, 0.45, 0.95}, bush, "plant");
  // Cardboard boxes.
  auto cardboard = [](int face) -> Painter { return [face](Canvas& c) { paint_cardboard(c, face); }; };
  box({3.15, 0.1, 0}, {3.75, 0.6, 0.45}, cardboard, "box");
  box({3.25, 0.15, 0.45}, {3.65, 0.5, 0.75}, cardboard, "box");
  box({2.8, 2.45, 0}, {3.3, 2.95, 0.38}, cardboard, "box");
  // Chair.
  const Colour fabric = rgb(0.15f, 0.22f, 0.4f);
  auto fabric_p = [fabric](int) -> Painter { return [fabric](Canvas& c) { paint_fabric(c, fabric); }; };
  box({1.65, 1.85, 0.42}, {2.15, 2.3, 0.48}, fabric_p, "chair seat", 0x3f);
  box({1.65, 1.85, 0.48}, {2.15, 1.9, 0.95}, fabric_p, "chair back");
  for (double x : {1.67, 2.1}) {
    for (double y : {1.87, 2.25}) box({x, y, 0}, {x + 0.03, y + 0.03, 0.42}, plain(metal), "chair leg", 0x0f, 0.2f);
  }
  // Radiator under the window and a waste bin under the desk.
  box({1.3, 0.0, 0.12}, {2.7, 0.07, 0.72},
      [](int face) -> Painter {
        if (face == 3) return paint_radiator_front;
        return [](Canvas& c) { c.fill(rgb(0.9f, 0.9f, 0.88f)); };
      },
      "radiator", 0x2b);
  box({1.35, 2.55, 0}, {1.6, 2.8, 0.32}, plain(rgb(0.25f, 0.25f, 0.28f)), "bin", 0x0f);
  // A wall shelf on the window wall with a few things on it.
  box({3.0, 0.0, 1.6}, {3.9, 0.24, 1.63}, woody(dark_wood), "wall shelf", 0x3b);
  auto spines = [](int face) -> Painter {
    return [face](Canvas& c) {
      if (face == 5) {
        c.fill(rgb(0.9f, 0.88f, 0.8f));
        return;
      }
      const double W = c.width_m(), H = c.height_m();
      paint_books(c, 0, 0, W, H);
      (void)H;
    };
  };
  box({3.05, 0.02, 1.63}, {3.4, 0.2, 1.85}, spines, "books");
  box({3.5, 0.03, 1.63}, {3.68, 0.2, 1.78},
      [](int) -> Painter { return [](Canvas& c) { c.poster(0, 0, c.width_m(), c.height_m()); }; }, "carton");
  box({3.75, 0.05, 1.63}, {3.85, 0.15, 1.73}, plain(rgb(0.2f, 0.4f, 0.6f)), "tin");

  // Moving occluders: a person pacing by the door, and a robot vacuum crossing the rug.
  {
    Occluder p;
    p.a = {0.45, 2.45};
    p.b = {0.95, 2.2};
    p.speed = 0.3;
    p.phase_s = 0;
    const double h = 1.75;
    OccluderPart part;
    part.radius = 0.14;
    part.z0 = 0;
    part.z1 = 0.47 * h;
    part.colour = rgb(0.15f, 0.15f, 0.2f);
    p.parts.push_back(part);
    part.radius = 0.21;
    part.z0 = 0.47 * h;
    part.z1 = 0.83 * h;
    part.colour = rgb(0.45f, 0.5f, 0.35f);
    p.parts.push_back(part);
    part.radius = 0.1;
    part.z0 = 0.86 * h;
    part.z1 = h;
    part.colour = rgb(0.8f, 0.62f, 0.5f);
    p.parts.push_back(part);
    part.radius = 0.05;
    part.z0 = 0.83 * h;
    part.z1 = 0.86 * h;
    p.parts.push_back(part);
    b.add_occluder(p);
    Occluder robot;
    robot.a = {1.2, 1.1};
    robot.b = {2.9, 1.5};
    robot.speed = 0.25;
    OccluderPart body;
    body.radius = 0.17;
    body.z0 = 0;
    body.z1 = 0.08;
    body.colour = rgb(0.12f, 0.12f, 0.13f);
    robot.parts.push_back(body);
    body.radius = 0.045;
    body.z0 = 0.08;
    body.z1 = 0.1;
    body.colour = rgb(0.85f, 0.85f, 0.85f);
    robot.parts.push_back(body);
    b.add_occluder(robot);
  }

  Environment& env = b.environment();
  env.sun_direction = {0.2, -0.6, 0.75};  // light from the window side and the ceiling
  env.ambient = 0.68f;
  env.diffuse = 0.32f;
  env.sky_light = 0.05f;
  env.sky = false;
  env.background = rgb(0.05f, 0.05f, 0.05f);
  env.fog_distance = 0;

  const std::vector<Loop> train_loops = {{0.8, 1.25, 1}, {1.2, 1.25, -1}, {0.8, 1.6, -1}, {1.2, 1.6, 1},
                                         {0.8, 1.25, -1}, {1.2, 1.25, 1}, {0.8, 1.6, 1}, {1.2, 1.6, -1}};
  const std::vector<Loop> test_loops = {{1.0, 1.42, 1}, {1.0, 1.42, -1}};
  detail::PresetRecipe recipe;
  recipe.name = "room";
  recipe.threshold_m = 0.5;
  recipe.threshold_deg = 10;
  recipe.camera = Camera::with_hfov(160, 120, 60);
  recipe.default_points = 5000;
  recipe.feature_size_m = 0.012;
  recipe.train_walks = static_cast<int>(train_loops.size());
  recipe.test_walks = static_cast<int>(test_loops.size());
  recipe.trajectory_salt = 0x2003ULL;
  recipe.exposure_s = 0.04;
  return detail::finish_preset(b, recipe, o, [&](bool test, int k, Rng& traj) {
    return walk_loop(test ? test_loops[static_cast<std::size_t>(k)] : train_loops[static_cast<std::size_t>(k)], traj);
  });
}

}  // namespace geomloss::synthetic
