// A contact sheet: a grid of renders (and optional depth visualisations) in one PNG, so a
// person can look at what the generator makes.
#pragma once

#include <string>
#include <vector>

#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/types.h"

namespace geomloss::synthetic {

// The images in rows of `columns`, each cell scaled (nearest neighbour, by an integer factor
// >= 1) to at least `min_cell_width` pixels wide, separated by `gap` pixels of dark grey.
// Images of different sizes are placed top-left in their cells.
RgbImage contact_sheet(const std::vector<RgbImage>& images, int columns, int gap = 4,
                       int min_cell_width = 0);

// Inverse-depth false colour of a render's depth buffer (near = bright), sky black;
// occluder pixels tinted red.
RgbImage depth_preview(const Render& render);

// Draws a small cross at each (u, v) on a copy of `image` (to check observations by eye).
RgbImage mark_points(const RgbImage& image, const std::vector<Eigen::Vector2d>& uv,
                     const std::array<std::uint8_t, 3>& colour = {255, 40, 40});

// Writes an 8-bit RGB PNG (OpenCV). Throws std::runtime_error naming the path on failure.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace geomloss::synthetic
