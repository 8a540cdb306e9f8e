// The paper's comparison tables built from evaluation directories (docs/evaluation.md):
//
//   "loss functions" (the paper's Table 2), one table per scene: rows beta = b (ascending b),
//   learned sigma, reprojection from scratch, sigma then reprojection (the rows present);
//   columns median x, median q and the accuracy at the scene's threshold, then the same three
//   "reported in the paper" (Table 2). A run recorded as not converged shows
//   "does not converge" across its three cells.
//
//   "scenes" (the paper's Table 3), one row per scene: the paper's area or volume of the scene,
//   "x m, q°" for each method present (fixed order: beta, sigma, reprojection,
//   sigma+reprojection, weighted-reprojection, mean-pose, baseline), each followed by the paper's column it stands
//   beside (Table 3, else Table 4), then the paper's other Table 3 columns (Bayesian PoseNet,
//   Spatial LSTM, ...). Where a scene has several converged runs of one method (e.g. several
//   betas), the one with the smallest median position error is shown and a note says which.
//
//   "mean and median" (the paper's Table 4), one table per scene the paper's Table 4 reports
//   (Dubrovnik 6K) that runs cover: each run's mean and median position and rotation errors,
//   then the paper's rows.
//
//   "datasets" (the paper's Table 1): each evaluated dataset's train, test and point counts
//   beside the paper's counts for the dataset it was imported from (Cambridge Landmarks,
//   7 Scenes, Dubrovnik 6K: the whole dataset, all its scenes).
//
// Missing cells are "--". Infinite medians (more than half the images failed) read "inf".
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geomloss/evaluation/paper_results.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/evaluation/table_format.h"

namespace geomloss::evaluation {

// One evaluation directory as the tables see it.
struct TableRun {
  std::filesystem::path dir;
  std::string shown_dir;  // how table notes name dir ("": as given); reports make it relative
  EvalInfo info;          // scene, method, label, converged, settings and the data's fingerprint
  std::optional<double> beta;  // settings.beta of a "beta" run
  EvalSummary summary;
  std::vector<PoseResult> results;  // for accuracies at thresholds summary.json lacks
  // The dataset's own accuracy threshold summary.json records (std::nullopt when none).
  std::optional<Threshold> dataset_threshold;
};

// read_eval_dir + the fields above. A "beta" run needs a numeric settings.beta (FormatError
// naming summary.json otherwise).
TableRun load_table_run(const std::filesystem::path& eval_dir);

struct TableOptions {
  // The accuracy threshold of the loss-functions table, by scene_key(); a scene not listed
  // uses the one its evaluations recorded from their dataset (metadata.json), else the
  // paper's for the scene (Table 2's), else default_threshold.
  std::map<std::string, Threshold> scene_thresholds;
  Threshold default_threshold{2, 5};
  // Scenes table: after the measured scenes, also a row for each scene the paper reports (in
  // Table 3 or 4, for a column of the table) that no run covers, holding only the paper's
  // numbers, so they stand beside ours when the runs are on other scenes (the demo's).
  bool paper_only_scenes = false;
};

Threshold scene_threshold(const std::string& scene, const std::vector<TableRun>& runs,
                          const PaperResults& paper, const TableOptions& options);

// One "loss functions" table per scene, scenes in order of first appearance. Runs of other
// methods (baseline, mean-pose) are not in these tables. std::invalid_argument when two runs
// share a scene, method and label.
std::vector<Table> loss_function_tables(const std::vector<TableRun>& runs,
                                        const PaperResults& paper,
                                        const TableOptions& options = {});

// The "scenes" table (scenes in order of first appearance; then the paper's scenes, in the
// paper file's order, with options.paper_only_scenes).
Table scenes_table(const std::vector<TableRun>& runs, const PaperResults& paper,
                   const TableOptions& options = {});

// One "mean and median" table per scene of the paper's Table 4 that the runs cover.
std::vector<Table> mean_median_tables(const std::vector<TableRun>& runs, const PaperResults& paper);

// A dataset the evaluations were made on, for the datasets table.
struct DatasetRow {
  std::string name;  // datasets::dataset_name of its folder
  datasets::DatasetMetadata metadata;
};
// The paper's Table 1 name of the dataset a source format imports ("Cambridge Landmarks",
// "7 Scenes", "Dubrovnik 6K"); empty for the others.
std::string paper_dataset_name(datasets::SourceFormat format);
// The datasets table (rows in the given order).
Table datasets_table(const std::vector<DatasetRow>& datasets, const PaperResults& paper);

// "1.52" style numbers used by the tables: two decimals, "inf" for +inf.
std::string format_fixed2(double value);

}  // namespace geomloss::evaluation
