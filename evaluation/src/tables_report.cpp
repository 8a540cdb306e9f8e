// `geomloss tables` as a library call (tables_report.h).
#include "geomloss/evaluation/tables_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/util/text_files.h"

namespace geomloss::evaluation {

namespace fs = std::filesystem;

namespace {

void write_file(const fs::path& path, const std::string& text, TablesReportResult& result) {
  util::write_text(path, text);
  result.files.push_back(path);
}

void add_plot(const PlotFiles& files, TablesReportResult& result) {
  result.files.insert(result.files.end(), {files.png, files.svg, files.script});
}

// Unique slugs: a second "x" becomes "x-2".
class SlugSet {
 public:
  std::string make(const std::string& text) {
    const std::string base = file_slug(text);
    std::string slug = base;
    for (int i = 2; !used_.insert(slug).second; ++i) slug = base + "-" + std::to_string(i);
    return slug;
  }

 private:
  std::set<std::string> used_;
};

// settings[key] as a path, resolved against the evaluation directory when relative; empty
// when absent.
fs::path settings_path(const nlohmann::json& settings, const char* key, const fs::path& eval_dir) {
  if (!settings.is_object()) return {};
  const auto it = settings.find(key);
  if (it == settings.end() || !it->is_string() || it->get<std::string>().empty()) return {};
  const fs::path p = it->get<std::string>();
  return p.is_absolute() ? p : eval_dir / p;
}

// The dataset's length unit for axis labels: "m" for metric data, else "units" (an SfM model
// without a scale), also when the dataset cannot be read.
std::string units_of(const fs::path& dataset_dir) {
  if (dataset_dir.empty()) return "units";
  try {
    return datasets::read_dataset_metadata(dataset_dir / "metadata.json").units == "metres" ? "m" : "units";
  } catch (const std::exception&) {
    return "units";
  }
}

std::string run_caption(const TableRun& r) {
  return r.info.scene + ", " + r.info.method_label + (r.info.converged ? "" : " (did not converge)");
}

}  // namespace

std::string file_slug(const std::string& text) {
  std::string slug;
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      slug += static_cast<char>(std::tolower(u));
    } else if (!slug.empty() && slug.back() != '-') {
      slug += '-';
    }
  }
  while (!slug.empty() && slug.back() == '-') slug.pop_back();
  return slug.empty() ? "unnamed" : slug;
}

namespace {

// No table may mix data: the evaluations of one scene must all be of the same dataset (the
// same dataset_fingerprint; directories written before fingerprints are not checked).
void check_one_dataset_per_scene(const std::vector<TableRun>& runs) {
  std::map<std::string, const TableRun*> first;
  for (const TableRun& r : runs) {
    const std::string& fingerprint = r.info.dataset_fingerprint;
    if (fingerprint.empty()) continue;
    const auto [it, inserted] = first.emplace(scene_key(r.info.scene), &r);
    const std::string& other = it->second->info.dataset_fingerprint;
    if (!inserted && other != fingerprint) {
      throw std::invalid_argument("scene '" + r.info.scene + "': " + it->second->dir.string() + " evaluates dataset " +
                                  other + " but " + r.dir.string() + " evaluates dataset " + fingerprint +
                                  " (other images, labels or split): a table must not mix them");
    }
  }
}

}  // namespace

TablesReportResult write_tables_report(const std::vector<fs::path>& eval_dirs,
                                       const fs::path& report_dir,
                                       const TablesReportOptions& options) {
  if (eval_dirs.empty()) throw std::invalid_argument("no evaluation directories given");
  std::vector<TableRun> runs;
  const fs::path report_abs = fs::absolute(report_dir).lexically_normal();
  const auto shown = [&](const fs::path& p) { return shown_path(fs::absolute(p).lexically_normal().string(), report_abs); };
  for (const fs::path& dir : eval_dirs) {
    runs.push_back(load_table_run(dir));
    runs.back().shown_dir = shown(dir);
  }
  check_one_dataset_per_scene(runs);
  const PaperResults paper = read_paper_results(options.paper_results);
  TablesReportResult result;
  Report report;
  if (!options.title.empty()) report.title = options.title;
  report.preface = options.preface;
  report.headline = options.headline;
  report.key_figures = options.key_figures;
  report.appendix = options.appendix;
  for (const ReportTable& t : report.headline) {
    write_file(report_dir / (t.stem + ".md"), to_markdown(t.table), result);
    write_file(report_dir / (t.stem + ".csv"), to_csv(t.table), result);
  }
  for (const fs::path& dir : eval_dirs) report.sources.push_back(dir.string());
  fs::create_directories(report_dir / "plots");

  // Tables.
  SlugSet table_slugs;
  std::vector<ReportTable> tables;
  for (Table& t : loss_function_tables(runs, paper, options.tables)) {
    const std::string scene = t.title.substr(t.title.find(": ") + 2);
    tables.push_back({std::move(t), "loss_functions_" + table_slugs.make(scene)});
  }
  tables.push_back({scenes_table(runs, paper, options.tables), "scenes"});
  SlugSet mean_median_slugs;  // its own names: a scene has one of each kind of table
  for (Table& t : mean_median_tables(runs, paper)) {
    const std::string scene = t.title.substr(t.title.find(": ") + 2);
    tables.push_back({std::move(t), "mean_median_" + mean_median_slugs.make(scene)});
  }
  // The datasets the evaluations were made on, once each, beside the paper's Table 1.
  std::vector<DatasetRow> dataset_rows;
  std::set<std::string> dataset_dirs;
  for (const TableRun& r : runs) {
    const fs::path dir = settings_path(r.info.settings, "dataset_dir", r.dir);
    if (dir.empty() || !dataset_dirs.insert(fs::absolute(dir).lexically_normal().string()).second) continue;
    try {
      dataset_rows.push_back({datasets::dataset_name(dir), datasets::read_dataset_metadata(dir / "metadata.json")});
    } catch (const std::exception& e) {
      result.skipped.push_back(r.shown_dir + ": not in the datasets table: " + e.what());
    }
  }
  if (!dataset_rows.empty()) tables.push_back({datasets_table(dataset_rows, paper), "datasets"});
  for (const ReportTable& t : tables) {
    write_file(report_dir / (t.stem + ".md"), to_markdown(t.table), result);
    write_file(report_dir / (t.stem + ".tex"), to_latex(t.table), result);
    write_file(report_dir / (t.stem + ".csv"), to_csv(t.table), result);
  }
  report.tables = tables;

  // Error CDFs, one pair per scene, one curve per evaluation.
  std::vector<std::string> scenes;
  for (const TableRun& r : runs) {
    if (std::find(scenes.begin(), scenes.end(), r.info.scene) == scenes.end()) scenes.push_back(r.info.scene);
  }
  SlugSet plot_slugs;
  for (const std::string& scene : scenes) {
    std::vector<ErrorSeries> position, rotation, reprojection;
    std::string unit = "m";  // one dataset per scene (checked above): its runs share its units
    for (const TableRun& r : runs) {
      if (r.info.scene != scene) continue;
      unit = r.info.length_unit();
      ErrorSeries p{r.info.method_label + (r.info.converged ? "" : " (did not converge)"), {}};
      ErrorSeries q = p, px = p;
      for (const PoseResult& pr : r.results) {
        p.errors.push_back(position_error_m(pr));
        q.errors.push_back(rotation_error_deg(pr));
        if (pr.reprojection.available()) px.errors.push_back(pr.reprojection.median_px);
      }
      position.push_back(std::move(p));
      rotation.push_back(std::move(q));
      if (!px.errors.empty()) reprojection.push_back(std::move(px));
    }
    const std::string slug = plot_slugs.make(scene);
    const PlotFiles pf = plot_error_cdf(position, "position error (" + unit + ")",
                                        scene + ": cumulative distribution of position errors",
                                        report_dir / "plots" / ("cdf_position_" + slug),
                                        options.plots);
    const PlotFiles rf = plot_error_cdf(rotation, "rotation error (degrees)",
                                        scene + ": cumulative distribution of rotation errors",
                                        report_dir / "plots" / ("cdf_rotation_" + slug),
                                        options.plots);
    add_plot(pf, result);
    add_plot(rf, result);
    report.figures.push_back({scene + ": position error CDF", pf});
    report.figures.push_back({scene + ": rotation error CDF", rf});
    if (!reprojection.empty()) {
      const PlotFiles xf = plot_error_cdf(reprojection, "median reprojection error of an image (pixels, full image)",
                                          scene + ": cumulative distribution of reprojection errors",
                                          report_dir / "plots" / ("cdf_reprojection_" + slug), options.plots);
      add_plot(xf, result);
      report.figures.push_back({scene + ": reprojection error CDF (images that observe points)", xf});
    }
  }

  // Maps and training curves, per evaluation, where their data can be found.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const TableRun& r = runs[i];
    const std::string slug = plot_slugs.make(r.info.scene + "-" + r.info.method_label);
    const fs::path dataset_dir = settings_path(r.info.settings, "dataset_dir", r.dir);
    if (dataset_dir.empty()) {
      result.skipped.push_back(r.shown_dir + ": no camera map: summary.json has no settings.dataset_dir");
    } else {
      try {
        const datasets::Dataset dataset = datasets::read_dataset(dataset_dir);
        const PlotFiles f = plot_camera_map(dataset.scene, map_cameras(r.results),
                                            run_caption(r) + ": label (blue) and predicted (red) centres",
                                            report_dir / "plots" / ("map_" + slug), options.plots,
                                            options.max_map_points);
        add_plot(f, result);
        report.figures.push_back({run_caption(r) + ": camera centres, top-down", f});
      } catch (const std::exception& e) {
        result.skipped.push_back(r.shown_dir + ": no camera map: " + e.what());
      }
    }
    if (std::any_of(r.results.begin(), r.results.end(), [](const PoseResult& p) { return p.localized; })) {
      const PlotFiles f = plot_error_directions(r.results, run_caption(r) + ": errors in the label camera's axes",
                                                r.info.units.empty() ? units_of(dataset_dir) : r.info.length_unit(), report_dir / "plots" / ("directions_" + slug),
                                                options.plots);
      add_plot(f, result);
      report.figures.push_back({run_caption(r) + ": sideways error against yaw, vertical against pitch", f});
    }
    const fs::path run_dir = settings_path(r.info.settings, "run_dir", r.dir);
    if (run_dir.empty()) {
      // A reference predictor has no training to draw.
      if (is_trained_method(r.info.method)) {
        result.skipped.push_back(r.shown_dir + ": no training curves: summary.json has no settings.run_dir");
      }
    } else if (!fs::exists(run_dir / "log.jsonl")) {
      result.skipped.push_back(r.shown_dir + ": no training curves: " + shown(run_dir / "log.jsonl") +
                               " does not exist");
    } else {
      const TrainingLog log = read_training_log(run_dir / "log.jsonl");
      if (log.series.empty()) {
        result.skipped.push_back(r.shown_dir + ": no training curves: " + shown(run_dir / "log.jsonl") +
                                 " holds no values");
      } else {
        const PlotFiles f = plot_training_curves(log, run_caption(r) + ": training",
                                                 report_dir / "plots" / ("training_" + slug),
                                                 options.plots);
        add_plot(f, result);
        report.figures.push_back({run_caption(r) + ": training curves", f});
        if (log.skipped_values > 0) {
          result.skipped.push_back(fmt::format("{}: {} non-finite values in the log not drawn",
                                               shown(run_dir / "log.jsonl"), log.skipped_values));
        }
      }
    }
  }
  report.messages = result.skipped;
  write_report_index(report, report_dir);
  result.files.push_back(report_dir / "index.md");
  result.files.push_back(report_dir / "index.html");
  return result;
}

}  // namespace geomloss::evaluation
