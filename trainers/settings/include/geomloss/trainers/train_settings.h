// The settings of one training run: what `geomloss train` is told and RUN_DIR/settings.json
// stores. Free of LibTorch (the library geomloss::train_settings), so experiment plans and the
// command line share them with the trainers; every option's name, type, default, help text and
// rules live in one table (train_option_table.h), from which settings.json is written and read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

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
  int threads = 0;                 // intra-op threads (0: OMP_NUM_THREADS where set, else all cores)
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

  // settings.json: one key per stored option of the table (its name with '_' for '-'); an
  // empty init or pretrained and a NaN s_g_init are null. from_json keeps the default of a
  // missing key (runs written before an option existed) and throws nlohmann::json::exception
  // for a value of the wrong type.
  nlohmann::json to_json() const;
  static TrainSettings from_json(const nlohmann::json& j);
};

}  // namespace geomloss::trainers
