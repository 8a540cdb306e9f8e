// The paper's published numbers (Kendall & Cipolla, CVPR 2017, Tables 2, 3 and 4), kept in
// one data file, evaluation/data/paper_results.json (docs/evaluation.md):
//
//   {"geomloss_paper_results": 1, "paper": "...", "status": "...",
//    "scene_thresholds": {"King's College": {"position_m": 2, "rotation_deg": 5}, ...},
//    "entries": [{"table": "Table 2", "row": "...", "column": "...",   // where it was read
//                 "scene": "King's College", "method": "beta", "beta": 500,  // what it is
//                 "quantity": "median_position_m" | "median_rotation_deg" | "accuracy",
//                 "threshold": {"position_m", "rotation_deg"},        // accuracy only
//                 "value": 1.52 | "not_converged": true}, ...]}
//
// "method" uses summary.json's names (results.h known_methods()) where the paper's row is one
// of ours; other rows of the paper may use any other name (e.g. "posenet-2015").
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "geomloss/evaluation/results.h"

namespace geomloss::evaluation {

struct PaperEntry {
  std::string table, row, column;  // where in the paper the number was read
  std::string scene, method;
  std::optional<double> beta;      // for "beta" rows
  std::string quantity;            // median_position_m, median_rotation_deg or accuracy
  std::optional<Threshold> threshold;  // accuracy only
  std::optional<double> value;     // absent when not_converged
  bool not_converged = false;      // the paper reports "does not converge"
};

struct PaperResults {
  std::string paper, status;
  std::map<std::string, Threshold> scene_thresholds;  // keyed by scene_key()
  std::vector<PaperEntry> entries;

  // The first entry of `table` for the scene (compared by scene_key), method, beta (when the
  // method is "beta") and quantity (and threshold for accuracy); nullptr when none.
  const PaperEntry* find(const std::string& table, const std::string& scene,
                         const std::string& method, std::optional<double> beta,
                         const std::string& quantity,
                         std::optional<Threshold> threshold = std::nullopt) const;
};

// Scene names compared without case, blanks and punctuation, so a dataset named
// "KingsCollege" meets the paper's "King's College".
std::string scene_key(const std::string& scene);

// Reads the file; sfm::FormatError naming the file and the entry (entries[i]) on bad input.
PaperResults read_paper_results(const std::filesystem::path& path);

// paper_results.json among the data files of the running program (geomloss/util/data_files.h:
// PREFIX/share/geomloss/ of an install, BUILD/share/geomloss/ of a build, or
// $GEOMLOSS_DATA_DIR); its source is evaluation/data/paper_results.json.
std::filesystem::path default_paper_results_path();

}  // namespace geomloss::evaluation
