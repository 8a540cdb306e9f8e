// `geomloss tables --out REPORT_DIR EVAL_DIR...`: the paper's tables, the error CDFs, camera
// maps, training curves and a report index from evaluation directories (docs/evaluation.md).
// The work is evaluation::write_tables_report; this file maps options onto it.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/evaluation/tables_report.h"

namespace geomloss::apps {
namespace {

namespace ev = geomloss::evaluation;

struct TablesOptions {
  std::string out;
  std::vector<std::string> eval_dirs;
  std::string paper = ev::default_paper_results_path().string();
  std::vector<std::string> thresholds;
  std::string default_threshold = "2,5";
  int width = 800;
  int height = 600;
  std::size_t max_map_points = 20000;
  bool paper_scenes = false;
  bool quiet = false;
};

// "POS,ROT" in metres and degrees, both positive.
ev::Threshold parse_threshold(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  std::size_t used_p = 0, used_r = 0;
  double p = 0, r = 0;
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    p = std::stod(text.substr(0, comma), &used_p);
    r = std::stod(text.substr(comma + 1), &used_r);
  } catch (const std::exception&) {
    used_p = 0;
  }
  if (used_p != comma || comma == std::string::npos || used_r != text.size() - comma - 1 ||
      !(p > 0) || !(r > 0)) {
    throw std::invalid_argument(fmt::format(
        "{} '{}': expected POSITION_M,ROTATION_DEG with two positive numbers, e.g. 2,5", option, text));
  }
  return {p, r};
}

void run_tables(const TablesOptions& o) {
  ev::TablesReportOptions options;
  options.paper_results = o.paper;
  options.tables.default_threshold = parse_threshold(o.default_threshold, "--default-threshold");
  for (const std::string& t : o.thresholds) {
    const auto eq = t.rfind('=');
    if (eq == std::string::npos || eq == 0) {
      throw std::invalid_argument("--threshold '" + t + "': expected SCENE=POSITION_M,ROTATION_DEG");
    }
    options.tables.scene_thresholds[ev::scene_key(t.substr(0, eq))] =
        parse_threshold(t.substr(eq + 1), "--threshold " + t.substr(0, eq));
  }
  options.plots.width = o.width;
  options.plots.height = o.height;
  options.max_map_points = o.max_map_points;
  options.tables.paper_only_scenes = o.paper_scenes;
  std::vector<std::filesystem::path> dirs(o.eval_dirs.begin(), o.eval_dirs.end());
  const ev::TablesReportResult result = ev::write_tables_report(dirs, o.out, options);
  if (!o.quiet) {
    for (const std::string& s : result.skipped) std::cerr << "tables: skipped: " << s << "\n";
    std::cout << fmt::format("tables: wrote {} files from {} evaluations; open {}\n",
                             result.files.size(), dirs.size(),
                             (std::filesystem::path(o.out) / "index.html").string());
  }
}

}  // namespace

void add_tables_command(CLI::App& app) {
  auto o = std::make_shared<TablesOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tables",
      "The paper's tables (Markdown, LaTeX, CSV), error CDFs, camera maps, training curves and a "
      "report index (index.md, self-contained index.html) from evaluation directories written by "
      "`geomloss eval` or `geomloss localize` (docs/evaluation.md)");
  cmd->add_option("--out", o->out, "Report directory to write (created; files in it are replaced)")
      ->required();
  cmd->add_option("eval_dirs", o->eval_dirs,
                  "Evaluation directories (each holds summary.json and per_image.csv)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--paper", o->paper,
                  "The paper's numbers for the \"reported in the paper\" columns "
                  "(JSON, docs/evaluation.md)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--threshold", o->thresholds,
                  "SCENE=POSITION_M,ROTATION_DEG: the accuracy threshold of SCENE's loss-functions "
                  "table (repeatable; scene names compared without case and punctuation)");
  cmd->add_option("--default-threshold", o->default_threshold,
                  "POSITION_M,ROTATION_DEG for scenes without --threshold or a threshold in the "
                  "paper file")
      ->capture_default_str();
  cmd->add_option("--width", o->width, "Plot width (pixels)")->check(CLI::Range(16, 10000))->capture_default_str();
  cmd->add_option("--height", o->height, "Plot height (pixels)")->check(CLI::Range(16, 10000))->capture_default_str();
  cmd->add_option("--max-map-points", o->max_map_points,
                  "Scene points drawn behind each camera map at most (every k-th; 0: none)")
      ->capture_default_str();
  cmd->add_flag("--paper-scenes", o->paper_scenes,
                 "Also list the paper's scenes that no evaluation covers in the scenes table, with "
                 "only the paper's numbers");
  cmd->add_flag("--quiet", o->quiet, "Print nothing on success");
  cmd->callback([o] { run_tables(*o); });
}

}  // namespace geomloss::apps
