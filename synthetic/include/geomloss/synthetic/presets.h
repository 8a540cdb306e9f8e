// Ready-made synthetic worlds with their camera trajectories and scene points.
//
// Both worlds are metric, right-handed, z up (the ground / floor is z = 0); the cameras use
// COLMAP's frame (see types.h).
//
// "street" (like Cambridge Landmarks): a square 100 m x 50 m, x in [-50, 50] along the
//   street, y in [-25, 25] across it, lined on all four sides by buildings of 8-22 m with
//   brick, plaster and stone facades, windows, shop fronts and posters; paved ground with an
//   asphalt road along y in [-4, 4] and zebra crossings; pillars, lamp posts, kiosks, benches,
//   planters, vans and a fountain. Cameras at eye height (1.6 m, with walking bob) walk along
//   paths parallel to the street and across it, filming as they go with a wide lens (80 deg
//   across, the preset's camera): the view pans from one side of the street to the other and
//   back (55-70 deg either side of ahead, every 12-16 s).
//   Training paths run along y = -14.3 (+x), -7.7 (-x), +14.3 (-x), +7.7 (+x) (in this order) and
//   across at x = -20, +22; test paths along y = -11 (+x), +11 (-x) and +11 (+x), 3.3 m from the
//   nearest training paths. Pedestrians (cylinders) walk around the square, between the paths.
// "room" (like 7-Scenes): a room 4 m x 3 m x 2.5 m, x in [0, 4], y in [0, 3], z in [0, 2.5],
//   with papered walls, posters, a window, a door, a whiteboard, a wooden floor, a tiled
//   ceiling, a desk with a monitor, a bookshelf, a cabinet, a chair, a wall shelf and
//   cardboard boxes; one wall is exposed brick.
//   Hand-held trajectories: about two laps of an ellipse around (2, 1.25) (radii 1.05 s and
//   0.65 s; training s = 0.8 and 1.2 at heights 1.25 and 1.6 m, each walked both ways round;
//   test s = 1.0 at 1.42 m, both ways), panning 50-65 deg in towards the furniture and out
//   towards the walls every 7-10 s, with hand shake. Occluders: a person pacing by the door
//   and a robot vacuum.
//
// Sequences: training ones first, then the test ones; each has its own Lighting (identity for
// the first training sequence), drawn from the seed, about which its frames' lighting drifts
// over time (LightingDrift in trajectory.h). Frame::index counts over all sequences.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geomloss/synthetic/scene.h"
#include "geomloss/synthetic/types.h"
#include "geomloss/synthetic/visibility.h"

namespace geomloss::synthetic {

struct PresetOptions {
  std::uint64_t seed = 1;
  int frames_per_sequence = 0;  // 0: the preset's default (street 64, room 64)
  // Total frames of the training (test) sequences, spread over them as evenly as possible
  // (the first total % n sequences get one more; a sequence may get none). < 0: every
  // sequence has frames_per_sequence. The trajectories do not depend on the frame counts.
  int train_frames = -1;
  int test_frames = -1;
  int train_sequences = 0;      // 0: default (street 6, room 8); at most the preset's paths
  int test_sequences = 0;       // 0: default (street 3, room 2)
  double texel_scale = 1.0;     // multiplies the preset's texture resolution (speed vs detail)
  int num_points = 0;           // 0: default (street 30000, room 5000)
  int threads = 0;              // for painting and point sampling; does not change the result
};

struct SyntheticDataset {
  std::string name;
  Scene scene;
  std::vector<ScenePoint> points;
  std::vector<Sequence> sequences;  // training first, then test
  Camera camera;                    // the preset's lens at 160 x 120: street 80 deg, room 60 deg wide
  // The accuracy threshold its dataset records (docs/evaluation.md): the street like Cambridge
  // at city scale, 5 m / 10 deg; the room like a 7-Scenes room, 0.5 m / 10 deg.
  double threshold_m = 0, threshold_deg = 0;
};

SyntheticDataset make_street(const PresetOptions& options = {});
SyntheticDataset make_room(const PresetOptions& options = {});
// "street" or "room"; throws std::invalid_argument naming the accepted names otherwise.
SyntheticDataset make_preset(const std::string& name, const PresetOptions& options = {});
std::vector<std::string> preset_names();

// Frames of sequence k of n when `total` frames are spread over them (see
// PresetOptions::train_frames): total / n, plus one for k < total % n.
int spread_frames(int total, int n, int k);

}  // namespace geomloss::synthetic
