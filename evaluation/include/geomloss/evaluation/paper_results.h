// The paper's published numbers (Kendall & Cipolla, CVPR 2017: Tables 1-4 and Figure 2), kept in
// one data file, evaluation/data/paper_results.json (docs/evaluation.md, "The paper's numbers"):
//
//   {"geomloss_paper_results": 2, "paper": "...",
//    "entries": [{"table": "Table 2", "row": "...", "column": "...",      // the cell, as written
//                 "scene": "King's College",                             // what the row is about
//                 "method": "beta", "beta": 500,                         // results only
//                 "quantity": "median_position_m",
//                 "threshold": {"position_m": 2, "rotation_deg": 5},     // accuracy only
//                 "value": 1.52 | "not_converged": true | "text": "4×3m"}, ...]}
//
// Every entry cites its table (or figure), row and column as the paper writes them (LaTeX
// rendered as text: "β=500 (2)", "q [°]", "Shop Façade"; header lines joined with " / " under a
// header spanning several columns, else with a blank); tests/evaluation/paper_results_tex_test
// checks each value against that cell of ../shared/paper/*.tex. "scene" is the name a dataset
// is matched by (scene_key: "Shop Facade" meets "ShopFacade").
//
// Quantities: results of a method ("method" required): median_position_m, median_rotation_deg,
// mean_position_m, mean_rotation_deg, accuracy (a fraction in [0, 1] with its "threshold"); a
// dataset's or scene's facts (no "method"): scenes, train_images, test_images, points_3d
// (non-negative integers), area_m2, volume_m3, spatial_extent (its "text"). "method" is the
// summary.json name of ours the paper's column stands beside (beta, sigma, reprojection,
// sigma+reprojection, baseline for Active Search) or the paper's own name for the rest
// (bayesian-posenet, spatial-lstm, ape, voting, sattler-2011, p2f). "beta" entries carry their
// beta where the paper gives one (Table 2, Figure 2; Table 3's PoseNet tuned it per scene).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geomloss/evaluation/results.h"

namespace geomloss::evaluation {

struct PaperEntry {
  std::string table, row, column;  // the cell, as the paper writes it
  std::string scene;
  std::string method;              // empty for a dataset's or scene's facts
  std::optional<double> beta;      // for "beta" entries where the paper gives it
  std::string quantity;
  std::optional<Threshold> threshold;  // accuracy only
  std::optional<double> value;     // absent when not_converged or text
  bool not_converged = false;      // the paper reports "does not converge"
  std::optional<std::string> text;  // spatial_extent ("4×3m")
};

struct PaperResults {
  std::string paper;
  std::vector<PaperEntry> entries;

  // The first entry of `table` for the scene (compared by scene_key), method, beta (when the
  // method is "beta": only entries with that beta) and quantity (and threshold for accuracy);
  // nullptr when none.
  const PaperEntry* find(const std::string& table, const std::string& scene,
                         const std::string& method, std::optional<double> beta,
                         const std::string& quantity,
                         std::optional<Threshold> threshold = std::nullopt) const;
  // The threshold of the scene's first accuracy entry (Table 2's "<2m, 5°" for King's College,
  // "<10m, 10°" for Dubrovnik); std::nullopt when it has none.
  std::optional<Threshold> accuracy_threshold(const std::string& scene) const;
};

// Scene names compared without case, blanks and punctuation, so a dataset named
// "KingsCollege" meets the paper's "King's College".
std::string scene_key(const std::string& scene);

// The quantities an entry may hold: a method's results, and a dataset's or scene's facts.
const std::vector<std::string>& paper_result_quantities();
const std::vector<std::string>& paper_fact_quantities();

// Reads the file; sfm::FormatError naming the file and the entry (entries[i]) on bad input:
// a missing or mistyped key, an unknown key, quantity or version, a method where none belongs
// or none where one does, not exactly one of value / not_converged / text, an accuracy outside
// [0, 1] or without its threshold, a count that is not a non-negative integer.
PaperResults read_paper_results(const std::filesystem::path& path);

// paper_results.json among the data files of the running program (geomloss/util/data_files.h:
// PREFIX/share/geomloss/ of an install, BUILD/share/geomloss/ of a build, or
// $GEOMLOSS_DATA_DIR); its source is evaluation/data/paper_results.json.
std::filesystem::path default_paper_results_path();

}  // namespace geomloss::evaluation
