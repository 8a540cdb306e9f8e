// What `geomloss tables` does, as a library call: read evaluation directories, write every
// table (Markdown, LaTeX, CSV), the error CDFs, the camera maps and training curves where their
// data can be found, and the report index (docs/evaluation.md, "geomloss tables").
//
//   REPORT_DIR/loss_functions_<scene>.{md,tex,csv}   one per scene with loss-function runs
//   REPORT_DIR/scenes.{md,tex,csv}
//   REPORT_DIR/plots/cdf_position_<scene>.{png,svg,gp}, cdf_rotation_<scene>.*
//   REPORT_DIR/plots/map_<eval>.*        when summary.json's settings.dataset_dir reads
//   REPORT_DIR/plots/training_<eval>.*   when settings.run_dir holds log.jsonl
//   REPORT_DIR/index.md, index.html
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/evaluation/plots.h"
#include "geomloss/evaluation/report.h"
#include "geomloss/evaluation/tables.h"

namespace geomloss::evaluation {

struct TablesReportOptions {
  std::filesystem::path paper_results = default_paper_results_path();
  TableOptions tables;
  PlotOptions plots;
  std::size_t max_map_points = 20000;
  // The index's title and sections before the tables (empty: the default title only).
  std::string title;
  std::vector<ReportSection> preface;
  // Shown first, before the preface: the answer (a headline table, key figures; figure files
  // must exist). Their tables are also written as STEM.md and STEM.csv.
  std::vector<ReportTable> headline;
  std::vector<ReportFigure> key_figures;
  // Shown last and folded: steps, commands, timings.
  std::vector<ReportSection> appendix;
};

struct TablesReportResult {
  std::vector<std::filesystem::path> files;  // everything written, in order
  std::vector<std::string> skipped;          // plots left out and why (also in the report)
};

// Throws what the readers throw (sfm::FormatError naming the file) for an unreadable
// evaluation directory or paper file, and std::invalid_argument for no directories or two
// evaluations of one scene, method and label. A map or training curve whose data is missing
// is skipped with a message, never silently.
TablesReportResult write_tables_report(const std::vector<std::filesystem::path>& eval_dirs,
                                       const std::filesystem::path& report_dir,
                                       const TablesReportOptions& options = {});

// A file-name part: lower-case letters, digits and '-' ("King's College" -> "king-s-college").
std::string file_slug(const std::string& text);

}  // namespace geomloss::evaluation
