// The room preset's procedural textures (room.cpp lays out the surfaces they paint). Like the
// shared materials (materials.h) they draw in canvas metres and take their randomness from the
// canvas' generator. Painters of box faces take the face (box_face() in scene.h; 5 is the top).
#pragma once

#include "geomloss/synthetic/canvas.h"

namespace geomloss::synthetic::room_textures {

// The paper of the three papered walls, drawn once per room.
struct WallPaper {
  Colour base, stripe, dot;
  double stripe_w;
};

// The four walls, each seen from inside the room.
void paint_window_wall(Canvas& c, const WallPaper& wp);      // south, y = 0
void paint_board_wall(Canvas& c, const WallPaper& wp);       // north, y = 3
void paint_door_wall(Canvas& c, const WallPaper& wp);        // west, x = 0
void paint_board_wall_east(Canvas& c, const WallPaper& wp);  // east, x = 4: exposed brick
void paint_floor(Canvas& c);
void paint_ceiling(Canvas& c);

// Book spines side by side, standing on the rectangle's bottom edge.
void paint_books(Canvas& c, double x0, double y0, double x1, double y1);
void paint_bookshelf_front(Canvas& c);
void paint_drawers(Canvas& c, int cols, int rows, const Colour& body);
void paint_screen(Canvas& c);
void paint_keyboard_top(Canvas& c);
void paint_cardboard(Canvas& c, int face);
void paint_fabric(Canvas& c, const Colour& col);
void paint_wood_face(Canvas& c, const Colour& col);
void paint_desk_top(Canvas& c);
void paint_radiator_front(Canvas& c);
void paint_binders(Canvas& c);

}  // namespace geomloss::synthetic::room_textures
