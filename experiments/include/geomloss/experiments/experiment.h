// Running a plan (plan.h): every step a `geomloss` command run as a child process and printed
// (StepRunner: cached by command line, a killed training resumed), then the evaluations read
// back, aggregated over seeds, compared by the rule of statistics.h, and written as a report
// that opens with the answer (DIR/index.md, DIR/index.html).
//
//   DIR/data/<dataset>/                      rendered datasets
//   DIR/pretraining/<name>/weights.pt        pretrained backbones
//   DIR/runs/<dataset>/seed-<s>/<method>/    training runs
//   DIR/evals/<dataset>/seed-<s>/<method>/   their evaluations; seed-independent predictors
//   DIR/evals/<dataset>/<method>/            (mean pose, retrieval, baseline) once
//   DIR/figure2/                             the beta sweep, when the plan has one
//   DIR/experiment.json                      what the report says, for scripts and tests
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/experiments/plan.h"

namespace geomloss::experiments {

struct ExperimentOptions {
  std::filesystem::path out;
  std::filesystem::path geomloss;  // the binary that runs the steps
  bool force = false;              // rerun cached steps
  int threads = 0;                 // each step's threads (0: all cores; networks: OMP_NUM_THREADS where set)
};

struct ExperimentResult {
  double seconds = 0;
  std::filesystem::path index_md, index_html;
  std::vector<std::string> findings;  // the sentences the report states
};

// Throws std::runtime_error naming the step that failed; std::invalid_argument when
// evaluations that must be comparable are not (other images, another dataset fingerprint).
ExperimentResult run_experiment(const Plan& plan, const ExperimentOptions& options);

}  // namespace geomloss::experiments
