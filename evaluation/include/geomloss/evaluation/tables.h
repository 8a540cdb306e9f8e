// The paper's comparison tables built from evaluation directories (docs/evaluation.md):
//
//   "loss functions" (the paper's Table 2), one table per scene: rows beta = b (ascending b),
//   learned sigma, reprojection from scratch, sigma then reprojection (the rows present);
//   columns median x, median q and the accuracy at the scene's threshold, then the same three
//   "reported in the paper" (Table 2). A run recorded as not converged shows
//   "does not converge" across its three cells.
//
//   "scenes" (the paper's Table 3, and Table 4's baseline comparison), one row per scene:
//   "x m, q°" for each method present (fixed order: beta, sigma, reprojection,
//   sigma+reprojection, mean-pose, baseline), each followed by its "reported in the paper"
//   column (Table 3, else Table 4). Where a scene has several converged runs of one method
//   (e.g. several betas), the one with the smallest median position error is shown and a note
//   says which.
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
  std::string scene, method, method_label;
  bool converged = true;
  std::optional<double> beta;  // settings.beta of a "beta" run
  EvalSummary summary;
  std::vector<PoseResult> results;  // for accuracies at thresholds summary.json lacks
  nlohmann::json summary_json;       // summary.json as read (settings, ...)
};

// read_eval_dir + the fields above. A "beta" run needs a numeric settings.beta (FormatError
// naming summary.json otherwise).
TableRun load_table_run(const std::filesystem::path& eval_dir);

struct TableOptions {
  // The accuracy threshold of the loss-functions table, by scene_key(); a scene not listed
  // uses the paper file's scene_thresholds, else default_threshold.
  std::map<std::string, Threshold> scene_thresholds;
  Threshold default_threshold{2, 5};
  // Scenes table: after the measured scenes, also a row for each scene the paper reports (in
  // Table 3 or 4, for a column of the table) that no run covers, holding only the paper's
  // numbers, so they stand beside ours when the runs are on other scenes (the demo's).
  bool paper_only_scenes = false;
};

Threshold scene_threshold(const std::string& scene, const PaperResults& paper,
                          const TableOptions& options);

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

// "1.52" style numbers used by the tables: two decimals, "inf" for +inf.
std::string format_fixed2(double value);

}  // namespace geomloss::evaluation
