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

// "100,250,500" -> {100, 250, 500}; std::invalid_argument naming the item that is not a
// positive number.
std::vector<double> parse_betas(const std::string& text);

struct BetaSweepOptions {
  std::filesystem::path data, out;
  std::filesystem::path geomloss;  // the binary that runs the steps
  std::vector<double> betas;
  // Passed to every `geomloss train` (as strings, so they reach it exactly as typed).
  std::string backbone = "compact", norm = "l1", iterations, epochs, batch = "64", lr = "1e-4", resize = "256",
              crop = "224", threads = "0", seed = "1";
  bool force = false;
};

struct BetaSweepResult {
  std::vector<std::pair<double, evaluation::EvalSummary>> points;  // in the order of betas
  evaluation::PlotFiles plot;
};

BetaSweepResult run_beta_sweep(const BetaSweepOptions& options);

}  // namespace geomloss::experiments
