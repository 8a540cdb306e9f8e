// `geomloss demo`: the paper's experiment on the embedded synthetic scenes, end to end
// (docs/reproducing.md). Every step is a `geomloss` command run as a child process and
// printed (StepRunner), so a reader can rerun any of them by hand; a step whose command line
// and output are unchanged since the last demo is reused. The plan (scenes, sizes, schedules)
// is demo_scenes(); the findings are stated from the measured numbers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/evaluation/tables_report.h"

namespace geomloss::experiments {

// One scene of the demo: what is rendered and how each method trains on it.
struct DemoScene {
  std::string preset;            // synth --preset
  std::string scene;             // the name in the tables
  int train_images = 0, test_images = 0;
  int width = 0, height = 0;     // rendered image size
  int resize = 0, crop = 0, batch = 0;
  int iterations = 0;            // beta and sigma
  int finetune_iterations = 0;   // reprojection, from scratch and from sigma
  double lr = 0;                 // beta and sigma; the reprojection runs use the paper's 1e-4
  double threshold_m = 0, threshold_deg = 0;  // the loss-functions table's accuracy column
};

// The scenes of the full demo or of --quick. Limits on two cores: the full demo 15 minutes,
// --quick 3 (the end-to-end test runs it).
std::vector<DemoScene> demo_scenes(bool quick);

struct DemoOptions {
  std::filesystem::path out = "demo-out";
  std::filesystem::path geomloss;  // the binary that runs the steps
  bool quick = false;
  bool force = false;              // rerun cached steps
  int threads = 0;                 // each step's threads (0: all cores)
};

struct DemoResult {
  double seconds = 0;
  std::filesystem::path index_md, index_html;
  std::vector<std::string> findings;  // the paragraphs of "Findings" and "Speed per image"
  std::vector<std::string> skipped;   // plots the report left out, and why
};

DemoResult run_demo(const DemoOptions& options);

}  // namespace geomloss::experiments
