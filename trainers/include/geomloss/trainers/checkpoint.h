// Checkpoint files (torch::serialize archives): the model, the optimiser, s_x and s_q, the
// iteration, the stage, the settings JSON and the CPU generator state. Written to a temporary
// file in the same folder, flushed, then renamed over the target, so a kill at any moment
// leaves either the old or the new checkpoint, never a torn one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include <torch/optim/adam.h>

#include "geomloss/trainers/posenet.h"

namespace geomloss::trainers {

struct CheckpointState {
  std::int64_t iteration = 0;   // iterations done in the whole run
  std::int64_t stage = 0;       // 0-based stage index (two-step: 0 sigma, 1 reprojection)
  std::string settings_json;
  double s_x = 0, s_q = 0;
  // weighted-reprojection's s_g; NaN when the run has none (older checkpoints have no entry).
  double s_g = std::numeric_limits<double>::quiet_NaN();
};

void save_checkpoint(const std::filesystem::path& file, PoseNetImpl& model,
                     torch::optim::Optimizer* optimizer, const CheckpointState& state);

// Loads into `model` (same backbone) and, when given, `optimizer`; restores the CPU generator
// state when restore_rng. std::runtime_error naming the file on failure.
CheckpointState load_checkpoint(const std::filesystem::path& file, PoseNetImpl& model,
                                torch::optim::Optimizer* optimizer, bool restore_rng);

// The same from a checkpoint file's bytes (a data-parallel resume: rank 0 reads the file and
// every rank loads what it broadcast); `name` is the file, for errors.
CheckpointState load_checkpoint_bytes(const std::string& bytes, const std::string& name, PoseNetImpl& model,
                                      torch::optim::Optimizer* optimizer, bool restore_rng);

// The settings stored in a checkpoint, without loading weights.
std::string checkpoint_settings(const std::filesystem::path& file);

// RUN_DIR -> RUN_DIR/checkpoints/final.pt (or latest.pt when there is no final one); a file
// stays as it is. std::runtime_error when neither exists.
std::filesystem::path resolve_checkpoint(const std::filesystem::path& run_or_file);

}  // namespace geomloss::trainers
