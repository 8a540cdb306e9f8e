#include "geomloss/synthetic/canvas.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace geomloss::synthetic {
namespace {

inline float clamp01(float v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

inline void blend(float* t, const Colour& c, float a) {
  t[0] += (c[0] - t[0]) * a;
  t[1] += (c[1] - t[1]) * a;
  t[2] += (c[2] - t[2]) * a;
}

}  // namespace

Canvas::Canvas(double width_m, double height_m, double texels_per_metre, std::uint64_t seed)
    : width_m_(width_m), height_m_(height_m), seed_(seed), rng_(seed) {
  if (!(width_m > 0) || !(height_m > 0) || !(texels_per_metre > 0)) {
    throw std::invalid_argument("Canvas: size " + std::to_string(width_m) + " x " +
                                std::to_string(height_m) + " m at " + std::to_string(texels_per_metre) +
                                " texels/m is not positive");
  }
  width_ = std::max(2, static_cast<int>(std::ceil(width_m * texels_per_metre - 1e-9)));
  height_ = std::max(2, static_cast<int>(std::ceil(height_m * texels_per_metre - 1e-9)));
  if (static_cast<double>(width_) * height_ > 64.0 * 1024 * 1024) {
    throw std::invalid_argument("Canvas: " + std::to_string(width_) + " x " + std::to_string(height_) +
                                " texels is more than 64 Mi texels");
  }
  scale_x_ = width_ / width_m;
  scale_y_ = height_ / height_m;
  data_.assign(static_cast<std::size_t>(width_) * height_ * 3, 0.5f);
}

void Canvas::fill(const Colour& c) {
  for (std::size_t i = 0; i < data_.size(); i += 3) {
    data_[i] = c[0];
    data_[i + 1] = c[1];
    data_[i + 2] = c[2];
  }
}

void Canvas::rect(double x0, double y0, double x1, double y1, const Colour& c, float alpha) {
  if (x1 < x0) std::swap(x0, x1);
  if (y1 < y0) std::swap(y0, y1);
  const double X0 = std::max(0.0, x0 * scale_x_), X1 = std::min<double>(width_, x1 * scale_x_);
  const double Y0 = std::max(0.0, y0 * scale_y_), Y1 = std::min<double>(height_, y1 * scale_y_);
  if (X1 <= X0 || Y1 <= Y0) return;
  const int i0 = static_cast<int>(std::floor(X0)), i1 = static_cast<int>(std::ceil(X1));
  const int j0 = static_cast<int>(std::floor(Y0)), j1 = static_cast<int>(std::ceil(Y1));
  for (int j = j0; j < j1; ++j) {
    const double cy = std::min<double>(j + 1, Y1) - std::max<double>(j, Y0);
    for (int i = i0; i < i1; ++i) {
      const double cx = std::min<double>(i + 1, X1) - std::max<double>(i, X0);
      blend(texel(i, j), c, static_cast<float>(alpha * cx * cy));
    }
  }
}

void Canvas::frame(double x0, double y0, double x1, double y1, double w, const Colour& c) {
  rect(x0, y0, x1, y0 + w, c);
  rect(x0, y1 - w, x1, y1, c);
  rect(x0, y0 + w, x0 + w, y1 - w, c);
  rect(x1 - w, y0 + w, x1, y1 - w, c);
}

void Canvas::circle(double cx, double cy, double r, const Colour& c, float alpha) {
  const int i0 = std::max(0, static_cast<int>(std::floor((cx - r) * scale_x_)) - 1);
  const int i1 = std::min(width_, static_cast<int>(std::ceil((cx + r) * scale_x_)) + 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((cy - r) * scale_y_)) - 1);
  const int j1 = std::min(height_, static_cast<int>(std::ceil((cy + r) * scale_y_)) + 1);
  const double rt = r * scale_x_;
  for (int j = j0; j < j1; ++j) {
    const double dy = ((j + 0.5) / scale_y_ - cy) * scale_x_;
    for (int i = i0; i < i1; ++i) {
      const double dx = (i + 0.5) - cx * scale_x_;
      const double d = std::sqrt(dx * dx + dy * dy);
      const float cov = clamp01(static_cast<float>(rt - d + 0.5));
      if (cov > 0) blend(texel(i, j), c, alpha * cov);
    }
  }
}

void Canvas::ring(double cx, double cy, double r_outer, double r_inner, const Colour& c) {
  const int i0 = std::max(0, static_cast<int>(std::floor((cx - r_outer) * scale_x_)) - 1);
  const int i1 = std::min(width_, static_cast<int>(std::ceil((cx + r_outer) * scale_x_)) + 1);
  const int j0 = std::max(0, static_cast<int>(std::floor((cy - r_outer) * scale_y_)) - 1);
  const int j1 = std::min(height_, static_cast<int>(std::ceil((cy + r_outer) * scale_y_)) + 1);
  const double ro = r_outer * scale_x_, ri = r_inner * scale_x_;
  for (int j = j0; j < j1; ++j) {
    const double dy = ((j + 0.5) / scale_y_ - cy) * scale_x_;
    for (int i = i0; i < i1; ++i) {
      const double dx = (i + 0.5) - cx * scale_x_;
      const double d = std::sqrt(dx * dx + dy * dy);
      const float cov = clamp01(static_cast<float>(ro - d + 0.5)) * clamp01(static_cast<float>(d - ri + 0.5));
      if (cov > 0) blend(texel(i, j), c, cov);
    }
  }
}

Canvas::TexelRange Canvas::texel_range(double x0, double y0, double x1, double y1) const {
  return {std::max(0, static_cast<int>(std::floor(x0 * scale_x_))),
          std::min(width_, static_cast<int>(std::ceil(x1 * scale_x_))),
          std::max(0, static_cast<int>(std::floor(y0 * scale_y_))),
          std::min(height_, static_cast<int>(std::ceil(y1 * scale_y_)))};
}

void Canvas::gradient(double x0, double y0, double x1, double y1, const Colour& top, const Colour& bottom) {
  const TexelRange r = texel_range(x0, y0, x1, y1);
  const double h = std::max(1e-9, y1 - y0);
  for (int j = r.j0; j < r.j1; ++j) {
    const float t = clamp01(static_cast<float>(((j + 0.5) / scale_y_ - y0) / h));
    const Colour c = mix(top, bottom, t);
    for (int i = r.i0; i < r.i1; ++i) {
      float* p = texel(i, j);
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
  }
}

void Canvas::noise(double x0, double y0, double x1, double y1, double scale_m, float amount, int octaves,
                   std::uint32_t seed) {
  const auto sc = static_cast<float>(scale_m);
  for_each_texel(x0, y0, x1, y1, [&](float* p, float x, float y) {
    const float m = 1.0f + amount * (2.0f * fbm(x, y, sc, octaves, seed) - 1.0f);
    p[0] *= m;
    p[1] *= m;
    p[2] *= m;
  });
}

void Canvas::stain(double x0, double y0, double x1, double y1, double scale_m, const Colour& tint,
                   float strength, std::uint32_t seed) {
  const auto sc = static_cast<float>(scale_m);
  for_each_texel(x0, y0, x1, y1, [&](float* p, float x, float y) {
    const float t = clamp01((fbm(x, y, sc, 3, seed) - 0.55f) * 5.0f) * strength;
    if (t > 0) blend(p, tint, t);
  });
}

void Canvas::bottom_grime(double h, float amount) {
  const double start = height_m_ - h;
  for (int j = 0; j < height_; ++j) {
    const double y = (j + 0.5) / scale_y_;
    if (y < start) continue;
    const auto f = static_cast<float>((y - start) / h);
    const float m = 1.0f - amount * f * f;
    for (int i = 0; i < width_; ++i) {
      float* p = texel(i, j);
      p[0] *= m;
      p[1] *= m;
      p[2] *= m;
    }
  }
}

double Canvas::text(double x, double y, double h, int n, const Colour& c) {
  const double w = 0.6 * h, t = h / 5.5;
  for (int k = 0; k < n; ++k) {
    // Strokes on a 3 x 5 cell grid: horizontals at rows 0, 2, 4 (full or half), verticals at
    // columns 0, 1, 2 (upper or lower half, or full).
    const int strokes = 2 + rng_.below(3);
    for (int s = 0; s < strokes; ++s) {
      if (rng_.chance(0.45)) {
        const int row = 2 * rng_.below(3);
        const int half = rng_.below(3);  // 0 full, 1 left, 2 right
        const double a0 = half == 2 ? x + 0.5 * w : x;
        const double a1 = half == 1 ? x + 0.5 * w + t * 0.5 : x + w;
        const double yy = y + row * (h - t) / 4.0;
        rect(a0, yy, a1, yy + t, c);
      } else {
        const int col = rng_.below(3);
        const int part = rng_.below(3);  // 0 full, 1 upper, 2 lower
        const double xx = x + col * (w - t) / 2.0;
        const double b0 = part == 2 ? y + 0.5 * h - 0.5 * t : y;
        const double b1 = part == 1 ? y + 0.5 * h + 0.5 * t : y + h;
        rect(xx, b0, xx + t, b1, c);
      }
    }
    x += w + 0.3 * h;
  }
  return x;
}

void Canvas::paragraph(double x0, double y0, double x1, double y1, double h, const Colour& c) {
  for (double y = y0; y + h <= y1; y += 1.7 * h) {
    double x = x0 + (rng_.chance(0.3) ? 2.0 * h : 0.0);
    const double line_end = x1 - (rng_.chance(0.3) ? rng_.uniform(0.0, 0.5) * (x1 - x0) : 0.0);
    while (true) {
      const int n = 2 + rng_.below(7);
      if (x + n * 0.9 * h > line_end) break;
      x = text(x, y, h, n, c) + 0.6 * h;
    }
  }
}

void Canvas::poster(double x0, double y0, double x1, double y1) {
  Rng& r = rng_;
  const double w = x1 - x0, h = y1 - y0;
  const Colour palette[] = {rgb(0.85f, 0.15f, 0.12f), rgb(0.95f, 0.75f, 0.10f), rgb(0.10f, 0.35f, 0.75f),
                            rgb(0.10f, 0.55f, 0.30f), rgb(0.95f, 0.93f, 0.88f), rgb(0.08f, 0.08f, 0.10f),
                            rgb(0.90f, 0.45f, 0.10f), rgb(0.55f, 0.20f, 0.55f), rgb(0.30f, 0.75f, 0.85f)};
  const int np = sizeof(palette) / sizeof(palette[0]);
  const int bg = r.below(np);
  int fg = r.below(np);
  if (fg == bg) fg = (fg + 3) % np;
  int ac = r.below(np);
  if (ac == bg || ac == fg) ac = (bg + fg + 1) % np;
  if (ac == bg || ac == fg) ac = (ac + 1) % np;
  rect(x0, y0, x1, y1, palette[bg]);
  // Bold shapes.
  const int shapes = 1 + r.below(3);
  for (int s = 0; s < shapes; ++s) {
    const Colour& c = palette[s % 2 ? ac : fg];
    const int kind = r.below(4);
    if (kind == 0) {
      circle(x0 + r.uniform(0.2, 0.8) * w, y0 + r.uniform(0.25, 0.65) * h, r.uniform(0.12, 0.3) * w, c);
    } else if (kind == 1) {
      const double a = r.uniform(0.05, 0.5) * w, b = r.uniform(0.1, 0.5) * h;
      const double ax = x0 + r.uniform(0.05, 0.95 - a / w) * w, ay = y0 + r.uniform(0.1, 0.9 - b / h) * h;
      rect(ax, ay, ax + a, ay + b, c);
    } else if (kind == 2) {
      const int n = 3 + r.below(5);
      const double sy = y0 + r.uniform(0.2, 0.5) * h, sh = r.uniform(0.15, 0.35) * h;
      for (int k = 0; k < n; ++k) {
        const double a = x0 + (k + 0.15) * w / n;
        rect(a, sy, a + 0.55 * w / n, sy + sh, c);
      }
    } else {
      // A "photo": coloured noise blobs inside a frame.
      const double px0 = x0 + 0.1 * w, px1 = x1 - 0.1 * w;
      const double py0 = y0 + r.uniform(0.15, 0.3) * h, py1 = py0 + 0.4 * h;
      gradient(px0, py0, px1, py1, palette[r.below(np)], palette[r.below(np)]);
      const int blobs = 3 + r.below(5);
      for (int k = 0; k < blobs; ++k) {
        circle(r.uniform(px0, px1), r.uniform(py0, py1), r.uniform(0.03, 0.12) * w, palette[r.below(np)], 0.8f);
      }
      rect(px0, py0, px1, py0 + 0.01 * h, palette[fg]);
      noise(px0, py0, px1, py1, 0.15 * w, 0.25f, 3, static_cast<std::uint32_t>(r.next()));
    }
  }
  // Title and small print.
  const double th = r.uniform(0.06, 0.1) * h;
  text(x0 + 0.08 * w, y0 + 0.05 * h, th, std::max(2, static_cast<int>(0.84 * w / (0.9 * th))), palette[fg]);
  paragraph(x0 + 0.08 * w, y1 - 0.22 * h, x1 - 0.08 * w, y1 - 0.05 * h, 0.025 * h, palette[fg == 5 ? 4 : 5]);
  frame(x0, y0, x1, y1, 0.012 * std::min(w, h) + 0.003, rgb(0.92f, 0.92f, 0.9f));
}

}  // namespace geomloss::synthetic
