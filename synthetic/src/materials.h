// Procedural materials shared by the presets. Every painter draws in canvas metres (x right,
// y down from the top edge) and takes its randomness from the canvas' generator, so a
// surface's texture depends only on the scene seed and the surface's index.
#pragma once

#include <cstdint>

#include "geomloss/synthetic/canvas.h"

namespace geomloss::synthetic::materials {

// A per-cell value in [0, 1) from integer cell coordinates.
float cell_hash(int i, int j, std::uint32_t seed);

// Running-bond bricks over the rectangle: brick_w x brick_h including a mortar joint of width
// `joint`; each brick's tone varies by +-variation.
void bricks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& brick, const Colour& mortar,
            double brick_w, double brick_h, double joint, float variation);
// Square or rectangular slabs / blocks on a grid (stagger 0 or 0.5), joint lines of width `joint`.
void blocks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& stone, const Colour& joint_colour,
            double block_w, double block_h, double joint, double stagger, float variation);
// Planks along x: rows of height plank_h, random lengths, wood grain.
void planks(Canvas& c, double x0, double y0, double x1, double y1, const Colour& wood, double plank_h,
            double min_len, double max_len);
// Wood grain on the rectangle (streaks along x, or along y when vertical).
void wood(Canvas& c, double x0, double y0, double x1, double y1, const Colour& base, bool vertical);
// A window: frame, glass reflecting the sky, mullions, random curtains or blinds, a sill.
void window(Canvas& c, double x0, double y0, double x1, double y1, const Colour& frame_colour, bool sill);
// A door with panels and a handle.
void door(Canvas& c, double x0, double y0, double x1, double y1, const Colour& colour);
// A sign board with large lettering.
void sign(Canvas& c, double x0, double y0, double x1, double y1, const Colour& board, const Colour& letters);
// A framed picture ("photo" of blobs and gradients).
void picture(Canvas& c, double x0, double y0, double x1, double y1);
// Green foliage blobs over the rectangle.
void foliage(Canvas& c, double x0, double y0, double x1, double y1, double blob_r);
// Fine noise at several scales: large soft variation, medium blotches, texel-level grain.
void weathering(Canvas& c, float amount);

Colour random_brick_colour(Rng& r);
Colour random_plaster_colour(Rng& r);
Colour random_paint_colour(Rng& r);  // saturated paint for doors, shutters, vans

}  // namespace geomloss::synthetic::materials
