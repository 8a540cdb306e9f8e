// The street preset's procedural textures (street.cpp lays out the surfaces they paint). Like
// the shared materials (materials.h) they draw in canvas metres and take their randomness
// from the canvas' generator. Painters of box faces take the face (box_face() in scene.h;
// 5 is the top).
#pragma once

#include "geomloss/synthetic/canvas.h"

namespace geomloss::synthetic::street_textures {

// The square's half extents, x along the street and y across it (presets.h): the ground's
// canvas covers all of it.
constexpr double kHalfX = 50, kHalfY = 25;

// A building's look, drawn once per building so that its facade and side walls match.
struct FacadeStyle {
  int base = 0;  // 0 brick, 1 plaster, 2 stone
  Colour wall{0.5f, 0.3f, 0.2f}, trim{0.85f, 0.82f, 0.75f}, frame{0.9f, 0.9f, 0.88f}, accent{0.1f, 0.3f, 0.2f};
  double ground_h = 4.0, floor_h = 3.2;
  double bay_w = 3.0, win_w = 1.2, win_h = 1.7;
  bool shop = true, shutters = false, balconies = false;
};

FacadeStyle random_style(Rng& r);

void paint_facade(Canvas& c, const FacadeStyle& s);
// A side wall or gable; `mural`: a gable above a lower neighbour, which may carry a mural.
void paint_side(Canvas& c, const FacadeStyle& s, bool mural);
// The whole square: pavements, kerbs, the road with its markings, manholes and litter.
void paint_ground(Canvas& c);

void paint_pillar_face(Canvas& c, const Colour& stone, bool poster);
void paint_posters_all_over(Canvas& c);  // an advertising column's side
void paint_kiosk_face(Canvas& c, const Colour& colour, bool serving, int face);
void paint_vehicle_face(Canvas& c, const Colour& body, int face, double length_m);
void paint_bench_face(Canvas& c, int face);
void paint_planter_face(Canvas& c, int face);
void paint_bin_face(Canvas& c, int face);
void paint_fountain_face(Canvas& c, int face);
void paint_monument_face(Canvas& c, int face);

}  // namespace geomloss::synthetic::street_textures
