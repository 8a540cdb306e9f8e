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

namespace geomloss::trainers {

// kWeightedReprojection: beyond the paper, Kendall, Gal & Cipolla (CVPR 2018)'s learned
// weighting of all three terms, L_g e^-s_g + s_g + L_x e^-s_x + s_x + L_q e^-s_q + s_q
// (docs/losses.md).
enum class LossKind { kBeta, kSigma, kReprojection, kWeightedReprojection };
// "beta", "sigma", "reprojection", "weighted-reprojection"
LossKind parse_loss(const std::string& name);
std::string loss_name(LossKind loss);
// The losses that project the scene's points (reprojection, weighted-reprojection), and those
// that learn log variances (sigma, weighted-reprojection).
bool uses_points(LossKind loss);
bool learns_weighting(LossKind loss);

struct TrainSettings {
  std::filesystem::path data;      // dataset directory
  std::filesystem::path out;       // RUN_DIR
  LossKind loss = LossKind::kSigma;
  double beta = 500;
  std::string norm = "l1";
  std::string init;                // run dir or checkpoint file to start from ("" : none)
  bool two_step = false;           // sigma for `iterations`, then reprojection for
                                   // `finetune_iterations` (0: as many again)
  std::int64_t finetune_iterations = 0;
  std::string backbone = "compact";
  std::string pretrained;          // backbone weights file ("" : random init)
  int batch = 64;
  double lr = 1e-4;
  double s_lr = 0;                 // Adam rate of s_x, s_q (0: lr, the paper's shared rate)
  // The last lr_drop of each stage's iterations run at lr / 10 (PyTorch's MultiStepLR with
  // one milestone and gamma 0.1); a separate s_lr keeps its rate. 0: constant, as the paper.
  double lr_drop = 0;
  std::int64_t iterations = 0;     // per stage (the first, with two_step); 0: from epochs
  double epochs = 0;               // used when iterations == 0
  // Stop a stage once its smoothed training loss has not improved by min_improvement
  // (relative) for `patience` iterations; iterations / epochs are then the cap. The
  // smoothing is an exponential mean over the log lines (weight 0.2 for the newest).
  bool until_converged = false;
  std::int64_t patience = 2000;
  double min_improvement = 0.01;
  int resize = 256;
  int crop = 224;
  double color_jitter = 0;         // strength of each training image's colour jitter (0: none)
  int threads = 0;                 // intra-op threads (0: all cores)
  int workers = 2;                 // data loader threads
  std::string device = "cpu";      // "cpu" or "cuda"
  std::uint64_t seed = 1;
  double s_x_init = 0.0, s_q_init = -3.0;  // the paper's initial log variances
  // weighted-reprojection: the initial s_g; NaN (the default): the log of the first batch's
  // L_g, where L_g e^-s_g + s_g is smallest, since L_g's scale (pixels of the crop, or
  // normalised coordinates with K = I) varies by orders of magnitude between setups.
  double s_g_init = std::numeric_limits<double>::quiet_NaN();
  std::size_t points_per_image = 512;      // reprojection: visible points kept per image
  bool identity_intrinsics = false;        // reprojection with the paper's K = I
  double margin = 0;               // reprojection: pixels beyond the image border still used
  // Which of an image's points the reprojection loss uses (docs/losses.md, "Which points
  // count"): a point counts when its projection by the prediction ("prediction"), by the label
  // ("label") or by both ("both") falls inside the bounds: the crop the network sees ("crop")
  // or the whole resized image ("image"); the per-image loss is the mean over the used points
  // ("used") or their sum over the points the label's view shows ("visible"), so that pushing a
  // badly fitted point out of view does not lower it.
  std::string reprojection_clip = "prediction";
  std::string reprojection_bounds = "crop";
  std::string reprojection_mean = "used";
  // Batch norm layers use their running statistics and leave them as they are (their scale
  // and shift still train): the network then has no batch statistics, so data-parallel ranks
  // compute exactly the single-process step.
  bool freeze_batch_norm = false;
  std::int64_t log_every = 10;
  std::int64_t checkpoint_every = 500;
  std::size_t cache_mib = 2048;
  // The dataset_fingerprint (datasets/dataset.h) of `data`, recorded when the run starts.
  std::string dataset_fingerprint;
  // Fine-tune (--init) or resume on a dataset whose fingerprint differs from the one the
  // network was trained on; refused otherwise. Not stored.
  bool allow_other_dataset = false;

  nlohmann::json to_json() const;
  static TrainSettings from_json(const nlohmann::json& j);
};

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

// Reads RUN_DIR/settings.json.
TrainSettings read_run_settings(const std::filesystem::path& run_dir);

// The status RUN_DIR/summary.json records; std::nullopt when the run has no readable summary
// (still training, killed, or moved). FormatError-free: a summary that cannot be read counts as
// none.
std::optional<RunStatus> read_run_status(const std::filesystem::path& run_dir);

}  // namespace geomloss::trainers
