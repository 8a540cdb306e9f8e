#include "preset_common.h"

#include <algorithm>

#include "trajectory.h"

namespace geomloss::synthetic::detail {

constexpr int kDefaultFramesPerSequence = 64;  // both presets' (presets.h)

SyntheticDataset finish_preset(SceneBuilder& builder, const PresetRecipe& recipe, const PresetOptions& o,
                               const WalkMaker& walk) {
  SyntheticDataset ds;
  ds.name = recipe.name;
  ds.threshold_m = recipe.threshold_m;
  ds.threshold_deg = recipe.threshold_deg;
  ds.camera = recipe.camera;
  ds.scene = builder.build(o.threads);
  PointSamplingOptions po;
  po.count = o.num_points > 0 ? o.num_points : recipe.default_points;
  po.feature_size_m = recipe.feature_size_m;
  po.threads = o.threads;
  ds.points = sample_scene_points(ds.scene, po);

  const int n_train = std::clamp(o.train_sequences > 0 ? o.train_sequences : recipe.train_walks, 1, recipe.train_walks);
  const int n_test = std::clamp(o.test_sequences > 0 ? o.test_sequences : recipe.test_walks, 0, recipe.test_walks);
  const int frames = o.frames_per_sequence > 0 ? o.frames_per_sequence : kDefaultFramesPerSequence;
  Rng traj(hash_seed({o.seed, recipe.trajectory_salt}));
  int index = 0;
  for (int s = 0; s < n_train + n_test; ++s) {
    const bool test = s >= n_train;
    const Walk w = walk(test, test ? s - n_train : s, traj);
    ds.sequences.push_back(
        make_sequence(w.pose_at, w.duration, recipe.exposure_s, s, n_train, n_test, frames, o, traj, &index));
  }
  return ds;
}

}  // namespace geomloss::synthetic::detail
