// An experiment plan: which datasets, which methods with which schedules, which seeds, and
// which comparisons the report states (docs/reproducing.md, "Experiment plans"). A plan is a
// JSON file; `geomloss experiment --plan PLAN.json --out DIR` runs it, and `geomloss demo`
// runs the shipped ones (experiments/plans/).
//
//   {"geomloss_plan": 1, "title": "...", "seeds": [1, 2, 3],
//    "datasets": [{"name": "synthetic-street", "synth": {"preset": "street", "seed": 1,
//                  "train": 480, ...}, "threshold": {"position_m": 5, "rotation_deg": 10}},
//                 {"name": "kings", "dir": "data/KingsCollege"}],
//    "train": {"backbone": "compact", "batch": 32, ...},          every training's options
//    "pretraining": [{"name": "other-scenes", "datasets": [{"synth": {...}}, ...],
//                     "train": {...}}],                           weights for "pretrained"
//    "methods": [{"name": "mean-pose", "kind": "mean-pose"},
//                {"name": "retrieval", "kind": "retrieval"},
//                {"name": "baseline", "kind": "baseline"},
//                {"name": "sigma", "kind": "train", "loss": "sigma",
//                 "train": {"iterations": 600, "lr": 0.001}},
//                {"name": "sigma+reprojection", "kind": "train", "loss": "reprojection",
//                 "init": "sigma", "train": {"iterations": 200, "lr": 0.0001}},
//                {"name": "control", "kind": "train", "loss": "sigma", "init": "sigma",
//                 "iterations_of": "sigma+reprojection"}, ...],
//    "comparisons": [["sigma", "beta"], ...],
//    "splits": ["test", "train"],                                   optional; default ["test"]
//    "against_iterations": [{"label": "control", "methods": ["c-200", "c-2000"]}, ...],  optional
//    "figure2": {"dataset": "synthetic-street", "betas": [100, 250, 500, 1000, 2000],
//                "train": {"iterations": 600}}}
//
// "train" objects hold `geomloss train` options by their long names without the dashes
// ("iterations", "s-lr" or "s_lr", "identity-intrinsics": true, ...); a method's own override
// the plan's. "init" names another method of the same plan (run with the same seed first);
// "pretrained": "pretraining:NAME" uses the weights a pretraining job writes. "iterations_of"
// names an earlier trained method with the same init and batch: this one trains for as many
// iterations as that method's run took (same dataset and seed), the equal-budget control of a
// run `until_converged`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "geomloss/trainers/given_train_options.h"

namespace geomloss::experiments {

// `geomloss train` options, typed by train's option table, in the order given (its command line
// is made from them: given_train_options.h).
using TrainOptions = trainers::GivenTrainOptions;

struct PlanSynth {
  std::vector<std::string> args;  // `geomloss synth` options, e.g. {"--preset", "street", ...}
};

struct PlanDataset {
  std::string name;                       // the scene's name in the tables
  std::optional<std::filesystem::path> dir;  // an existing dataset directory ...
  std::optional<PlanSynth> synth;          // ... or one rendered by `geomloss synth`
  std::optional<std::pair<double, double>> threshold;  // (m, deg) of the accuracy column
};

enum class MethodKind { kTrain, kMeanPose, kRetrieval, kBaseline };

struct PlanMethod {
  std::string name;        // its key in comparisons, folders and tables
  std::string label;       // the row label (default: from the kind and options)
  MethodKind kind = MethodKind::kTrain;
  std::string loss;        // train: beta, sigma or reprojection
  std::string init;        // train: the method it fine-tunes ("" none)
  std::string pretrained;  // train: a pretraining job's name ("" none)
  std::string iterations_of;  // train: as many iterations as this method's run took ("" its own)
  TrainOptions train;      // train: options over the plan's
  bool uses_seed() const { return kind == MethodKind::kTrain; }
};

struct PlanPretraining {
  std::string name;
  std::vector<PlanSynth> datasets;  // rendered scenes to pretrain on
  TrainOptions train;               // `geomloss pretrain` options
};

struct PlanFigure2 {
  std::string dataset;
  std::vector<double> betas;
  TrainOptions train;
};

// One curve of the errors-against-length figure: one arm (a loss from one start) trained for
// several lengths, each length a method of the plan.
struct PlanLengthSeries {
  std::string label;
  std::vector<std::string> methods;
};

struct Plan {
  std::string title;
  std::vector<std::uint64_t> seeds;
  std::vector<PlanDataset> datasets;
  TrainOptions train;  // every training's options
  std::vector<PlanPretraining> pretraining;
  std::vector<PlanMethod> methods;  // in an order where every init comes first
  std::vector<std::pair<std::string, std::string>> comparisons;
  std::optional<PlanFigure2> figure2;
  // The splits every trained method is evaluated on: "test" (the tables, findings and report)
  // and, when listed, "train": a step of its own per run, in evals-train/, with its own headline
  // table in the report (whether a stage learned on the images it trains on), never in the test
  // tables or comparisons.
  std::vector<std::string> splits = {"test"};
  // The report's figure per dataset of the median errors against the iterations each run took
  // (the median over seeds), one curve per series; empty: no figure.
  std::vector<PlanLengthSeries> against_iterations;

  const PlanMethod& method(const std::string& name) const;
  // The training options of a method: the plan's, then its own (a later key replaces an
  // earlier one).
  TrainOptions train_options(const PlanMethod& m) const;
  // Images a method's network sees: iterations x batch of its own training plus its init's
  // (0 for the reference predictors); for a run until converged, its cap, and for one with
  // "iterations_of", that method's. std::invalid_argument when a training has no
  // iterations option.
  std::int64_t images_seen(const PlanMethod& m) const;
  // "sigma 600 it x batch 32 at lr 0.001, then ..." for the report.
  std::string schedule(const PlanMethod& m) const;
};

// Parses and checks a plan. sfm::FormatError naming `path` and the field ("methods[3].init",
// "comparisons[1]") for every problem: a missing or wrongly typed field, an unknown kind,
// loss or train option, an init naming no earlier method, a duplicate name, a comparison of
// unknown methods or of two trained methods whose networks see different numbers of images, an
// "iterations_of" whose method starts elsewhere, a length series of fewer than two trained
// methods.
Plan parse_plan(const nlohmann::json& plan, const std::string& path);
Plan read_plan(const std::filesystem::path& path);

// The shipped plans, compiled in from experiments/plans/*.json: "demo", "demo-quick",
// "demo-extended", "paper-table2" and "reprojection-study". std::nullopt for another name.
std::optional<std::string> shipped_plan(const std::string& name);
std::vector<std::string> shipped_plan_names();

// `geomloss train`'s long option names (without dashes), for checking plans.
const std::vector<std::string>& train_option_names();

}  // namespace geomloss::experiments
