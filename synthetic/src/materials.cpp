#include "materials.h"

#include <algorithm>
#include <cmath>

namespace geomloss::synthetic::materials {
namespace {

inline float clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

struct TexelRange {
  int i0, i1, j0, j1;
};

TexelRange range(const Canvas& c, double x0, double y0, double x1, double y1) {
  TexelRange r;
  r.i0 = std::max(0, static_cast<int>(std::floor(x0 * c.scale_x())));
  r.i1 = std::min(c.width(), static_cast<int>(std::ceil(x1 * c.scale_x())));
  r.j0 = std::max(0, static_cast<int>(std::floor(y0 * c.scale_y())));
  r.j1 = std::min(c.height(), static_cast<int>(std::ceil(y1 * c.scale_y())));
  return r;
}

// Coverage of a joint line of width w centred at multiples of `period` (offset by w / 2), for
// a texel of size px at coordinate x.
inline float joint_coverage(double x, double period, double w, double px) {
  double m = std::fmod(x - 0.5 * w, period);
  if (m < 0) m += period;
  if (m > 0.5 * period) m -= period;
  return clamp01(static_cast<float>((0.5 * w - std::abs(m)) / px + 0.5));
}

inline void put(float* t, const Colour& c) {
  t[0] = c[0];
  t[1] = c[1];
  t[2] = c[2];
}

}  // namespace

float cell_hash(int i, int j, std::uint32_t seed) {
  std::uint32_t h = static_cast<std::uint32_t>(i) * 0x9e3779b1u ^ static_cast<std::uint32_t>(j) * 0x85ebca77u ^
                    (seed + 0x27d4eb2fu) * 0xc2b2ae3du;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

void bricks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& brick, const Colour& mortar,
            double brick_w, double brick_h, double joint, float variation) {
  const auto seed = static_cast<std::uint32_t>(c.rng().next());
  const TexelRange r = range(c, x0, y0, x1, y1);
  const double px = 1.0 / c.scale_x();
  for (int j = r.j0; j < r.j1; ++j) {
    const double y = (j + 0.5) / c.scale_y() - y0;
    const int row = static_cast<int>(std::floor(y / brick_h));
    const double shift = (row & 1) ? 0.5 * brick_w : 0.0;
    const float cy = joint_coverage(y, brick_h, joint, px);
    for (int i = r.i0; i < r.i1; ++i) {
      const double x = (i + 0.5) / c.scale_x() - x0 + shift;
      const int col = static_cast<int>(std::floor(x / brick_w));
      const float cx = joint_coverage(x, brick_w, joint, px);
      const float h = cell_hash(col, row, seed);
      const float h2 = cell_hash(col, row, seed + 7);
      const float tone = 1.0f + variation * (2.0f * h - 1.0f);
      Colour b = {brick[0] * tone * (1.0f + 0.08f * (h2 - 0.5f)), brick[1] * tone, brick[2] * tone * (1.0f - 0.08f * (h2 - 0.5f))};
      if (h2 > 0.93f) b = scale(b, 0.7f);  // an occasional burnt brick
      const float m = std::max(cx, cy);
      put(c.texel(i, j), mix(b, mortar, m));
    }
  }
}

void blocks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& stone, const Colour& joint_colour,
            double block_w, double block_h, double joint, double stagger, float variation) {
  const auto seed = static_cast<std::uint32_t>(c.rng().next());
  const TexelRange r = range(c, x0, y0, x1, y1);
  const double px = 1.0 / c.scale_x();
  for (int j = r.j0; j < r.j1; ++j) {
    const double y = (j + 0.5) / c.scale_y() - y0;
    const int row = static_cast<int>(std::floor(y / block_h));
    const double shift = (row & 1) ? stagger * block_w : 0.0;
    const float cy = joint_coverage(y, block_h, joint, px);
    for (int i = r.i0; i < r.i1; ++i) {
      const double x = (i + 0.5) / c.scale_x() - x0 + shift;
      const int col = static_cast<int>(std::floor(x / block_w));
      const float cx = joint_coverage(x, block_w, joint, px);
      const float h = cell_hash(col, row, seed);
      const float tone = 1.0f + variation * (2.0f * h - 1.0f);
      const float m = std::max(cx, cy);
      put(c.texel(i, j), mix(scale(stone, tone), joint_colour, m));
    }
  }
}

void planks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& wood_colour, double plank_h,
            double min_len, double max_len) {
  Rng& rng = c.rng();
  for (double y = y0; y < y1; y += plank_h) {
    double x = x0 - rng.uniform(0, max_len);
    while (x < x1) {
      const double len = rng.uniform(min_len, max_len);
      const float tone = static_cast<float>(rng.uniform(0.8, 1.15));
      wood(c, std::max(x, x0), y, std::min(x + len, x1), std::min(y + plank_h, y1), scale(wood_colour, tone), false);
      c.rect(x, y, x + 0.004, y + plank_h, scale(wood_colour, 0.45f));
      x += len;
    }
    c.rect(x0, y, x1, y + 0.004, scale(wood_colour, 0.45f));
  }
}

void wood(Canvas& c, double x0, double y0, double x1, double y1, const Colour& base, bool vertical) {
  const auto seed = static_cast<std::uint32_t>(c.rng().next());
  const TexelRange r = range(c, x0, y0, x1, y1);
  for (int j = r.j0; j < r.j1; ++j) {
    for (int i = r.i0; i < r.i1; ++i) {
      const auto x = static_cast<float>((i + 0.5) / c.scale_x());
      const auto y = static_cast<float>((j + 0.5) / c.scale_y());
      const float a = vertical ? y : x, b = vertical ? x : y;
      // Streaks: stretched noise, plus rings.
      const float n = fbm(a * 2.0f, b * 40.0f, 1.0f, 3, seed);
      const float ring = 0.5f + 0.5f * std::sin(b * 90.0f + 6.0f * n);
      const float tone = 0.82f + 0.22f * n + 0.08f * ring;
      put(c.texel(i, j), scale(base, tone));
    }
  }
}

void window(Canvas& c, double x0, double y0, double x1, double y1, const Colour& frame_colour, bool sill) {
  Rng& rng = c.rng();
  const double w = x1 - x0, h = y1 - y0;
  const double fw = std::max(0.05, 0.06 * std::min(w, h));
  if (rng.chance(0.5)) c.rect(x0 - 0.08, y0 - 0.18, x1 + 0.08, y0, rgb(0.82f, 0.8f, 0.74f));  // lintel
  c.rect(x0, y0, x1, y1, frame_colour);
  const double gx0 = x0 + fw, gx1 = x1 - fw, gy0 = y0 + fw, gy1 = y1 - fw;
  const float tint = static_cast<float>(rng.uniform(0.85, 1.1));
  c.gradient(gx0, gy0, gx1, gy1, rgb(0.50f * tint, 0.58f * tint, 0.68f), rgb(0.10f, 0.12f, 0.16f * tint));
  const double inside = rng.uniform();
  if (inside < 0.4) {
    // Curtains, folds as stripes.
    const Colour cc = mix(random_plaster_colour(rng), random_paint_colour(rng), static_cast<float>(rng.uniform(0, 0.6)));
    const double cw = rng.uniform(0.15, 0.35) * (gx1 - gx0);
    for (int side = 0; side < 2; ++side) {
      const double a0 = side == 0 ? gx0 : gx1 - cw, a1 = side == 0 ? gx0 + cw : gx1;
      c.rect(a0, gy0, a1, gy1, cc);
      const int folds = std::max(2, static_cast<int>((a1 - a0) / 0.08));
      for (int k = 0; k < folds; k += 2) {
        const double f0 = a0 + k * (a1 - a0) / folds;
        c.rect(f0, gy0, f0 + (a1 - a0) / folds, gy1, scale(cc, 0.8f), 0.7f);
      }
    }
  } else if (inside < 0.65) {
    // Blinds pulled part way down.
    const double bh = rng.uniform(0.2, 0.75) * (gy1 - gy0);
    const Colour bc = rng.chance(0.5) ? rgb(0.9f, 0.88f, 0.82f) : random_plaster_colour(rng);
    c.rect(gx0, gy0, gx1, gy0 + bh, bc);
    for (double y = gy0; y < gy0 + bh; y += 0.035) c.rect(gx0, y, gx1, y + 0.008, scale(bc, 0.7f));
  } else if (inside < 0.75) {
    c.circle(rng.uniform(gx0, gx1), gy0 + 0.3 * (gy1 - gy0), 0.08, rgb(1.0f, 0.85f, 0.5f));  // a lamp
  }
  // A reflection streak.
  if (rng.chance(0.5)) {
    const double a = rng.uniform(gx0, gx1);
    c.rect(a, gy0, std::min(gx1, a + 0.12 * w), gy1, rgb(0.9f, 0.92f, 0.95f), 0.18f);
  }
  // Mullion and transom.
  const double mw = 0.6 * fw;
  if (w > 0.7) c.rect(0.5 * (x0 + x1) - 0.5 * mw, gy0, 0.5 * (x0 + x1) + 0.5 * mw, gy1, frame_colour);
  if (h > 1.0) c.rect(gx0, gy0 + 0.3 * (gy1 - gy0), gx1, gy0 + 0.3 * (gy1 - gy0) + mw, frame_colour);
  if (sill) c.rect(x0 - 0.06, y1, x1 + 0.06, y1 + 0.07, rgb(0.78f, 0.76f, 0.7f));
}

void door(Canvas& c, double x0, double y0, double x1, double y1, const Colour& colour) {
  Rng& rng = c.rng();
  const double w = x1 - x0, h = y1 - y0;
  c.rect(x0 - 0.08, y0 - 0.08, x1 + 0.08, y1, scale(colour, 0.6f));
  c.rect(x0, y0, x1, y1, colour);
  const bool glass = rng.chance(0.5);
  const int rows = glass ? 2 : 3;
  const double m = 0.12 * w, pw = (w - 3 * m) / 2;
  for (int r = 0; r < rows; ++r) {
    const double py0 = y0 + m + r * (h - 2 * m) / rows, py1 = py0 + (h - 2 * m) / rows - m;
    for (int k = 0; k < 2; ++k) {
      const double px0 = x0 + m + k * (pw + m), px1 = px0 + pw;
      if (glass && r == 0) {
        c.gradient(px0, py0, px1, py1, rgb(0.45f, 0.5f, 0.58f), rgb(0.12f, 0.13f, 0.16f));
      } else {
        c.frame(px0, py0, px1, py1, 0.025, scale(colour, 0.7f));
        c.rect(px0 + 0.025, py0 + 0.025, px1 - 0.025, py0 + 0.04, scale(colour, 1.2f));
      }
    }
  }
  c.circle(x1 - 0.1 * w, y0 + 0.55 * h, 0.035, rgb(0.75f, 0.62f, 0.25f));
  c.rect(x1 - 0.13 * w, y0 + 0.6 * h, x1 - 0.07 * w, y0 + 0.64 * h, rgb(0.2f, 0.2f, 0.2f));
}

void sign(Canvas& c, double x0, double y0, double x1, double y1, const Colour& board, const Colour& letters) {
  const double h = y1 - y0;
  c.rect(x0, y0, x1, y1, board);
  c.frame(x0, y0, x1, y1, 0.06 * h, scale(board, 0.6f));
  const double lh = 0.55 * h;
  const int n = std::max(1, static_cast<int>((x1 - x0 - 0.4 * h) / (0.9 * lh)));
  const int used = std::max(1, n - c.rng().below(std::max(1, n / 3)));
  const double start = x0 + 0.5 * ((x1 - x0) - used * 0.9 * lh);
  c.text(start, y0 + 0.22 * h, lh, used, letters);
}

void picture(Canvas& c, double x0, double y0, double x1, double y1) {
  Rng& rng = c.rng();
  const double w = x1 - x0, h = y1 - y0;
  const Colour frames[] = {rgb(0.1f, 0.08f, 0.06f), rgb(0.55f, 0.42f, 0.15f), rgb(0.9f, 0.9f, 0.88f),
                           rgb(0.35f, 0.22f, 0.12f)};
  c.rect(x0, y0, x1, y1, frames[rng.below(4)]);
  const double f = 0.05 * std::min(w, h);
  c.rect(x0 + f, y0 + f, x1 - f, y1 - f, rgb(0.93f, 0.92f, 0.88f));
  const double m = f * (rng.chance(0.5) ? 2.2 : 1.0);
  const double ix0 = x0 + m, iy0 = y0 + m, ix1 = x1 - m, iy1 = y1 - m;
  const double horizon = iy0 + rng.uniform(0.35, 0.65) * (iy1 - iy0);
  c.gradient(ix0, iy0, ix1, horizon, rgb(0.45f, 0.6f, 0.85f), rgb(0.85f, 0.8f, 0.7f));
  c.gradient(ix0, horizon, ix1, iy1, rgb(0.3f, 0.45f, 0.2f), rgb(0.2f, 0.25f, 0.12f));
  const int blobs = 3 + rng.below(6);
  for (int k = 0; k < blobs; ++k) {
    c.circle(rng.uniform(ix0, ix1), rng.uniform(iy0, iy1), rng.uniform(0.03, 0.15) * (ix1 - ix0),
             random_paint_colour(rng), 0.85f);
  }
  c.noise(ix0, iy0, ix1, iy1, 0.2 * (ix1 - ix0), 0.2f, 3, static_cast<std::uint32_t>(rng.next()));
}

void foliage(Canvas& c, double x0, double y0, double x1, double y1, double blob_r) {
  Rng& rng = c.rng();
  const double area = (x1 - x0) * (y1 - y0);
  const int n = static_cast<int>(3.0 * area / (blob_r * blob_r)) + 4;
  for (int k = 0; k < n; ++k) {
    const float g = static_cast<float>(rng.uniform(0.5, 1.1));
    const Colour leaf = rng.chance(0.15) ? rgb(0.75f * g, 0.3f * g, 0.35f * g) : rgb(0.18f * g, 0.42f * g, 0.12f * g);
    const double r = blob_r * rng.uniform(0.4, 1.1);
    c.circle(rng.uniform(x0 + r, x1 - r), rng.uniform(y0 + r, y1 - r), r, leaf, 0.9f);
  }
}

void weathering(Canvas& c, float amount) {
  Rng& rng = c.rng();
  c.noise_all(3.0, 0.5f * amount, 2, static_cast<std::uint32_t>(rng.next()));
  c.noise_all(0.35, 0.45f * amount, 2, static_cast<std::uint32_t>(rng.next()));
  const auto seed = static_cast<std::uint32_t>(rng.next());
  for (int j = 0; j < c.height(); ++j) {
    for (int i = 0; i < c.width(); ++i) {
      const float m = 1.0f + 0.35f * amount * (2.0f * cell_hash(i, j, seed) - 1.0f);
      float* t = c.texel(i, j);
      t[0] *= m;
      t[1] *= m;
      t[2] *= m;
    }
  }
}

Colour random_brick_colour(Rng& r) {
  const Colour options[] = {rgb(0.56f, 0.26f, 0.18f), rgb(0.46f, 0.28f, 0.20f), rgb(0.72f, 0.60f, 0.42f),
                            rgb(0.52f, 0.48f, 0.44f), rgb(0.62f, 0.33f, 0.22f)};
  const Colour& c = options[r.below(5)];
  const float j = static_cast<float>(r.uniform(0.9, 1.1));
  return scale(c, j);
}

Colour random_plaster_colour(Rng& r) {
  const Colour options[] = {rgb(0.88f, 0.84f, 0.74f), rgb(0.90f, 0.90f, 0.87f), rgb(0.86f, 0.70f, 0.48f),
                            rgb(0.72f, 0.78f, 0.84f), rgb(0.88f, 0.73f, 0.70f), rgb(0.74f, 0.79f, 0.67f),
                            rgb(0.80f, 0.78f, 0.72f)};
  const Colour& c = options[r.below(7)];
  const float j = static_cast<float>(r.uniform(0.93, 1.05));
  return scale(c, j);
}

Colour random_paint_colour(Rng& r) {
  const Colour options[] = {rgb(0.62f, 0.10f, 0.10f), rgb(0.10f, 0.35f, 0.20f), rgb(0.12f, 0.20f, 0.45f),
                            rgb(0.08f, 0.08f, 0.09f), rgb(0.85f, 0.65f, 0.12f), rgb(0.40f, 0.22f, 0.12f),
                            rgb(0.20f, 0.50f, 0.55f), rgb(0.50f, 0.15f, 0.35f)};
  return options[r.below(8)];
}

}  // namespace geomloss::synthetic::materials
