// The report index of `geomloss tables`: REPORT_DIR/index.md, which links the table files and
// shows the PNG plots, and REPORT_DIR/index.html, a self-contained page (tables as HTML,
// plots inlined as base64 PNG data URIs, no scripts, no external files) that opens anywhere.
// It opens with the answer (headline tables and key figures), then the preface, the tables,
// the plots and notes; the evaluations it read and the appendix come last, folded, with paths
// relative to the report so the folder can be moved.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/evaluation/plots.h"
#include "geomloss/evaluation/table_format.h"

namespace geomloss::evaluation {

struct ReportTable {
  Table table;
  std::string stem;  // files REPORT_DIR/STEM.md, .tex, .csv (linked from index.md)
};

struct ReportFigure {
  std::string caption;
  PlotFiles files;  // under REPORT_DIR
};

// A titled block of paragraphs shown before the tables (e.g. the demo's findings). Plain
// text: escaped in the HTML page, written as is in index.md.
struct ReportSection {
  std::string heading;
  std::vector<std::string> paragraphs;
};

struct Report {
  std::string title = "geomloss evaluation report";
  std::vector<ReportTable> headline;   // first
  std::vector<ReportFigure> key_figures;
  std::vector<ReportSection> preface;
  std::vector<std::string> sources;  // the evaluation directories, listed last (folded)
  std::vector<ReportSection> appendix;  // after the sources, folded
  std::vector<ReportTable> tables;
  std::vector<ReportFigure> figures;
  std::vector<std::string> messages;  // what was skipped and why, listed at the end
};

// Writes REPORT_DIR/index.md and REPORT_DIR/index.html. Figure files must exist (their PNG is
// read to inline it; std::runtime_error naming it otherwise).
void write_report_index(const Report& report, const std::filesystem::path& report_dir);

// A path as a report in `report_dir` shows it: relative to the report when it lies under it (so
// the folder can be moved), else as given.
std::string shown_path(const std::string& path, const std::filesystem::path& report_dir);

// RFC 4648 base64 (with '=' padding).
std::string base64_encode(const std::string& bytes);

}  // namespace geomloss::evaluation
