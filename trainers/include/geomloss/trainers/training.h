// The training loop of `geomloss train` (paper section 4): PoseNet with the beta-weighted loss, the
// learned homoscedastic weighting ("sigma") or the reprojection loss, optimised with Adam;
// checkpoints, exact resume, the JSONL log and the run summary (docs/training.md).
//
// RUN_DIR/settings.json      the settings (written at the start; --resume reads it)
// RUN_DIR/log.jsonl          one object per logged step
// RUN_DIR/checkpoints/latest.pt  replaced atomically every checkpoint_every iterations
// RUN_DIR/checkpoints/final.pt   the weights at the end of the run
// RUN_DIR/summary.json       settings, status, final losses, time (written at the end)
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/distributed_options.h"
#include "geomloss/trainers/reprojection_points.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {

// How a training stage (and a run: its last stage) ended. In summary.json as "finished",
// "not_converged", "diverged" and "stopped".
enum class RunStatus {
  kFinished,      // ran its iterations and its loss fell
  kNotConverged,  // ran its iterations but the loss did not fall (convergence_problem)
  kDiverged,      // stopped at a NaN or infinite loss
  kStopped,       // stopped early on request (tests: TrainHooks::stop_after)
};
std::string status_name(RunStatus status);
// std::invalid_argument for any other text.
RunStatus parse_status(const std::string& name);
// True for a run whose network can be compared: it finished and converged.
inline bool converged(RunStatus status) { return status == RunStatus::kFinished; }

// Why a stage's log (its log.jsonl objects, in order) does not show a trained stage; empty when
// it does. Means over the first and the last tenth of the lines: the loss must fall (by 10 % from
// scratch); a reprojection stage must end with at least 5 % of its points in view, from scratch
// bring L_x down by 10 %, and as a fine-tune (from_init) not raise L_x. Fewer than 6 lines: only
// the points are checked.
std::string convergence_problem(const std::vector<nlohmann::json>& log, bool from_init, bool reprojection);

// The settings' --reprojection-clip, --reprojection-bounds, --reprojection-mean and --margin as the
// batch loader and the loss use them (std::invalid_argument for an unknown value).
ReprojectionPoints reprojection_points_of(const TrainSettings& settings);

// One progress report (for the progress line).
struct TrainProgress {
  std::string stage;       // "beta", "sigma" or "reprojection"
  std::int64_t iteration = 0, total = 0;  // within the whole run (both stages of --two-step)
  double loss = 0, s_x = 0, s_q = 0;
  bool has_s = false;
  double images_per_s = 0;
  double eta_s = 0;
};

struct StageResult {
  std::string loss;        // the stage's loss kind
  RunStatus status = RunStatus::kFinished;
  std::string message;     // why, for not_converged / diverged
  std::int64_t iterations = 0;
  double seconds = 0;
  double seconds_per_epoch = 0;
  nlohmann::json final;    // last logged loss, loss_x, loss_q, loss_reprojection, s_x, s_q
};

struct TrainResult {
  RunStatus status = RunStatus::kFinished;  // of the last stage
  std::vector<StageResult> stages;
  double seconds = 0;
  int threads = 0;  // the network's intra-op threads (--threads, or their default)
  std::filesystem::path final_checkpoint;
};

struct TrainHooks {
  // Once, before the first step: (iterations already done, iterations of the whole run).
  std::function<void(std::int64_t, std::int64_t)> started;
  std::function<void(const TrainProgress&)> progress;  // at most every step
  std::function<void(const std::string&)> message;     // one-line notes (resume, init, ...)
  // For tests: stop (as if killed) after this many iterations of this process, leaving only
  // what the checkpoints wrote; 0: never.
  std::int64_t stop_after = 0;
  // For tests: the loss of this (1-based) iteration is replaced by NaN, as a numerical
  // blow-up would make it; 0: never.
  std::int64_t poison_iteration = 0;
};

// Trains a run. `resume`: continue RUN_DIR from checkpoints/latest.pt with its settings.json
// (settings.iterations / epochs, threads, workers and device may differ from the stored ones).
// A NaN or infinite loss stops the run with status "diverged" (the last good checkpoint
// stays) and an exception is NOT thrown: the result says it. Bad settings or files throw.
//
// With dist.world_size > 1 this process is one rank of a data-parallel run
// (docs/training.md): settings.batch is the global batch, of which this rank trains its
// shard (batch_shard); gradients are summed over the ranks before every Adam step, so the
// run computes the single-process one (exactly so with frozen batch norm). Rank 0 alone
// writes RUN_DIR; with `resume` it reads the checkpoint and the other ranks load its bytes.
// The ranks' settings must agree (dataset fingerprint, backbone, seed, ...): a difference
// throws on every rank, naming it. A rank that dies makes the others throw
// DistributedError naming it.
TrainResult train(TrainSettings settings, bool resume = false, const TrainHooks& hooks = {},
                  const DistributedOptions& dist = {});

// What a run writes in its RUN_DIR (train --overwrite removes these, and only these).
inline const std::vector<std::string> kRunDirEntries = {"settings.json", "log.jsonl", "summary.json", "checkpoints"};

// Reads RUN_DIR/settings.json.
TrainSettings read_run_settings(const std::filesystem::path& run_dir);

// The status RUN_DIR/summary.json records; std::nullopt when the run has no readable summary
// (still training, killed, or moved). FormatError-free: a summary that cannot be read counts as
// none.
std::optional<RunStatus> read_run_status(const std::filesystem::path& run_dir);

}  // namespace geomloss::trainers
