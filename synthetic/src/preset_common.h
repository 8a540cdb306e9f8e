// What every preset does once its scene is laid out: paint and index the scene, sample its
// points, and walk its camera trajectories into sequences (the rules of presets.h that the
// street and the room share).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "geomloss/synthetic/presets.h"

namespace geomloss::synthetic::detail {

// A preset's choices besides its scene.
struct PresetRecipe {
  std::string name;
  double threshold_m = 0, threshold_deg = 0;  // SyntheticDataset's accuracy threshold
  Camera camera;
  int default_points = 0;        // scene points when PresetOptions::num_points is 0
  double feature_size_m = 0.05;  // PointSamplingOptions::feature_size_m
  // The trajectories it has; all of them are walked unless PresetOptions asks for fewer.
  int train_walks = 0, test_walks = 0;
  std::uint64_t trajectory_salt = 0;  // the trajectories' generator is hash_seed({seed, salt})
  double exposure_s = 0;
};

// A sequence's camera trajectory: pose_at(t) for t in [0, duration] seconds.
struct Walk {
  std::function<Pose(double)> pose_at;
  double duration = 0;
};

// Walk k of the training (test) trajectories; its randomness is drawn from traj, which every
// walk draws from in turn, training walks first.
using WalkMaker = std::function<Walk(bool test, int k, Rng& traj)>;

// The dataset of `builder`'s scene: built with o.threads, its points sampled, and sequences
// made (make_sequence) from walk() for the training then the test walks PresetOptions asks for.
SyntheticDataset finish_preset(SceneBuilder& builder, const PresetRecipe& recipe, const PresetOptions& o,
                               const WalkMaker& walk);

}  // namespace geomloss::synthetic::detail
