// The steps of a plan, built before any of them runs: every `geomloss` command in the order
// run_experiment runs them, with the folder each writes and the file that marks it done. The
// command lines are the experiment cache's keys (step_runner.h), so they are made in one place
// and a golden test holds them for every shipped plan.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/experiments/beta_sweep.h"
#include "geomloss/experiments/plan.h"
#include "geomloss/experiments/step_runner.h"

namespace geomloss::experiments {

// Where every step of a plan writes (experiment.h lists the folders).
struct ExperimentLayout {
  std::filesystem::path root;
  std::filesystem::path data(const std::string& dataset) const;
  std::filesystem::path pretraining(const std::string& name) const;
  std::filesystem::path run(const std::string& dataset, std::uint64_t seed, const std::string& method) const;
  // A method's evaluation: per seed for a trained method, once for a reference predictor.
  std::filesystem::path eval(const std::string& dataset, const PlanMethod& m, std::uint64_t seed) const;
  // A trained method's evaluation on its training images (Plan::splits "train").
  std::filesystem::path train_eval(const std::string& dataset, const PlanMethod& m, std::uint64_t seed) const;
  // Figure 2's beta sweep: ROOT/figure2/runs/beta-B and ROOT/figure2/evals/beta-B.
  BetaSweepFolders figure2() const;
};

// A dataset's directory: the plan's own, or where its synthesis step renders it.
std::filesystem::path dataset_dir(const PlanDataset& d, const ExperimentLayout& at);

struct ExperimentStep {
  std::string name;                   // "synthetic-street: sigma (seed 1): train"
  std::vector<std::string> head;      // the command up to the training options ("train --data D ...")
  TrainOptions train;                 // a training's options (the plan's, then the method's)
  std::vector<std::string> tail;      // after them ("--threads 0 --quiet --out RUN")
  std::filesystem::path out, done;    // the folder it writes, the file it leaves when it succeeded
  StepKind kind = StepKind::kRestart;
  // A training as long as this earlier run took ("iterations_of"; empty: its own length): its
  // --iterations is that run's count, known once that run finished.
  std::filesystem::path iterations_of;

  // The command's arguments (without "geomloss"); the iterations of `iterations_of` read from
  // its summary.json (run_length.h), so that run must have finished.
  std::vector<std::string> args() const;
  // The command as text before anything ran: "--iterations <as many as RUN took>" where the
  // length comes from another run.
  std::string preview() const;
};

// Every step of `plan` under `at`, in the order they run: datasets, pretraining, each dataset's
// methods (seed by seed: train, eval, and eval on the training images when the plan asks),
// figure 2. `threads` is each step's --threads.
std::vector<ExperimentStep> experiment_steps(const Plan& plan, const ExperimentLayout& at, int threads);

}  // namespace geomloss::experiments
