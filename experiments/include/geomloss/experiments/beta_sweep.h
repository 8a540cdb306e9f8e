// `geomloss sweep-beta`: one beta-loss run per beta, each evaluated, and the paper's Figure 2
// (median position and rotation error against beta on a log axis). Steps run as `geomloss`
// child processes (StepRunner), cached by command line.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "geomloss/evaluation/plots.h"
#include "geomloss/evaluation/results.h"

namespace geomloss::experiments {

// Where a beta sweep's runs and evaluations go, for `sweep-beta` and a plan's Figure 2 alike:
// ROOT/runs/beta-B and ROOT/evals/beta-B (B as %g). Their step command lines differ (each is its
// own cache key: the order of options is part of it), their folders and points do not.
struct BetaSweepFolders {
  std::filesystem::path root;
  static std::string tag(double beta);  // "beta-500"
  std::filesystem::path run(double beta) const;
  std::filesystem::path eval(double beta) const;
};

// The summary of each beta's evaluation, in the order of betas, and the dataset's length unit as
// the evaluations record it (what the errors-against-beta plot draws).
struct BetaSweepPoints {
  std::vector<std::pair<double, evaluation::EvalSummary>> points;
  std::string unit = "m";
};
BetaSweepPoints read_beta_sweep_points(const BetaSweepFolders& folders, const std::vector<double>& betas);

// "100,250,500" -> {100, 250, 500}; std::invalid_argument naming the item that is not a
// positive number.
std::vector<double> parse_betas(const std::string& text);

struct BetaSweepOptions {
  std::filesystem::path data, out;
  std::filesystem::path geomloss;  // the binary that runs the steps
  std::vector<double> betas;
  // Options of `geomloss train` passed to every run as typed ("--backbone", "googlenet",
  // "--iterations", "30000", ...; in train's order of options, which the step cache keys on):
  // any train option but --data, --out, --loss and --beta, which
  // the sweep sets. One of --iterations and --epochs is required. Their --threads and --device
  // also go to each run's `geomloss eval`.
  std::vector<std::string> train_args;
  bool force = false;
};

struct BetaSweepResult {
  std::vector<std::pair<double, evaluation::EvalSummary>> points;  // in the order of betas
  evaluation::PlotFiles plot;
  std::string unit = "m";  // the dataset's length unit ("units" without a scale)
};

BetaSweepResult run_beta_sweep(const BetaSweepOptions& options);

}  // namespace geomloss::experiments
