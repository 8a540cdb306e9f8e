// The room preset's painters (room_textures.h).
#include "room_textures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "materials.h"
#include "trajectory.h"

namespace geomloss::synthetic::room_textures {

using namespace materials;
using detail::kPi;

namespace {

void wallpaper(Canvas& c, const WallPaper& p) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(p.base);
  for (double x = 0; x < W; x += 2 * p.stripe_w) c.rect(x, 0, x + p.stripe_w, H, p.stripe);
  int row = 0;
  for (double y = 0.06; y < H; y += 0.12, ++row) {
    for (double x = (row % 2) * p.stripe_w + 0.5 * p.stripe_w; x < W; x += 2 * p.stripe_w) {
      c.circle(x, y, 0.012, p.dot);
      // A small four-leaf motif between the dots.
      const double mx = x + p.stripe_w, my = y + 0.06;
      c.rect(mx - 0.012, my - 0.004, mx + 0.012, my + 0.004, p.dot, 0.8f);
      c.rect(mx - 0.004, my - 0.012, mx + 0.004, my + 0.012, p.dot, 0.8f);
    }
  }
  c.noise_all(0.9, 0.05f, 3, static_cast<std::uint32_t>(c.rng().next()));
}

void skirting(Canvas& c) {
  const double W = c.width_m(), H = c.height_m();
  c.rect(0, H - 0.1, W, H, rgb(0.9f, 0.89f, 0.85f));
  c.rect(0, H - 0.1, W, H - 0.09, rgb(0.55f, 0.54f, 0.5f));
  c.rect(0, H - 0.02, W, H, rgb(0.3f, 0.28f, 0.25f), 0.5f);
}

void light_switch(Canvas& c, double x, double y) {
  c.rect(x, y, x + 0.085, y + 0.085, rgb(0.95f, 0.95f, 0.93f));
  c.frame(x, y, x + 0.085, y + 0.085, 0.004, rgb(0.6f, 0.6f, 0.58f));
  c.rect(x + 0.03, y + 0.02, x + 0.055, y + 0.065, rgb(0.85f, 0.85f, 0.83f));
}

void socket(Canvas& c, double x, double y) {
  c.rect(x, y, x + 0.14, y + 0.085, rgb(0.95f, 0.95f, 0.93f));
  c.frame(x, y, x + 0.14, y + 0.085, 0.004, rgb(0.6f, 0.6f, 0.58f));
  for (double dx : {0.035, 0.09}) {
    c.circle(x + dx, y + 0.042, 0.018, rgb(0.8f, 0.8f, 0.78f));
    c.rect(x + dx - 0.008, y + 0.035, x + dx - 0.003, y + 0.05, rgb(0.1f, 0.1f, 0.1f));
    c.rect(x + dx + 0.003, y + 0.035, x + dx + 0.008, y + 0.05, rgb(0.1f, 0.1f, 0.1f));
  }
}

void outside_view(Canvas& c, double x0, double y0, double x1, double y1) {
  Rng& r = c.rng();
  c.gradient(x0, y0, x1, y1, rgb(0.75f, 0.85f, 0.97f), rgb(0.95f, 0.97f, 1.0f));
  // The building opposite.
  const double by = y0 + 0.45 * (y1 - y0);
  c.rect(x0, by, x1, y1, rgb(0.78f, 0.7f, 0.6f));
  for (double x = x0 + 0.05; x < x1 - 0.1; x += 0.22) {
    for (double y = by + 0.05; y < y1 - 0.1; y += 0.25) c.rect(x, y, x + 0.12, y + 0.15, rgb(0.45f, 0.5f, 0.58f));
  }
  foliage(c, x0, y0 + 0.3 * (y1 - y0), x0 + 0.45 * (x1 - x0), y1, 0.06);
  (void)r;
}

void whiteboard(Canvas& c, double x0, double y0, double x1, double y1) {
  Rng& r = c.rng();
  c.rect(x0, y0, x1, y1, rgb(0.96f, 0.96f, 0.95f));
  const Colour inks[] = {rgb(0.1f, 0.2f, 0.6f), rgb(0.7f, 0.1f, 0.1f), rgb(0.1f, 0.1f, 0.1f), rgb(0.1f, 0.5f, 0.2f)};
  for (int k = 0; k < 5; ++k) {
    const double bx = r.uniform(x0 + 0.05, x1 - 0.5), by = r.uniform(y0 + 0.05, y1 - 0.3);
    const Colour& ink = inks[r.below(4)];
    const int kind = r.below(3);
    if (kind == 0) {
      c.paragraph(bx, by, std::min(x1 - 0.05, bx + r.uniform(0.3, 0.6)), std::min(y1 - 0.05, by + 0.25), 0.03, ink);
    } else if (kind == 1) {
      c.frame(bx, by, bx + 0.25, by + 0.15, 0.008, ink);
      c.text(bx + 0.03, by + 0.05, 0.05, 3, ink);
      c.rect(bx + 0.25, by + 0.07, bx + 0.4, by + 0.078, ink);
    } else {
      c.ring(bx + 0.1, by + 0.1, 0.09, 0.082, ink);
      c.text(bx + 0.05, by + 0.07, 0.05, 2, ink);
    }
  }
  c.frame(x0, y0, x1, y1, 0.025, rgb(0.7f, 0.72f, 0.75f));
  c.rect(x0 + 0.1, y1, x1 - 0.1, y1 + 0.04, rgb(0.7f, 0.72f, 0.75f));  // pen tray
  for (int k = 0; k < 3; ++k) {
    const double x = x0 + 0.3 + 0.12 * k;
    c.rect(x, y1 + 0.005, x + 0.1, y1 + 0.025, inks[k]);
  }
}

void clock(Canvas& c, double cx, double cy, double r) {
  c.circle(cx, cy, r, rgb(0.15f, 0.15f, 0.15f));
  c.circle(cx, cy, 0.9 * r, rgb(0.96f, 0.96f, 0.94f));
  for (int k = 0; k < 12; ++k) {
    const double a = k * kPi / 6;
    c.circle(cx + 0.78 * r * std::cos(a), cy + 0.78 * r * std::sin(a), 0.05 * r, rgb(0.1f, 0.1f, 0.1f));
  }
  c.rect(cx - 0.02 * r, cy - 0.6 * r, cx + 0.02 * r, cy, rgb(0.1f, 0.1f, 0.1f));
  c.rect(cx, cy - 0.02 * r, cx + 0.45 * r, cy + 0.02 * r, rgb(0.1f, 0.1f, 0.1f));
}

void calendar(Canvas& c, double x0, double y0, double x1, double y1) {
  c.rect(x0, y0, x1, y1, rgb(0.97f, 0.97f, 0.95f));
  picture(c, x0 + 0.02, y0 + 0.02, x1 - 0.02, y0 + 0.45 * (y1 - y0));
  const double gy0 = y0 + 0.5 * (y1 - y0);
  const double cw = (x1 - x0 - 0.04) / 7, ch = (y1 - gy0 - 0.02) / 5;
  for (int r = 0; r < 5; ++r) {
    for (int k = 0; k < 7; ++k) {
      const double x = x0 + 0.02 + k * cw, y = gy0 + r * ch;
      c.frame(x, y, x + cw, y + ch, 0.002, rgb(0.5f, 0.5f, 0.5f));
      c.text(x + 0.005, y + 0.005, 0.3 * ch, 2, k >= 5 ? rgb(0.7f, 0.1f, 0.1f) : rgb(0.1f, 0.1f, 0.1f));
    }
  }
  c.rect(x0 + 0.5 * (x1 - x0) - 0.01, y0 - 0.03, x0 + 0.5 * (x1 - x0) + 0.01, y0, rgb(0.2f, 0.2f, 0.2f));
}

void notice_board(Canvas& c, double x0, double y0, double x1, double y1) {
  Rng& r = c.rng();
  c.rect(x0, y0, x1, y1, rgb(0.7f, 0.52f, 0.32f));
  c.noise(x0, y0, x1, y1, 0.02, 0.25f, 3, static_cast<std::uint32_t>(r.next()));
  for (int k = 0; k < 9; ++k) {
    const double w = r.uniform(0.1, 0.22), h = r.uniform(0.1, 0.28);
    const double x = r.uniform(x0 + 0.03, x1 - 0.03 - w), y = r.uniform(y0 + 0.03, y1 - 0.03 - h);
    if (r.chance(0.3)) {
      c.poster(x, y, x + w, y + h);
    } else {
      const Colour paper = r.chance(0.6) ? rgb(0.97f, 0.97f, 0.95f) : rgb(0.98f, 0.92f, 0.5f);
      c.rect(x, y, x + w, y + h, paper);
      c.paragraph(x + 0.01, y + 0.02, x + w - 0.01, y + h - 0.01, 0.012, rgb(0.15f, 0.15f, 0.2f));
    }
    c.circle(x + 0.5 * w, y + 0.01, 0.008, random_paint_colour(r));
  }
  c.frame(x0, y0, x1, y1, 0.025, rgb(0.35f, 0.25f, 0.15f));
}

}  // namespace

void paint_window_wall(Canvas& c, const WallPaper& wp) {
  // South wall, y = 0, seen from +y: canvas x = 4 - world x.
  const double H = c.height_m();
  wallpaper(c, wp);
  const double wx0 = 1.2, wx1 = 2.8, wy0 = H - 2.15, wy1 = H - 0.95;
  c.rect(wx0 - 0.08, wy0 - 0.08, wx1 + 0.08, wy1 + 0.08, rgb(0.93f, 0.93f, 0.9f));
  outside_view(c, wx0, wy0, wx1, wy1);
  const Colour frame_c = rgb(0.95f, 0.95f, 0.93f);
  c.frame(wx0, wy0, wx1, wy1, 0.05, frame_c);
  c.rect(0.5 * (wx0 + wx1) - 0.03, wy0, 0.5 * (wx0 + wx1) + 0.03, wy1, frame_c);
  c.rect(wx0, wy0 + 0.35, wx1, wy0 + 0.4, frame_c);
  c.rect(wx0 - 0.12, wy1, wx1 + 0.12, wy1 + 0.05, rgb(0.85f, 0.84f, 0.8f));  // sill
  // Curtains.
  const Colour cur = rgb(0.55f, 0.2f, 0.18f);
  for (int side = 0; side < 2; ++side) {
    const double a0 = side == 0 ? wx0 - 0.35 : wx1 - 0.05, a1 = a0 + 0.4;
    c.rect(a0, wy0 - 0.2, a1, wy1 + 0.25, cur);
    for (double x = a0; x < a1; x += 0.08) c.rect(x, wy0 - 0.2, x + 0.035, wy1 + 0.25, scale(cur, 0.75f), 0.8f);
  }
  c.rect(wx0 - 0.45, wy0 - 0.24, wx1 + 0.45, wy0 - 0.2, rgb(0.3f, 0.3f, 0.3f));  // rail
  c.poster(0.25, H - 2.05, 0.95, H - 1.05);
  c.poster(3.1, H - 2.0, 3.75, H - 1.1);
  socket(c, 0.4, H - 0.35);
  skirting(c);
  weathering(c, 0.08f);
}

void paint_board_wall(Canvas& c, const WallPaper& wp) {
  // North wall, y = 3, seen from -y: canvas x = world x.
  const double H = c.height_m();
  wallpaper(c, wp);
  whiteboard(c, 1.3, H - 2.0, 2.7, H - 1.1);
  c.poster(0.2, H - 2.15, 0.95, H - 1.15);
  clock(c, 3.4, H - 2.05, 0.15);
  calendar(c, 3.05, H - 1.65, 3.75, H - 0.95);
  socket(c, 1.5, H - 0.35);
  socket(c, 2.9, H - 0.35);
  skirting(c);
  weathering(c, 0.08f);
}

void paint_door_wall(Canvas& c, const WallPaper& wp) {
  // West wall, x = 0, seen from +x: canvas x = world y.
  const double H = c.height_m();
  wallpaper(c, wp);
  door(c, 2.05, H - 2.1, 2.95, H, rgb(0.55f, 0.38f, 0.22f));
  light_switch(c, 1.88, H - 1.2);
  picture(c, 0.65, H - 2.42, 1.15, H - 2.0);
  picture(c, 1.3, H - 2.38, 1.75, H - 2.02);
  c.poster(0.05, H - 2.1, 0.5, H - 1.45);
  skirting(c);
  weathering(c, 0.08f);
}

void paint_board_wall_east(Canvas& c, const WallPaper& wp) {
  // East wall, x = 4, seen from -x: canvas x = 3 - world y. An exposed brick wall.
  const double H = c.height_m();
  (void)wp;
  bricks(c, 0, 0, c.width_m(), H, rgb(0.6f, 0.33f, 0.24f), rgb(0.8f, 0.78f, 0.72f), 0.225, 0.075, 0.01, 0.15f);
  c.stain(0, 0, c.width_m(), H, 0.8, rgb(0.75f, 0.72f, 0.68f), 0.35f, static_cast<std::uint32_t>(c.rng().next()));
  notice_board(c, 1.1, H - 1.95, 1.95, H - 1.2);
  c.poster(2.25, H - 2.05, 2.85, H - 1.2);
  c.poster(0.2, H - 2.1, 0.8, H - 1.25);
  light_switch(c, 0.9, H - 1.2);
  socket(c, 0.3, H - 0.35);
  skirting(c);
  weathering(c, 0.08f);
}

void paint_floor(Canvas& c) {
  // Floor: canvas x = world x, canvas y = 3 - world y.
  planks(c, 0, 0, c.width_m(), c.height_m(), rgb(0.62f, 0.45f, 0.28f), 0.14, 0.8, 2.0);
  // A rug under the middle of the room.
  const double x0 = 1.0, x1 = 3.0, y0 = 1.0, y1 = 2.2;
  const Colour field = rgb(0.55f, 0.15f, 0.15f), border = rgb(0.15f, 0.18f, 0.35f), motif = rgb(0.85f, 0.75f, 0.5f);
  c.rect(x0, y0, x1, y1, border);
  c.rect(x0 + 0.12, y0 + 0.12, x1 - 0.12, y1 - 0.12, field);
  for (double x = x0 + 0.05; x < x1 - 0.05; x += 0.1) {
    c.rect(x, y0 + 0.04, x + 0.05, y0 + 0.08, motif);
    c.rect(x, y1 - 0.08, x + 0.05, y1 - 0.04, motif);
  }
  for (double x = x0 + 0.3; x < x1 - 0.25; x += 0.28) {
    for (double y = y0 + 0.3; y < y1 - 0.25; y += 0.28) {
      c.circle(x, y, 0.08, motif);
      c.circle(x, y, 0.04, border);
      c.rect(x - 0.11, y - 0.01, x + 0.11, y + 0.01, motif);
    }
  }
  for (double y = y0; y < y1; y += 0.025) {
    c.rect(x0 - 0.06, y, x0, y + 0.01, rgb(0.9f, 0.88f, 0.8f));
    c.rect(x1, y, x1 + 0.06, y + 0.01, rgb(0.9f, 0.88f, 0.8f));
  }
  c.noise(x0, y0, x1, y1, 0.05, 0.15f, 3, static_cast<std::uint32_t>(c.rng().next()));
  weathering(c, 0.1f);
}

void paint_ceiling(Canvas& c) {
  // Ceiling seen from below: canvas x = world x, canvas y = world y.
  blocks(c, 0, 0, c.width_m(), c.height_m(), rgb(0.88f, 0.88f, 0.86f), rgb(0.7f, 0.7f, 0.68f), 0.6, 0.6, 0.02, 0, 0.03f);
  const auto seed = static_cast<std::uint32_t>(c.rng().next());
  for (int j = 0; j < c.height(); ++j) {
    for (int i = 0; i < c.width(); ++i) {
      if (cell_hash(i, j, seed) > 0.93f) {
        float* t = c.texel(i, j);
        t[0] *= 0.8f;
        t[1] *= 0.8f;
        t[2] *= 0.8f;
      }
    }
  }
  for (const auto& p : {std::array<double, 2>{1.2, 0.6}, std::array<double, 2>{2.4, 1.8}, std::array<double, 2>{1.2, 1.8}}) {
    c.rect(p[0], p[1], p[0] + 0.6, p[1] + 0.6, rgb(0.98f, 0.98f, 0.96f));
    for (double x = p[0] + 0.1; x < p[0] + 0.6; x += 0.1) c.rect(x, p[1], x + 0.01, p[1] + 0.6, rgb(0.75f, 0.75f, 0.75f));
    c.frame(p[0], p[1], p[0] + 0.6, p[1] + 0.6, 0.02, rgb(0.6f, 0.6f, 0.6f));
  }
  c.circle(3.3, 0.5, 0.06, rgb(0.95f, 0.95f, 0.95f));  // smoke detector
  c.ring(3.3, 0.5, 0.06, 0.05, rgb(0.6f, 0.6f, 0.6f));
  weathering(c, 0.05f);
}

void paint_books(Canvas& c, double x0, double y0, double x1, double y1) {
  Rng& r = c.rng();
  double x = x0;
  while (x < x1 - 0.02) {
    if (r.chance(0.05)) {
      x += r.uniform(0.05, 0.15);
      continue;
    }
    const double w = std::min(x1 - x, r.uniform(0.018, 0.05));
    const double h = (y1 - y0) * r.uniform(0.6, 0.95);
    const Colour col = r.chance(0.3) ? random_plaster_colour(r) : random_paint_colour(r);
    c.rect(x, y1 - h, x + w, y1, col);
    const Colour ink = col[0] + col[1] + col[2] > 1.5f ? rgb(0.1f, 0.1f, 0.1f) : rgb(0.92f, 0.88f, 0.7f);
    c.rect(x + 0.15 * w, y1 - 0.85 * h, x + 0.85 * w, y1 - 0.8 * h, ink);
    c.rect(x + 0.15 * w, y1 - 0.2 * h, x + 0.85 * w, y1 - 0.17 * h, ink);
    if (r.chance(0.6)) c.rect(x + 0.3 * w, y1 - 0.7 * h, x + 0.7 * w, y1 - 0.4 * h, ink, 0.8f);
    c.rect(x + w - 0.002, y1 - h, x + w, y1, scale(col, 0.5f));
    x += w;
  }
}

void paint_bookshelf_front(Canvas& c) {
  const double W = c.width_m(), H = c.height_m();
  const Colour wood_c = rgb(0.5f, 0.35f, 0.2f);
  wood(c, 0, 0, W, H, wood_c, true);
  const int shelves = 5;
  const double inner_h = (H - 0.06) / shelves;
  for (int k = 0; k < shelves; ++k) {
    const double y0 = 0.03 + k * inner_h, y1 = y0 + inner_h - 0.025;
    c.rect(0.03, y0, W - 0.03, y1, rgb(0.2f, 0.14f, 0.08f));
    paint_books(c, 0.04, y0 + 0.02, W - 0.04, y1);
  }
}

void paint_drawers(Canvas& c, int cols, int rows, const Colour& body) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(body);
  c.noise_all(0.3, 0.05f, 3, static_cast<std::uint32_t>(c.rng().next()));
  const double dw = (W - 0.02) / cols, dh = (H - 0.08) / rows;
  for (int i = 0; i < cols; ++i) {
    for (int j = 0; j < rows; ++j) {
      const double x = 0.01 + i * dw, y = 0.01 + j * dh;
      c.frame(x, y, x + dw - 0.01, y + dh - 0.01, 0.006, scale(body, 0.6f));
      c.rect(x + 0.35 * dw, y + 0.15 * dh, x + 0.65 * dw, y + 0.15 * dh + 0.02, rgb(0.7f, 0.7f, 0.72f));
      if (c.rng().chance(0.5)) {
        c.rect(x + 0.4 * dw, y + 0.35 * dh, x + 0.6 * dw, y + 0.35 * dh + 0.04, rgb(0.97f, 0.97f, 0.95f));
        c.text(x + 0.41 * dw, y + 0.35 * dh + 0.008, 0.022, 3, rgb(0.1f, 0.1f, 0.1f));
      }
    }
  }
  c.rect(0, H - 0.07, W, H, scale(body, 0.4f));
}

void paint_screen(Canvas& c) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.05f, 0.05f, 0.06f));
  const double x0 = 0.015, y0 = 0.015, x1 = W - 0.015, y1 = H - 0.03;
  c.gradient(x0, y0, x1, y1, rgb(0.15f, 0.35f, 0.6f), rgb(0.05f, 0.15f, 0.3f));
  for (int k = 0; k < 3; ++k) {
    const double w = r.uniform(0.15, 0.3), h = r.uniform(0.1, 0.2);
    const double x = r.uniform(x0 + 0.04, x1 - w), y = r.uniform(y0, y1 - h);
    c.rect(x, y, x + w, y + h, rgb(0.96f, 0.96f, 0.96f));
    c.rect(x, y, x + w, y + 0.018, random_paint_colour(r));
    c.paragraph(x + 0.01, y + 0.028, x + w - 0.01, y + h - 0.005, 0.008, rgb(0.2f, 0.2f, 0.2f));
  }
  for (double y = y0 + 0.01; y < y1 - 0.03; y += 0.04) c.rect(x0 + 0.008, y, x0 + 0.03, y + 0.022, random_paint_colour(r));
  c.rect(x0, y1 - 0.02, x1, y1, rgb(0.2f, 0.2f, 0.22f));
}

void paint_keyboard_top(Canvas& c) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.2f, 0.2f, 0.22f));
  for (double y = 0.01; y < H - 0.015; y += 0.022) {
    for (double x = 0.01; x < W - 0.015; x += 0.02) c.rect(x, y, x + 0.016, y + 0.017, rgb(0.35f, 0.35f, 0.38f));
  }
}

void paint_cardboard(Canvas& c, int face) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.66f, 0.5f, 0.32f));
  c.noise_all(0.1, 0.08f, 3, static_cast<std::uint32_t>(r.next()));
  if (face == 5) {
    c.rect(0, 0.5 * H - 0.025, W, 0.5 * H + 0.025, rgb(0.75f, 0.65f, 0.45f), 0.8f);  // tape
    c.rect(0, 0.5 * H - 0.002, W, 0.5 * H + 0.002, rgb(0.4f, 0.3f, 0.2f));
  } else {
    c.rect(0.5 * W - 0.025, 0, 0.5 * W + 0.025, 0.15, rgb(0.75f, 0.65f, 0.45f), 0.8f);
    if (r.chance(0.7)) {
      const double lx = r.uniform(0.03, std::max(0.04, W - 0.2)), ly = r.uniform(0.18, std::max(0.19, H - 0.15));
      c.rect(lx, ly, lx + 0.15, ly + 0.1, rgb(0.97f, 0.97f, 0.95f));
      c.text(lx + 0.01, ly + 0.01, 0.025, 4, rgb(0.1f, 0.1f, 0.1f));
      for (double x = lx + 0.01; x < lx + 0.14; x += 0.006) {
        if (r.chance(0.6)) c.rect(x, ly + 0.05, x + 0.003, ly + 0.09, rgb(0.05f, 0.05f, 0.05f));
      }
    }
    if (r.chance(0.6)) {  // "this way up" arrows
      const double ax = r.uniform(0.05, std::max(0.06, W - 0.15));
      for (int k = 0; k < 2; ++k) {
        const double x = ax + 0.05 * k;
        c.rect(x + 0.012, 0.2, x + 0.022, 0.28, rgb(0.1f, 0.1f, 0.1f));
        c.rect(x, 0.2, x + 0.034, 0.21, rgb(0.1f, 0.1f, 0.1f));
      }
    }
  }
}

void paint_fabric(Canvas& c, const Colour& col) {
  c.fill(col);
  c.noise_all(0.01, 0.2f, 2, static_cast<std::uint32_t>(c.rng().next()));
  c.noise_all(0.15, 0.1f, 2, static_cast<std::uint32_t>(c.rng().next()));
  const double W = c.width_m(), H = c.height_m();
  c.frame(0, 0, W, H, 0.012, scale(col, 0.6f));
}

void paint_wood_face(Canvas& c, const Colour& col) {
  wood(c, 0, 0, c.width_m(), c.height_m(), col, false);
  c.frame(0, 0, c.width_m(), c.height_m(), 0.006, scale(col, 0.6f));
}

void paint_desk_top(Canvas& c) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  wood(c, 0, 0, W, H, rgb(0.75f, 0.6f, 0.42f), false);
  // Papers, a notebook and a mouse pad (the top is seen with north up: canvas y = 2.98 - world y).
  for (int k = 0; k < 3; ++k) {
    const double x = r.uniform(0.05, 0.3) + (k == 2 ? 0.95 : 0.0), y = r.uniform(0.35, 0.45);
    c.rect(x, y, x + 0.21, y + 0.2, rgb(0.97f, 0.97f, 0.95f));
    c.paragraph(x + 0.015, y + 0.02, x + 0.195, y + 0.19, 0.008, rgb(0.15f, 0.15f, 0.2f));
  }
  c.rect(1.0, 0.38, 1.22, 0.58, rgb(0.1f, 0.12f, 0.2f));
  c.circle(1.11, 0.48, 0.03, rgb(0.7f, 0.7f, 0.72f));
}

void paint_radiator_front(Canvas& c) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.92f, 0.92f, 0.9f));
  for (double x = 0.01; x < W; x += 0.05) c.rect(x, 0.02, x + 0.012, H - 0.02, rgb(0.7f, 0.7f, 0.68f));
  c.circle(W - 0.05, H - 0.06, 0.025, rgb(0.85f, 0.85f, 0.85f));
  c.ring(W - 0.05, H - 0.06, 0.025, 0.02, rgb(0.5f, 0.5f, 0.5f));
}

void paint_binders(Canvas& c) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.2f, 0.2f, 0.2f));
  for (double x = 0; x < W - 0.04; x += 0.06) {
    const Colour col = random_paint_colour(r);
    c.rect(x + 0.003, 0, x + 0.057, H, col);
    c.rect(x + 0.01, 0.05, x + 0.05, 0.12, rgb(0.95f, 0.95f, 0.93f));
    c.text(x + 0.013, 0.06, 0.02, 2, rgb(0.1f, 0.1f, 0.1f));
    c.ring(x + 0.03, H - 0.06, 0.012, 0.007, rgb(0.1f, 0.1f, 0.1f));
  }
}

}  // namespace geomloss::synthetic::room_textures
