// A trained run (trainers/) turned into an evaluation (evaluation/): its predictions on a
// split in the dataset's original frame, and the method row of the paper's Table 2 it
// belongs to. `geomloss eval` writes what evaluate_run returns.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "geomloss/datasets/dataset.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/trainers/training.h"

namespace geomloss::experiments {

// summary.json's "method" and "method_label" for a run's settings: beta ("beta = 500"),
// sigma, reprojection from scratch, or sigma then reprojection (two-step, or a reprojection
// run initialised from a sigma run; one whose init run can no longer be read counts as that).
struct MethodLabel {
  std::string method;
  std::string label;
};
MethodLabel method_of(const trainers::TrainSettings& settings);

struct RunEvaluationOptions {
  std::string split = "test";
  int batch = 1;            // 1: per-image latency
  std::string device = "cpu";
  // Evaluate a network trained on a dataset with another fingerprint (refused otherwise).
  bool allow_other_dataset = false;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct RunEvaluation {
  std::vector<evaluation::Prediction> predictions;  // the dataset's original frame
  evaluation::EvalInfo info;
  std::string run_status;   // the run's summary.json status, "unknown" without one
  double total_ms = 0;      // forward passes, summed over images
  double images_per_s = 0;
};

// Loads RUN (its final checkpoint; run_or_checkpoint as trainers::load_run) and predicts the
// split. The info's converged is false for a run recorded as not converged or diverged.
// std::runtime_error naming both when the run was trained on a dataset with another
// fingerprint, unless options.allow_other_dataset.
RunEvaluation evaluate_run(const std::filesystem::path& run_or_checkpoint, const datasets::Dataset& dataset,
                           const std::string& scene, const RunEvaluationOptions& options = {});

}  // namespace geomloss::experiments
