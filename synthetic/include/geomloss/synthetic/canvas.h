// A canvas on which the procedural textures are painted, in metres. Canvas coordinates are
// x to the right and y down from the top edge, both in metres on the surface; the texel
// grid is width() x height() with texel (i, j) covering [i, i + 1) x [j, j + 1) / scale.
// Values are linear floats in [0, 1] (display values: the renderer applies no further
// transfer curve). Shapes are anti-aliased by exact area coverage (rectangles) or a
// one-texel ramp (circles).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "geomloss/synthetic/random.h"

namespace geomloss::synthetic {

using Colour = std::array<float, 3>;

inline Colour rgb(float r, float g, float b) { return {r, g, b}; }
inline Colour scale(const Colour& c, float s) { return {c[0] * s, c[1] * s, c[2] * s}; }
inline Colour mix(const Colour& a, const Colour& b, float t) {
  return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t};
}

class Canvas {
 public:
  // A canvas of width_m x height_m metres at `texels_per_metre` (rounded up to whole texels,
  // at least 2 x 2). `seed` seeds rng() and is available to painters as seed().
  Canvas(double width_m, double height_m, double texels_per_metre, std::uint64_t seed);

  int width() const { return width_; }
  int height() const { return height_; }
  double width_m() const { return width_m_; }
  double height_m() const { return height_m_; }
  double scale_x() const { return scale_x_; }  // texels per metre along x (>= requested)
  double scale_y() const { return scale_y_; }
  std::uint64_t seed() const { return seed_; }
  Rng& rng() { return rng_; }

  float* texel(int i, int j) { return &data_[(static_cast<std::size_t>(j) * width_ + i) * 3]; }
  const float* texel(int i, int j) const {
    return &data_[(static_cast<std::size_t>(j) * width_ + i) * 3];
  }
  const std::vector<float>& data() const { return data_; }

  void fill(const Colour& c);
  // Axis-aligned rectangle [x0, x1] x [y0, y1] (metres), blended with opacity alpha.
  void rect(double x0, double y0, double x1, double y1, const Colour& c, float alpha = 1.0f);
  // Rectangle outline of line width w (inside the rectangle).
  void frame(double x0, double y0, double x1, double y1, double w, const Colour& c);
  void circle(double cx, double cy, double r, const Colour& c, float alpha = 1.0f);
  void ring(double cx, double cy, double r_outer, double r_inner, const Colour& c);
  // Vertical gradient inside the rectangle from `top` to `bottom`.
  void gradient(double x0, double y0, double x1, double y1, const Colour& top, const Colour& bottom);
  // Multiplies the rectangle's texels by 1 + amount * (2 fbm - 1): brightness variation
  // with features `scale_m` across and `octaves` finer octaves.
  void noise(double x0, double y0, double x1, double y1, double scale_m, float amount, int octaves,
             std::uint32_t seed);
  void noise_all(double scale_m, float amount, int octaves, std::uint32_t seed) {
    noise(0, 0, width_m_, height_m_, scale_m, amount, octaves, seed);
  }
  // Per-channel colour variation (a stain of colour `tint` where the noise is high).
  void stain(double x0, double y0, double x1, double y1, double scale_m, const Colour& tint,
             float strength, std::uint32_t seed);
  // Darkens by `amount` towards the bottom over the lowest `height_m` metres (grime, or a
  // baked-in ambient-occlusion of the ground).
  void bottom_grime(double height_m, float amount);
  // A row of `n` glyph-like characters (random strokes in a 3 x 5 cell grid) of height h,
  // starting at (x, y) (top left): reads as text at a distance and is full of corners.
  // Returns the x just after the last glyph.
  double text(double x, double y, double h, int n, const Colour& c);
  // Fills the rectangle with lines of text of height h, up to the rectangle.
  void paragraph(double x0, double y0, double x1, double y1, double h, const Colour& c);
  // A poster: background, bold shapes, a title and paragraphs, a thin border.
  void poster(double x0, double y0, double x1, double y1);

 private:
  // The texels of the rectangle [x0, x1) x [y0, y1) (metres), clipped to the canvas.
  struct TexelRange {
    int i0, i1, j0, j1;
  };
  TexelRange texel_range(double x0, double y0, double x1, double y1) const;
  // fn(texel, x, y) for every texel of the rectangle, (x, y) its centre in metres.
  template <typename Fn>
  void for_each_texel(double x0, double y0, double x1, double y1, Fn&& fn) {
    const TexelRange r = texel_range(x0, y0, x1, y1);
    for (int j = r.j0; j < r.j1; ++j) {
      const auto y = static_cast<float>((j + 0.5) / scale_y_);
      for (int i = r.i0; i < r.i1; ++i) fn(texel(i, j), static_cast<float>((i + 0.5) / scale_x_), y);
    }
  }

  int width_, height_;
  double width_m_, height_m_, scale_x_, scale_y_;
  std::uint64_t seed_;
  Rng rng_;
  std::vector<float> data_;
};

}  // namespace geomloss::synthetic
