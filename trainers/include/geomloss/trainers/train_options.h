// The long option names of `geomloss train` (without the leading dashes), in --help order.
// Header-only and free of LibTorch, so experiment plans (experiments/plan.h) can check their
// training options without linking the trainers; a test keeps it equal to the command's --help.
#pragma once

#include <string>
#include <vector>

namespace geomloss::trainers {

inline const std::vector<std::string>& train_option_names() {
  static const std::vector<std::string> names = {
      "data", "out", "loss", "beta", "norm", "init", "two-step", "finetune-iterations", "backbone", "pretrained",
      "batch", "lr", "s-lr", "lr-drop", "iterations", "epochs", "until-converged", "patience", "min-improvement",
      "resize", "crop", "color-jitter", "threads", "workers", "device", "seed", "s-g-init", "points-per-image",
      "identity-intrinsics", "reprojection-clip", "reprojection-bounds", "reprojection-mean", "freeze-batch-norm", "log-every", "checkpoint-every", "cache-mib", "dist-url", "rank",
      "world-size", "dist-backend", "dist-timeout", "resume", "allow-other-dataset", "quiet"};
  return names;
}

// The long option names of `geomloss pretrain`, in --help order (a plan's pretraining jobs take
// these, not train's: a test keeps it equal to the command's --help).
inline const std::vector<std::string>& pretrain_option_names() {
  static const std::vector<std::string> names = {"data",   "out",  "backbone", "iterations", "batch",   "lr",
                                                 "resize", "crop", "seed",     "threads",    "workers", "quiet"};
  return names;
}

// Options that are flags (no value).
inline bool is_train_flag(const std::string& name) {
  return name == "two-step" || name == "until-converged" || name == "identity-intrinsics" ||
         name == "freeze-batch-norm" || name == "resume" || name == "allow-other-dataset" || name == "quiet";
}

// Options whose value is a number (the others take a word: loss, norm, backbone, device, ...).
inline bool is_train_number(const std::string& name) {
  static const std::vector<std::string> numbers = {
      "beta", "finetune-iterations", "batch", "lr", "s-lr", "lr-drop", "iterations", "epochs", "patience",
      "min-improvement", "resize", "crop", "color-jitter", "threads", "workers", "seed", "s-g-init", "points-per-image",
      "log-every", "checkpoint-every", "cache-mib", "rank", "world-size", "dist-timeout"};
  for (const auto& n : numbers) {
    if (n == name) return true;
  }
  return false;
}

}  // namespace geomloss::trainers
