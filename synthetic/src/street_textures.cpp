// The street preset's painters (street_textures.h).
#include "street_textures.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "materials.h"

namespace geomloss::synthetic::street_textures {

using namespace materials;

namespace {

void wall_base(Canvas& c, const FacadeStyle& s, double x0, double y0, double x1, double y1) {
  if (s.base == 0) {
    bricks(c, x0, y0, x1, y1, s.wall, rgb(0.74f, 0.72f, 0.66f), 0.235, 0.077, 0.012, 0.13f);
  } else if (s.base == 1) {
    c.rect(x0, y0, x1, y1, s.wall);
    c.noise(x0, y0, x1, y1, 1.2, 0.07f, 3, static_cast<std::uint32_t>(c.rng().next()));
    c.stain(x0, y0, x1, y1, 2.5, scale(s.wall, 0.7f), 0.5f, static_cast<std::uint32_t>(c.rng().next()));
  } else {
    blocks(c, x0, y0, x1, y1, s.wall, scale(s.wall, 0.72f), 0.9, 0.42, 0.016, 0.5, 0.07f);
  }
}

void pasted_posters(Canvas& c, double x0, double x1, double ybottom, int n) {
  Rng& r = c.rng();
  for (int k = 0; k < n; ++k) {
    const double w = r.uniform(0.5, 0.9), h = w * r.uniform(1.3, 1.5);
    if (x1 - x0 < w + 0.1) return;
    const double x = r.uniform(x0, x1 - w);
    const double y = ybottom - r.uniform(0.8, 1.1) - h;
    c.poster(x, y, x + w, y + h);
  }
}

// World <-> ground canvas: the ground rectangle's columns run along +x from x = -50, rows
// along -y from y = +25.
inline double gx(double x) { return x + kHalfX; }
inline double gy(double y) { return kHalfY - y; }

}  // namespace

FacadeStyle random_style(Rng& r) {
  FacadeStyle s;
  s.base = r.below(3);
  s.wall = s.base == 0 ? random_brick_colour(r) : (s.base == 1 ? random_plaster_colour(r) : scale(rgb(0.78f, 0.74f, 0.66f), static_cast<float>(r.uniform(0.85, 1.08))));
  s.trim = r.chance(0.7) ? rgb(0.86f, 0.84f, 0.78f) : scale(s.wall, 0.75f);
  s.frame = r.chance(0.6) ? rgb(0.92f, 0.92f, 0.9f) : (r.chance(0.5) ? rgb(0.15f, 0.15f, 0.16f) : random_paint_colour(r));
  s.accent = random_paint_colour(r);
  s.ground_h = r.uniform(3.6, 4.6);
  s.floor_h = r.uniform(2.9, 3.6);
  s.bay_w = r.uniform(2.4, 3.6);
  s.win_w = s.bay_w * r.uniform(0.38, 0.55);
  s.win_h = s.floor_h * r.uniform(0.45, 0.62);
  s.shop = r.chance(0.65);
  s.shutters = r.chance(0.25);
  s.balconies = r.chance(0.3);
  return s;
}

void paint_facade(Canvas& c, const FacadeStyle& s) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  wall_base(c, s, 0, 0, W, H);
  const int bays = std::max(1, static_cast<int>(std::floor(W / s.bay_w)));
  const double bw = W / bays;
  const double gy = H - s.ground_h;  // canvas y of the top of the ground floor
  // Ground floor.
  if (s.shop) {
    c.rect(0, gy, W, H, scale(s.trim, 0.92f));
    c.noise(0, gy, W, H, 0.8, 0.06f, 3, static_cast<std::uint32_t>(r.next()));
    const int shops = bays >= 4 && r.chance(0.5) ? 2 : 1;
    for (int sh = 0; sh < shops; ++sh) {
      const double sx0 = W * sh / shops, sx1 = W * (sh + 1) / shops;
      const Colour board = r.chance(0.5) ? random_paint_colour(r) : rgb(0.12f, 0.12f, 0.13f);
      const Colour letters = r.chance(0.5) ? rgb(0.95f, 0.93f, 0.85f) : rgb(0.9f, 0.75f, 0.3f);
      sign(c, sx0 + 0.3, gy + 0.25, sx1 - 0.3, gy + 0.95, board, letters);
    }
    const int door_bay = r.below(bays);
    for (int b = 0; b < bays; ++b) {
      const double bx0 = b * bw, bx1 = bx0 + bw;
      c.rect(bx0, gy + 1.0, bx0 + 0.22, H, s.trim);  // pilaster
      if (b == door_bay) {
        const double cx = 0.5 * (bx0 + bx1);
        door(c, cx - 0.55, H - 2.45, cx + 0.55, H, r.chance(0.5) ? s.accent : rgb(0.15f, 0.15f, 0.16f));
        continue;
      }
      const double wx0 = bx0 + 0.35, wx1 = bx1 - 0.15, wy0 = gy + 1.15, wy1 = H - 0.5;
      window(c, wx0, wy0, wx1, wy1, rgb(0.12f, 0.12f, 0.13f), false);
      // Goods on display and a poster or two in the window.
      const int goods = 2 + r.below(5);
      for (int g = 0; g < goods; ++g) {
        const double gw = r.uniform(0.12, 0.4), gh = r.uniform(0.1, 0.6);
        const double gx = r.uniform(wx0 + 0.1, std::max(wx0 + 0.11, wx1 - 0.1 - gw));
        c.rect(gx, wy1 - 0.08 - gh, gx + gw, wy1 - 0.08, random_paint_colour(r));
        c.rect(gx + 0.02, wy1 - 0.08 - gh * 0.7, gx + gw - 0.02, wy1 - 0.08 - gh * 0.55, rgb(0.95f, 0.95f, 0.92f));
      }
      if (r.chance(0.6) && wx1 - wx0 > 0.9) {
        const double pw = r.uniform(0.45, 0.7), ph = pw * 1.4;
        const double px = r.uniform(wx0 + 0.1, wx1 - 0.1 - pw);
        c.poster(px, wy0 + 0.15, px + pw, wy0 + 0.15 + ph);
      }
    }
    c.rect(0, H - 0.3, W, H, scale(s.trim, 0.6f));  // plinth
  } else {
    c.rect(0, H - 0.6, W, H, scale(s.trim, 0.7f));
    const int door_bay = r.below(bays);
    for (int b = 0; b < bays; ++b) {
      const double cx = (b + 0.5) * bw;
      if (b == door_bay) {
        door(c, cx - 0.5, H - 2.5, cx + 0.5, H - 0.15, s.accent);
        c.rect(cx + 0.6, H - 1.75, cx + 0.8, H - 1.6, rgb(0.85f, 0.8f, 0.55f));  // number plate
        c.text(cx + 0.62, H - 1.73, 0.11, 2, rgb(0.1f, 0.1f, 0.1f));
      } else {
        window(c, cx - 0.5 * s.win_w, H - 2.7, cx + 0.5 * s.win_w, H - 1.0, s.frame, true);
      }
    }
    if (r.chance(0.5)) pasted_posters(c, 0.2, W - 0.2, H, 1 + r.below(2));
  }
  c.rect(0, gy - 0.2, W, gy, s.trim);  // string course
  // Upper floors.
  for (int k = 0;; ++k) {
    const double z0 = s.ground_h + k * s.floor_h;
    if (z0 + s.floor_h > H - 0.5) break;
    const double wb = z0 + 0.9, wt = wb + s.win_h;
    const double y0 = H - wt, y1 = H - wb;
    if (k > 0 && r.chance(0.4)) c.rect(0, H - z0 - 0.1, W, H - z0, scale(s.trim, 0.95f));
    const bool balcony_floor = s.balconies && (k % 2 == 0);
    for (int b = 0; b < bays; ++b) {
      const double cx = (b + 0.5) * bw;
      const double ww = s.win_w;
      if (r.chance(0.04)) continue;  // a blind bay
      window(c, cx - 0.5 * ww, y0, cx + 0.5 * ww, y1, s.frame, !balcony_floor);
      if (s.shutters) {
        const Colour sc = s.accent;
        for (int side = 0; side < 2; ++side) {
          const double a0 = side == 0 ? cx - ww : cx + 0.5 * ww, a1 = a0 + 0.5 * ww;
          c.rect(a0, y0, a1, y1, sc);
          for (double y = y0 + 0.05; y < y1 - 0.05; y += 0.07) c.rect(a0 + 0.04, y, a1 - 0.04, y + 0.025, scale(sc, 0.7f));
        }
      }
      if (balcony_floor) {
        const Colour iron = rgb(0.1f, 0.1f, 0.11f);
        const double bx0 = cx - 0.5 * ww - 0.25, bx1 = cx + 0.5 * ww + 0.25;
        c.rect(bx0 - 0.05, y1, bx1 + 0.05, y1 + 0.16, s.trim);
        c.rect(bx0, y1 - 0.95, bx1, y1 - 0.9, iron);
        c.rect(bx0, y1 - 0.08, bx1, y1 - 0.03, iron);
        for (double x = bx0; x <= bx1 + 1e-9; x += 0.12) c.rect(x, y1 - 0.92, x + 0.025, y1, iron);
      }
    }
  }
  // Cornice with dentils.
  c.rect(0, 0, W, 0.45, s.trim);
  for (double x = 0.05; x < W; x += 0.3) c.rect(x, 0.45, x + 0.15, 0.6, scale(s.trim, 0.85f));
  c.rect(0, 0.6, W, 0.68, scale(s.wall, 0.55f), 0.7f);
  // Drainpipe.
  if (r.chance(0.6)) {
    const double xp = bw * r.range(1, std::max(1, bays - 1)) - 0.03;
    const Colour pipe = rgb(0.18f, 0.18f, 0.19f);
    c.rect(xp - 0.05, 0.6, xp + 0.05, H, pipe);
    for (double y = 1.5; y < H; y += 1.8) c.rect(xp - 0.09, y, xp + 0.09, y + 0.05, pipe);
  }
  c.bottom_grime(1.4, 0.3f);
  weathering(c, 0.22f);
}

void paint_side(Canvas& c, const FacadeStyle& s, bool mural) {
  Rng& r = c.rng();
  const double W = c.width_m(), H = c.height_m();
  wall_base(c, s, 0, 0, W, H);
  if (mural && W > 3 && H > 4 && r.chance(0.7)) {
    const double w = std::min(W - 1.0, r.uniform(3.0, 6.0)), h = std::min(H - 1.0, w * r.uniform(0.6, 1.2));
    const double x = r.uniform(0.5, W - 0.5 - w), y = r.uniform(0.5, H - 0.5 - h);
    c.poster(x, y, x + w, y + h);
  } else if (W > 2.5 && H > 5) {
    const int n = static_cast<int>(W / 3.0);
    for (int k = 0; k < n; ++k) {
      const double cx = (k + 0.5) * W / n;
      if (r.chance(0.5)) window(c, cx - 0.35, 0.8 * H - 1.8, cx + 0.35, 0.8 * H - 0.8, s.frame, true);
    }
  }
  if (!mural && W < 3 && H > 2.5 && r.chance(0.5)) pasted_posters(c, 0.05, W - 0.05, H, 1);
  c.bottom_grime(1.4, 0.3f);
  weathering(c, 0.22f);
}

void paint_ground(Canvas& c) {
  Rng& r = c.rng();
  const Colour slab_a = rgb(0.62f, 0.60f, 0.56f), slab_b = rgb(0.66f, 0.62f, 0.55f);
  // Pavements, different on each side.
  blocks(c, 0, 0, 2 * kHalfX, gy(4.25), slab_a, rgb(0.35f, 0.34f, 0.32f), 0.6, 0.6, 0.012, 0.0, 0.07f);
  blocks(c, 0, gy(-4.25), 2 * kHalfX, 2 * kHalfY, slab_b, rgb(0.38f, 0.36f, 0.33f), 0.5, 0.5, 0.012, 0.5, 0.08f);
  // A band of darker setts along each pavement.
  blocks(c, 0, gy(18.5), 2 * kHalfX, gy(17.3), rgb(0.42f, 0.4f, 0.38f), rgb(0.25f, 0.24f, 0.23f), 0.2, 0.2, 0.015, 0.5, 0.15f);
  blocks(c, 0, gy(-17.3), 2 * kHalfX, gy(-18.5), rgb(0.45f, 0.38f, 0.33f), rgb(0.25f, 0.22f, 0.2f), 0.2, 0.2, 0.015, 0.5, 0.15f);
  // Kerbs and road.
  blocks(c, 0, gy(4.25), 2 * kHalfX, gy(4.0), rgb(0.72f, 0.71f, 0.68f), rgb(0.4f, 0.4f, 0.4f), 1.0, 0.25, 0.012, 0, 0.05f);
  blocks(c, 0, gy(-4.0), 2 * kHalfX, gy(-4.25), rgb(0.72f, 0.71f, 0.68f), rgb(0.4f, 0.4f, 0.4f), 1.0, 0.25, 0.012, 0, 0.05f);
  c.rect(0, gy(4.0), 2 * kHalfX, gy(-4.0), rgb(0.24f, 0.24f, 0.25f));
  c.noise(0, gy(4.0), 2 * kHalfX, gy(-4.0), 0.08, 0.18f, 3, static_cast<std::uint32_t>(r.next()));
  for (int k = 0; k < 14; ++k) {  // patched asphalt
    const double x = r.uniform(0, 2 * kHalfX - 3), y = r.uniform(-3.8, 2.5), w = r.uniform(0.8, 3), h = r.uniform(0.5, 1.3);
    c.rect(gx(x - kHalfX), gy(y + h), gx(x - kHalfX + w), gy(y), rgb(0.18f, 0.18f, 0.19f), 0.8f);
  }
  const Colour paint = rgb(0.88f, 0.88f, 0.84f);
  for (double x = -kHalfX; x < kHalfX; x += 6) {  // centre line
    if (std::abs(x) < 9 || (x > -24 && x < -16) || (x > 18 && x < 26)) continue;
    c.rect(gx(x), gy(0.07), gx(x + 3), gy(-0.07), paint);
  }
  c.rect(0, gy(3.7), 2 * kHalfX, gy(3.6), paint);
  c.rect(0, gy(-3.6), 2 * kHalfX, gy(-3.7), paint);
  for (double xc : {-20.0, 22.0}) {  // zebra crossings
    for (double y = -3.75; y < 3.6; y += 1.0) c.rect(gx(xc - 1.6), gy(y + 0.5), gx(xc + 1.6), gy(y), paint);
  }
  // Manholes and drains.
  for (int k = 0; k < 22; ++k) {
    const double x = r.uniform(-48, 48), y = r.uniform(-22, 22);
    if (k % 2 == 0) {
      c.circle(gx(x), gy(y), 0.32, rgb(0.22f, 0.21f, 0.2f));
      c.ring(gx(x), gy(y), 0.32, 0.27, rgb(0.4f, 0.39f, 0.37f));
      for (double a = -0.2; a < 0.21; a += 0.1) c.rect(gx(x + a), gy(y + 0.2), gx(x + a + 0.04), gy(y - 0.2), rgb(0.35f, 0.34f, 0.32f));
    } else {
      const double yy = r.chance(0.5) ? 3.75 : -4.2;
      c.rect(gx(x), gy(yy + 0.45), gx(x + 0.5), gy(yy), rgb(0.15f, 0.15f, 0.15f));
      for (double a = 0.04; a < 0.5; a += 0.08) c.rect(gx(x + a), gy(yy + 0.4), gx(x + a + 0.03), gy(yy + 0.05), rgb(0.4f, 0.4f, 0.4f));
    }
  }
  // Chewing gum, leaves, stains.
  for (int k = 0; k < 2500; ++k) {
    const double x = r.uniform(-50, 50), y = r.uniform(-25, 25);
    c.circle(gx(x), gy(y), r.uniform(0.01, 0.04), r.chance(0.3) ? rgb(0.55f, 0.4f, 0.15f) : rgb(0.3f, 0.3f, 0.3f), 0.7f);
  }
  c.stain(0, 0, 2 * kHalfX, 2 * kHalfY, 4.0, rgb(0.35f, 0.34f, 0.31f), 0.35f, static_cast<std::uint32_t>(r.next()));
  weathering(c, 0.2f);
}

void paint_pillar_face(Canvas& c, const Colour& stone, bool poster) {
  const double W = c.width_m(), H = c.height_m();
  blocks(c, 0, 0, W, H, stone, scale(stone, 0.75f), W, 0.5, 0.012, 0, 0.05f);
  c.rect(0, H - 0.35, W, H, scale(stone, 0.8f));
  c.rect(0, 0, W, 0.3, scale(stone, 1.1f));
  c.rect(0, 0.3, W, 0.36, scale(stone, 0.6f));
  for (double x = W / 5; x < W - 1e-6; x += W / 5) c.rect(x - 0.01, 0.4, x + 0.01, H - 0.4, scale(stone, 0.8f));
  if (poster && H > 2.5) c.poster(0.04, H - 2.4, W - 0.04, H - 2.4 + 1.3 * (W - 0.08));
  c.bottom_grime(0.6, 0.3f);
  weathering(c, 0.2f);
}

void paint_posters_all_over(Canvas& c) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.2f, 0.3f, 0.22f));
  const int n = std::max(1, static_cast<int>(std::round(W / 0.7)));
  const double pw = W / n;
  for (int k = 0; k < n; ++k) {
    c.poster(k * pw + 0.02, 0.35, (k + 1) * pw - 0.02, 0.35 + std::min(H - 0.7, 1.45 * pw));
    if (H > 2.6) c.poster(k * pw + 0.02, 0.4 + 1.45 * pw, (k + 1) * pw - 0.02, std::min(H - 0.3, 0.4 + 2.9 * pw));
  }
  c.rect(0, 0, W, 0.3, rgb(0.15f, 0.25f, 0.18f));
  c.rect(0, H - 0.25, W, H, rgb(0.15f, 0.25f, 0.18f));
  weathering(c, 0.15f);
}

void paint_kiosk_face(Canvas& c, const Colour& colour, bool serving, int face) {
  const double W = c.width_m(), H = c.height_m();
  if (face == 5) {
    c.fill(scale(colour, 0.7f));
    weathering(c, 0.2f);
    return;
  }
  c.fill(colour);
  for (double x = 0.0; x < W; x += 0.25) c.rect(x, 0.5, x + 0.02, H, scale(colour, 0.8f));
  sign(c, 0.05, 0.05, W - 0.05, 0.45, rgb(0.95f, 0.95f, 0.9f), scale(colour, 0.5f));
  if (serving) {
    window(c, 0.3, 0.7, W - 0.3, H - 1.1, rgb(0.2f, 0.2f, 0.2f), false);
    c.rect(0.2, H - 1.1, W - 0.2, H - 1.0, rgb(0.7f, 0.7f, 0.7f));
  } else {
    const int n = std::max(1, static_cast<int>(W / 0.7));
    for (int k = 0; k < n; ++k) c.poster(0.1 + k * (W - 0.2) / n, 0.7, 0.1 + (k + 1) * (W - 0.2) / n - 0.05, 0.7 + 1.0);
  }
  c.bottom_grime(0.5, 0.3f);
  weathering(c, 0.15f);
}

void paint_vehicle_face(Canvas& c, const Colour& body, int face, double length_m) {
  const double W = c.width_m(), H = c.height_m();
  Rng& r = c.rng();
  if (face == 5) {
    c.fill(body);
    c.noise_all(0.5, 0.05f, 2, static_cast<std::uint32_t>(r.next()));
    return;
  }
  c.fill(body);
  c.rect(0, H - 0.25, W, H, rgb(0.1f, 0.1f, 0.1f));  // bumper strip
  if (face == 4) {
    c.fill(rgb(0.05f, 0.05f, 0.05f));
    return;
  }
  const bool side = face == 2 || face == 3;  // the long sides (vehicles lie along x)
  (void)length_m;
  if (side) {
    c.gradient(0.4, 0.25, W - 0.4, 0.85, rgb(0.4f, 0.45f, 0.52f), rgb(0.08f, 0.09f, 0.1f));  // windows
    for (double x = 0.4; x < W - 0.4; x += (W - 0.8) / 3) c.rect(x, 0.25, x + 0.08, 0.85, scale(body, 0.9f));
    c.rect(W * 0.45, 0.9, W * 0.455, H - 0.3, scale(body, 0.6f));  // door line
    for (double wx : {0.9, W - 0.9}) {
      c.circle(wx, H - 0.3, 0.34, rgb(0.06f, 0.06f, 0.06f));
      c.circle(wx, H - 0.3, 0.17, rgb(0.6f, 0.6f, 0.62f));
    }
    if (r.chance(0.7)) {
      const Colour ink = body[0] + body[1] + body[2] > 1.5f ? rgb(0.1f, 0.15f, 0.5f) : rgb(0.95f, 0.95f, 0.9f);
      c.text(0.8, 1.0, 0.28, std::max(3, static_cast<int>((W - 1.8) / 0.26)), ink);
      c.paragraph(0.8, 1.4, W - 0.8, H - 0.7, 0.08, ink);
    }
  } else {
    c.gradient(0.15, 0.25, W - 0.15, 0.8, rgb(0.4f, 0.45f, 0.52f), rgb(0.08f, 0.09f, 0.1f));
    c.rect(0.1, 1.0, 0.4, 1.15, rgb(0.95f, 0.9f, 0.7f));
    c.rect(W - 0.4, 1.0, W - 0.1, 1.15, rgb(0.95f, 0.9f, 0.7f));
    c.rect(0.5 * W - 0.26, H - 0.6, 0.5 * W + 0.26, H - 0.48, rgb(0.95f, 0.95f, 0.92f));
    c.text(0.5 * W - 0.24, H - 0.59, 0.1, 6, rgb(0.05f, 0.05f, 0.05f));
    for (double y = 0.95; y < H - 0.7; y += 0.07) c.rect(0.55, y, W - 0.55, y + 0.03, rgb(0.15f, 0.15f, 0.15f));
  }
  c.noise_all(0.8, 0.04f, 2, static_cast<std::uint32_t>(r.next()));
}

void paint_bench_face(Canvas& c, int face) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.12f, 0.12f, 0.13f));
  const Colour wood_colour = rgb(0.55f, 0.38f, 0.22f);
  if (face == 5) {
    for (double y = 0.02; y < H; y += 0.12) wood(c, 0, y, W, std::min(H, y + 0.09), wood_colour, false);
  } else {
    wood(c, 0, 0.02, W, 0.14, wood_colour, false);
    c.rect(0.1, 0.14, 0.18, H, rgb(0.1f, 0.1f, 0.1f));
    c.rect(W - 0.18, 0.14, W - 0.1, H, rgb(0.1f, 0.1f, 0.1f));
  }
}

void paint_planter_face(Canvas& c, int face) {
  const double W = c.width_m(), H = c.height_m();
  if (face == 5) {
    c.fill(rgb(0.25f, 0.18f, 0.12f));
    foliage(c, 0, 0, W, H, 0.12);
    c.frame(0, 0, W, H, 0.08, rgb(0.6f, 0.58f, 0.55f));
  } else {
    blocks(c, 0, 0, W, H, rgb(0.6f, 0.58f, 0.55f), rgb(0.4f, 0.39f, 0.37f), 0.4, 0.2, 0.01, 0.5, 0.08f);
    foliage(c, 0, 0, W, 0.25, 0.07);
    c.bottom_grime(0.3, 0.3f);
  }
  weathering(c, 0.2f);
}

void paint_bin_face(Canvas& c, int face) {
  const double W = c.width_m(), H = c.height_m();
  c.fill(rgb(0.12f, 0.28f, 0.16f));
  if (face != 5) {
    c.rect(0, 0.1, W, 0.25, rgb(0.05f, 0.05f, 0.05f));
    c.rect(0.08, 0.35, W - 0.08, 0.6, rgb(0.9f, 0.85f, 0.2f));
    c.text(0.1, 0.4, 0.12, 3, rgb(0.05f, 0.05f, 0.05f));
    for (double x = 0.05; x < W; x += 0.1) c.rect(x, 0.65, x + 0.03, H - 0.05, rgb(0.08f, 0.2f, 0.11f));
  }
  weathering(c, 0.2f);
}

void paint_fountain_face(Canvas& c, int face) {
  const double W = c.width_m(), H = c.height_m();
  if (face == 5) {
    c.fill(rgb(0.2f, 0.35f, 0.45f));
    c.noise_all(0.4, 0.25f, 4, static_cast<std::uint32_t>(c.rng().next()));
    for (int k = 0; k < 60; ++k) {
      c.ring(c.rng().uniform(0.5, W - 0.5), c.rng().uniform(0.5, H - 0.5), c.rng().uniform(0.1, 0.4), c.rng().uniform(0.05, 0.09), rgb(0.5f, 0.65f, 0.72f));
    }
    blocks(c, 0, 0, W, 0.4, rgb(0.75f, 0.72f, 0.65f), rgb(0.5f, 0.48f, 0.45f), 0.8, 0.4, 0.01, 0, 0.08f);
    blocks(c, 0, H - 0.4, W, H, rgb(0.75f, 0.72f, 0.65f), rgb(0.5f, 0.48f, 0.45f), 0.8, 0.4, 0.01, 0, 0.08f);
    blocks(c, 0, 0, 0.4, H, rgb(0.75f, 0.72f, 0.65f), rgb(0.5f, 0.48f, 0.45f), 0.4, 0.8, 0.01, 0, 0.08f);
    blocks(c, W - 0.4, 0, W, H, rgb(0.75f, 0.72f, 0.65f), rgb(0.5f, 0.48f, 0.45f), 0.4, 0.8, 0.01, 0, 0.08f);
  } else {
    blocks(c, 0, 0, W, H, rgb(0.75f, 0.72f, 0.65f), rgb(0.5f, 0.48f, 0.45f), 0.8, 0.3, 0.012, 0.5, 0.08f);
    c.rect(0, 0, W, 0.08, rgb(0.85f, 0.82f, 0.76f));
  }
  weathering(c, 0.2f);
}

void paint_monument_face(Canvas& c, int face) {
  const double W = c.width_m(), H = c.height_m();
  const Colour stone = rgb(0.55f, 0.53f, 0.5f);
  blocks(c, 0, 0, W, H, stone, scale(stone, 0.7f), W / 2, 0.6, 0.012, 0.5, 0.06f);
  if (face != 5 && H > 2) {
    c.rect(0.1 * W, H - 1.9, 0.9 * W, H - 1.1, rgb(0.55f, 0.42f, 0.2f));
    c.paragraph(0.15 * W, H - 1.8, 0.85 * W, H - 1.2, 0.07, rgb(0.2f, 0.15f, 0.05f));
    c.rect(0, 0, W, 0.4, scale(stone, 1.2f));
    c.ring(0.5 * W, 1.2, 0.3 * W, 0.25 * W, scale(stone, 0.6f));
  }
  weathering(c, 0.25f);
}

}  // namespace geomloss::synthetic::street_textures
