// The "loss functions" and "scenes" tables (tables.h).
#include "geomloss/evaluation/tables.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "geomloss/sfm/errors.h"

namespace geomloss::evaluation {

namespace {

const char* const kMissing = "--";
const char* const kNotConverged = "does not converge";

std::string g9(double v) { return fmt::format("{:.9g}", v); }
std::string beta_text(double beta) { return fmt::format("{:g}", beta); }

std::string degrees_md(const std::string& v) { return v + "°"; }
std::string degrees_latex(const std::string& v) { return v + "$^\\circ$"; }

// `unit`: EvalInfo::length_unit of the scene's runs ("m", or "units" for a model without a scale).
std::string threshold_text(const Threshold& t, const std::string& unit = "m") {
  return fmt::format("{:g} {}, {:g}°", t.position_m, unit, t.rotation_deg);
}
std::string threshold_latex(const Threshold& t, const std::string& unit = "m") {
  return fmt::format("{:g}{}, {:g}$^\\circ$", t.position_m, unit == "m" ? "m" : " " + unit, t.rotation_deg);
}
std::string percent(double fraction) { return fmt::format("{:.1f}%", 100 * fraction); }

TableCell cell(std::string text, std::string latex, std::vector<std::string> csv) {
  return {std::move(text), std::move(latex), std::move(csv), 1};
}
TableCell missing_cell(std::size_t csv_fields = 1) {
  return {kMissing, kMissing, std::vector<std::string>(csv_fields, kMissing), 1};
}
TableCell not_converged_cell(int span, std::size_t csv_fields) {
  return {kNotConverged, kNotConverged, std::vector<std::string>(csv_fields, kNotConverged), span};
}

// The loss-functions rows, in the paper's order.
int loss_row_rank(const std::string& method) {
  const std::vector<std::string>& order = trained_methods();
  const auto it = std::find(order.begin(), order.end(), method);
  return it == order.end() ? -1 : static_cast<int>(it - order.begin());
}

struct RowLabel {
  std::string text, latex, csv;
};

RowLabel loss_row_label(const TableRun& run) {
  if (run.info.method == "beta") {
    const std::string b = beta_text(*run.beta);
    return {"β = " + b, "$\\beta = " + b + "$", "beta = " + b};
  }
  if (run.info.method == "sigma") return {"learned σ", "learned $\\sigma$", "learned sigma"};
  if (run.info.method == "reprojection") {
    return {"reprojection from scratch", "reprojection from scratch", "reprojection from scratch"};
  }
  if (run.info.method == "weighted-reprojection") {
    return {"learned weighting of reprojection, x and q", "learned weighting of reprojection, $x$ and $q$",
            "learned weighting of reprojection, x and q"};
  }
  return {"σ then reprojection", "$\\sigma$ then reprojection", "sigma then reprojection"};
}

// The scenes table's method columns, in order, with their titles.
struct MethodColumn {
  const char* method;
  const char* text;
  const char* latex;
};
const std::vector<MethodColumn>& method_columns() {
  static const std::vector<MethodColumn> columns = {
      {"beta", "β weight", "$\\beta$ weight"},
      {"sigma", "learned σ", "learned $\\sigma$"},
      {"reprojection", "reprojection", "reprojection"},
      {"sigma+reprojection", "σ then reprojection", "$\\sigma$ then reprojection"},
      {"weighted-reprojection", "learned weighting of reprojection", "learned weighting of reprojection"},
      {"mean-pose", "mean pose", "mean pose"},
      {"baseline", "baseline (structure-based)", "baseline (structure-based)"},
  };
  return columns;
}

std::vector<std::string> scenes_in_order(const std::vector<TableRun>& runs) {
  std::vector<std::string> scenes;
  std::set<std::string> seen;
  for (const TableRun& r : runs) {
    if (seen.insert(scene_key(r.info.scene)).second) scenes.push_back(r.info.scene);
  }
  return scenes;
}

void check_unique(const std::vector<TableRun>& runs) {
  std::map<std::string, const TableRun*> seen;
  for (const TableRun& r : runs) {
    const std::string key = scene_key(r.info.scene) + "\n" + r.info.method + "\n" + r.info.method_label + "\n" +
                            (r.beta ? g9(*r.beta) : "");
    const auto [it, fresh] = seen.emplace(key, &r);
    if (!fresh) {
      throw std::invalid_argument("two evaluations of scene '" + r.info.scene + "', method '" +
                                  r.info.method + "' (" + r.info.method_label + "): " +
                                  it->second->dir.string() + " and " + r.dir.string());
    }
  }
}

double accuracy_at(const TableRun& run, const Threshold& t) {
  for (const auto& [threshold, fraction] : run.summary.accuracy) {
    if (threshold.position_m == t.position_m && threshold.rotation_deg == t.rotation_deg) {
      return fraction;
    }
  }
  return summarize(run.results, {t}).accuracy.front().second;
}

// median x, median q, accuracy cells of a run (or "does not converge" across the three).
void append_measured(std::vector<TableCell>& row, const TableRun& run, const Threshold& t) {
  if (!run.info.converged) {
    row.push_back(not_converged_cell(3, 3));
    return;
  }
  const std::string x = format_fixed2(run.summary.median_position_m);
  const std::string q = format_fixed2(run.summary.median_rotation_deg);
  const double a = accuracy_at(run, t);
  row.push_back(cell(x, x, {g9(run.summary.median_position_m)}));
  row.push_back(cell(q, q, {g9(run.summary.median_rotation_deg)}));
  row.push_back(cell(percent(a), latex_escape(percent(a)), {g9(a)}));
}

void append_paper(std::vector<TableCell>& row, const PaperResults& paper, const TableRun& run,
                  const Threshold& t) {
  const PaperEntry* x =
      paper.find("Table 2", run.info.scene, run.info.method, run.beta, "median_position_m");
  const PaperEntry* q =
      paper.find("Table 2", run.info.scene, run.info.method, run.beta, "median_rotation_deg");
  const PaperEntry* a = paper.find("Table 2", run.info.scene, run.info.method, run.beta, "accuracy", t);
  for (const PaperEntry* e : {x, q, a}) {
    if (e != nullptr && e->not_converged) {
      row.push_back(not_converged_cell(3, 3));
      return;
    }
  }
  auto number = [&](const PaperEntry* e) {
    if (e == nullptr) return missing_cell();
    const std::string v = format_fixed2(*e->value);
    return cell(v, v, {g9(*e->value)});
  };
  row.push_back(number(x));
  row.push_back(number(q));
  if (a == nullptr) {
    row.push_back(missing_cell());
  } else {
    row.push_back(cell(percent(*a->value), latex_escape(percent(*a->value)), {g9(*a->value)}));
  }
}

std::string paper_note(const PaperResults& paper, const std::string& tables) {
  return "Columns marked \"reported in the paper\" hold the numbers published in " + paper.paper + ", " + tables +
         "; \"--\" where the paper gives none.";
}

// "x m, q°" for the scenes table ("x units, q°" for a dataset without a scale); "inf" for
// infinite medians.
TableCell pose_cell(double x, double q, const std::string& unit = "m") {
  const std::string xs = format_fixed2(x), qs = format_fixed2(q);
  return cell(xs + " " + unit + ", " + degrees_md(qs), xs + (unit == "m" ? "m" : " " + unit) + ", " + degrees_latex(qs),
              {g9(x), g9(q)});
}

// The run shown for a scene and method: the converged one with the smallest median position
// error (then rotation error); nullptr when none converged.
const TableRun* best_run(const std::vector<const TableRun*>& candidates) {
  const TableRun* best = nullptr;
  for (const TableRun* r : candidates) {
    if (!r->info.converged) continue;
    if (best == nullptr ||
        std::make_pair(r->summary.median_position_m, r->summary.median_rotation_deg) <
            std::make_pair(best->summary.median_position_m, best->summary.median_rotation_deg)) {
      best = r;
    }
  }
  return best;
}

}  // namespace

std::string format_fixed2(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{:.2f}", value);
}

TableRun load_table_run(const std::filesystem::path& eval_dir) {
  EvalRecord record = read_eval_dir(eval_dir);
  const std::string path = (eval_dir / "summary.json").string();
  TableRun run;
  run.dir = eval_dir;
  run.info = record.info;
  run.summary = summary_from_json(record.summary, path);
  const nlohmann::json& settings = run.info.settings;
  if (run.info.method == "beta") {
    const auto beta = settings.find("beta");
    if (beta == settings.end() || !beta->is_number()) {
      throw sfm::FormatError(path, "a \"beta\" evaluation needs a number at settings.beta");
    }
    run.beta = beta->get<double>();
  }
  if (const auto t = record.summary.find("accuracy_threshold"); t != record.summary.end() && !t->is_null()) {
    if (!t->is_object() || !t->contains("position_m") || !t->contains("rotation_deg") ||
        !(*t)["position_m"].is_number() || !(*t)["rotation_deg"].is_number()) {
      throw sfm::FormatError(path, "key 'accuracy_threshold': expected null or {\"position_m\", \"rotation_deg\"}");
    }
    run.dataset_threshold = Threshold{(*t)["position_m"].get<double>(), (*t)["rotation_deg"].get<double>()};
  }
  run.results = std::move(record.results);
  return run;
}

Threshold scene_threshold(const std::string& scene, const std::vector<TableRun>& runs,
                          const PaperResults& paper, const TableOptions& options) {
  const std::string key = scene_key(scene);
  if (const auto it = options.scene_thresholds.find(key); it != options.scene_thresholds.end()) {
    return it->second;
  }
  for (const TableRun& r : runs) {
    if (scene_key(r.info.scene) == key && r.dataset_threshold) return *r.dataset_threshold;
  }
  if (const std::optional<Threshold> t = paper.accuracy_threshold(scene)) return *t;
  return options.default_threshold;
}

std::vector<Table> loss_function_tables(const std::vector<TableRun>& runs,
                                        const PaperResults& paper, const TableOptions& options) {
  check_unique(runs);
  std::vector<Table> tables;
  for (const std::string& scene : scenes_in_order(runs)) {
    std::vector<const TableRun*> rows;
    for (const TableRun& r : runs) {
      if (scene_key(r.info.scene) == scene_key(scene) && loss_row_rank(r.info.method) >= 0) rows.push_back(&r);
    }
    if (rows.empty()) continue;
    std::stable_sort(rows.begin(), rows.end(), [](const TableRun* a, const TableRun* b) {
      if (loss_row_rank(a->info.method) != loss_row_rank(b->info.method)) {
        return loss_row_rank(a->info.method) < loss_row_rank(b->info.method);
      }
      return a->beta.value_or(0) < b->beta.value_or(0);
    });
    const Threshold t = scene_threshold(scene, runs, paper, options);
    Table table;
    table.title = "Loss functions: " + scene;
    // The measured columns in the scene's units; the paper's are metres.
    const std::string unit = rows.front()->info.length_unit();
    const std::string acc = "accuracy (< " + threshold_text(t, unit) + ")";
    const std::string acc_latex = "accuracy ($<$ " + threshold_latex(t, unit) + ")";
    const std::string paper_acc = "accuracy (< " + threshold_text(t) + ")";
    const std::string paper_acc_latex = "accuracy ($<$ " + threshold_latex(t) + ")";
    const std::string acc_csv = fmt::format("accuracy_{:g}m_{:g}deg", t.position_m, t.rotation_deg);
    const std::string paper_md = ", reported in the paper";
    table.header = {
        cell("loss", "loss", {"loss"}),
        cell("median x (" + unit + ")", "median $x$ (" + unit + ")", {"median_position_m"}),
        cell("median q (°)", "median $q$ ($^\\circ$)", {"median_rotation_deg"}),
        cell(acc, acc_latex, {acc_csv}),
        cell("median x (m)" + paper_md, "median $x$ (m)" + paper_md, {"paper_median_position_m"}),
        cell("median q (°)" + paper_md, "median $q$ ($^\\circ$)" + paper_md,
             {"paper_median_rotation_deg"}),
        cell(paper_acc + paper_md, paper_acc_latex + paper_md, {"paper_" + acc_csv}),
    };
    for (const TableRun* r : rows) {
      const RowLabel label = loss_row_label(*r);
      std::vector<TableCell> row{cell(label.text, label.latex, {label.csv})};
      append_measured(row, *r, t);
      append_paper(row, paper, *r, t);
      table.rows.push_back(std::move(row));
    }
    table.notes.push_back(paper_note(paper, "Table 2"));
    tables.push_back(std::move(table));
  }
  return tables;
}

namespace {

// The paper's number for a method in a scene: the first entries of Table 3 for the scene and
// method, else of Table 4. Missing when the paper has neither.
TableCell paper_scene_cell(const PaperResults& paper, const std::string& scene, const std::string& method) {
  const PaperEntry* x = nullptr;
  const PaperEntry* q = nullptr;
  for (const char* t : {"Table 3", "Table 4"}) {
    if (x != nullptr) break;
    for (const PaperEntry& e : paper.entries) {
      if (e.table != t || scene_key(e.scene) != scene_key(scene) || e.method != method) continue;
      if (e.quantity == "median_position_m" && x == nullptr) x = &e;
      if (e.quantity == "median_rotation_deg" && q == nullptr) q = &e;
    }
  }
  if ((x != nullptr && x->not_converged) || (q != nullptr && q->not_converged)) return not_converged_cell(1, 2);
  if (x != nullptr && q != nullptr) return pose_cell(*x->value, *q->value);
  return missing_cell(2);
}

// The paper's name of the column a method's numbers come from (Table 3's header, else Table
// 4's row), e.g. "Active Search (SIFT)" for "baseline"; empty when the paper has none.
std::string paper_column_name(const PaperResults& paper, const std::string& method) {
  for (const char* t : {"Table 3", "Table 4"}) {
    for (const PaperEntry& e : paper.entries) {
      if (e.table == t && e.method == method) return std::string(t) == "Table 3" ? e.column : e.row;
    }
  }
  return {};
}

TableCell paper_header(const PaperResults& paper, const std::string& method, const std::string& text,
                       const std::string& latex) {
  const std::string name = paper_column_name(paper, method);
  const std::vector<std::string> csv = {"paper_" + method + "_median_position_m",
                                        "paper_" + method + "_median_rotation_deg"};
  if (name.empty()) return cell(text + ", reported in the paper", latex + ", reported in the paper", csv);
  return cell("reported in the paper: " + name, "reported in the paper: " + latex_text(name), csv);
}

// The scene's "Area or Volume" of Table 3 ("5600 m²"); "--" when the paper has none.
TableCell area_cell(const PaperResults& paper, const std::string& scene) {
  for (const PaperEntry& e : paper.entries) {
    if (e.table != "Table 3" || scene_key(e.scene) != scene_key(scene)) continue;
    if (e.quantity == "area_m2" || e.quantity == "volume_m3") {
      const bool area = e.quantity == "area_m2";
      const std::string v = fmt::format("{:g}", *e.value);
      return cell(v + (area ? " m²" : " m³"), v + (area ? " m$^2$" : " m$^3$"), {g9(*e.value)});
    }
  }
  return missing_cell();
}

}  // namespace

Table scenes_table(const std::vector<TableRun>& runs, const PaperResults& paper, const TableOptions& options) {
  check_unique(runs);
  std::vector<const MethodColumn*> present;
  for (const MethodColumn& m : method_columns()) {
    if (std::any_of(runs.begin(), runs.end(), [&](const TableRun& r) { return r.info.method == m.method; })) {
      present.push_back(&m);
    }
  }
  // The paper's other Table 3 columns, in the file's order.
  std::vector<std::string> paper_only;
  for (const PaperEntry& e : paper.entries) {
    if (e.table != "Table 3" || e.method.empty()) continue;
    const bool shown = std::any_of(present.begin(), present.end(), [&](const MethodColumn* m) {
      return m->method == e.method;
    });
    if (!shown && std::find(paper_only.begin(), paper_only.end(), e.method) == paper_only.end()) {
      paper_only.push_back(e.method);
    }
  }
  Table table;
  table.title = "Scenes: median position and rotation error";
  table.header.push_back(cell("scene", "scene", {"scene"}));
  table.header.push_back(cell("area or volume, reported in the paper", "area or volume, reported in the paper",
                              {"paper_area_or_volume"}));
  for (const MethodColumn* m : present) {
    const std::string id = m->method;
    table.header.push_back(cell(m->text, m->latex, {id + "_median_position_m", id + "_median_rotation_deg"}));
    table.header.push_back(paper_header(paper, id, m->text, m->latex));
  }
  for (const std::string& method : paper_only) table.header.push_back(paper_header(paper, method, method, method));

  auto paper_cells = [&](std::vector<TableCell>& row, const std::string& scene) {
    for (const std::string& method : paper_only) row.push_back(paper_scene_cell(paper, scene, method));
  };
  for (const std::string& scene : scenes_in_order(runs)) {
    std::vector<TableCell> row{plain_cell(scene), area_cell(paper, scene)};
    for (const MethodColumn* m : present) {
      std::vector<const TableRun*> candidates;
      for (const TableRun& r : runs) {
        if (scene_key(r.info.scene) == scene_key(scene) && r.info.method == m->method) candidates.push_back(&r);
      }
      const TableRun* best = best_run(candidates);
      if (candidates.empty()) {
        row.push_back(missing_cell(2));
      } else if (best == nullptr) {
        row.push_back(not_converged_cell(1, 2));
      } else {
        row.push_back(pose_cell(best->summary.median_position_m, best->summary.median_rotation_deg, best->info.length_unit()));
        if (candidates.size() > 1) {
          // The method's id, not its title: notes go into LaTeX as text, where a Greek
          // letter would need extra packages.
          table.notes.push_back(fmt::format("{}, {}: the best of {} runs is shown, {} ({}).", scene,
                                            m->method, candidates.size(), best->info.method_label,
                                            best->shown_dir.empty() ? best->dir.string() : best->shown_dir));
        }
      }
      row.push_back(paper_scene_cell(paper, scene, m->method));
    }
    paper_cells(row, scene);
    table.rows.push_back(std::move(row));
  }
  if (options.paper_only_scenes) {
    std::vector<std::string> seen;
    for (const std::string& scene : scenes_in_order(runs)) seen.push_back(scene_key(scene));
    std::size_t added = 0;
    for (const PaperEntry& e : paper.entries) {
      if ((e.table != "Table 3" && e.table != "Table 4") || e.method.empty() ||
          std::find(seen.begin(), seen.end(), scene_key(e.scene)) != seen.end()) {
        continue;
      }
      seen.push_back(scene_key(e.scene));
      std::vector<TableCell> row{plain_cell(e.scene), area_cell(paper, e.scene)};
      bool any = false;
      for (const MethodColumn* m : present) {
        row.push_back(missing_cell(2));
        row.push_back(paper_scene_cell(paper, e.scene, m->method));
        any = any || row.back().text != missing_cell(2).text;
      }
      const std::size_t before = row.size();
      paper_cells(row, e.scene);
      for (std::size_t i = before; i < row.size(); ++i) any = any || row[i].text != missing_cell(2).text;
      if (any) {
        table.rows.push_back(std::move(row));
        ++added;
      }
    }
    if (added > 0) {
      table.notes.push_back(added == 1 ? std::string("The last row is a scene of the paper with no evaluation here: "
                                                     "only its \"reported in the paper\" columns are filled.")
                                       : fmt::format("The last {} rows are scenes of the paper with no evaluation "
                                                     "here: only their \"reported in the paper\" columns are filled.",
                                                     added));
    }
  }
  table.notes.push_back(paper_note(paper, "Tables 3 and 4"));
  return table;
}

std::vector<Table> mean_median_tables(const std::vector<TableRun>& runs, const PaperResults& paper) {
  check_unique(runs);
  std::vector<Table> tables;
  for (const std::string& scene : scenes_in_order(runs)) {
    std::vector<const PaperEntry*> entries;
    for (const PaperEntry& e : paper.entries) {
      if (e.table == "Table 4" && scene_key(e.scene) == scene_key(scene)) entries.push_back(&e);
    }
    if (entries.empty()) continue;
    Table table;
    table.title = "Mean and median errors: " + scene;
    table.header = {cell("method", "method", {"method"}),
                    cell("mean x (m)", "mean $x$ (m)", {"mean_position_m"}),
                    cell("median x (m)", "median $x$ (m)", {"median_position_m"}),
                    cell("mean q (°)", "mean $q$ ($^\\circ$)", {"mean_rotation_deg"}),
                    cell("median q (°)", "median $q$ ($^\\circ$)", {"median_rotation_deg"})};
    auto number = [](std::optional<double> v) {
      if (!v) return missing_cell();
      const std::string t = format_fixed2(*v);
      return cell(t, t, {g9(*v)});
    };
    for (const TableRun& r : runs) {
      if (scene_key(r.info.scene) != scene_key(scene)) continue;
      std::vector<TableCell> row{plain_cell(r.info.method_label)};
      if (!r.info.converged) {
        row.push_back(not_converged_cell(4, 4));
      } else {
        const EvalSummary& s = r.summary;
        for (double v : {s.mean_position_m, s.median_position_m, s.mean_rotation_deg, s.median_rotation_deg}) {
          row.push_back(number(v));
        }
      }
      table.rows.push_back(std::move(row));
    }
    // The paper's rows, in its order.
    std::vector<std::string> rows;
    for (const PaperEntry* e : entries) {
      if (std::find(rows.begin(), rows.end(), e->row) == rows.end()) rows.push_back(e->row);
    }
    for (const std::string& name : rows) {
      std::vector<TableCell> row{cell(name + " (paper)", latex_text(name) + " (paper)", {"paper: " + name})};
      for (const char* q : {"mean_position_m", "median_position_m", "mean_rotation_deg", "median_rotation_deg"}) {
        std::optional<double> v;
        for (const PaperEntry* e : entries) {
          if (e->row == name && e->quantity == q && e->value) v = e->value;
        }
        row.push_back(number(v));
      }
      table.rows.push_back(std::move(row));
    }
    table.notes.push_back("Rows marked (paper) are the paper's Table 4 (" + paper.paper +
                          "); a mean is infinite when an image failed.");
    tables.push_back(std::move(table));
  }
  return tables;
}

std::string paper_dataset_name(datasets::SourceFormat format) {
  switch (format) {
    case datasets::SourceFormat::kCambridge: return "Cambridge Landmarks";
    case datasets::SourceFormat::kSevenScenes: return "7 Scenes";
    case datasets::SourceFormat::kDubrovnik: return "Dubrovnik 6K";
    default: return {};
  }
}

Table datasets_table(const std::vector<DatasetRow>& datasets, const PaperResults& paper) {
  Table table;
  table.title = "Datasets: the imported counts beside the paper's Table 1";
  table.header = {cell("dataset", "dataset", {"dataset"}),
                  cell("format", "format", {"source_format"}),
                  cell("train images", "train images", {"train_images"}),
                  cell("test images", "test images", {"test_images"}),
                  cell("3-D points", "3-D points", {"points_3d"}),
                  cell("paper's dataset", "paper's dataset", {"paper_dataset"}),
                  cell("scenes, reported in the paper", "scenes, reported in the paper", {"paper_scenes"}),
                  cell("train images, reported in the paper", "train images, reported in the paper",
                       {"paper_train_images"}),
                  cell("test images, reported in the paper", "test images, reported in the paper",
                       {"paper_test_images"}),
                  cell("3-D points, reported in the paper", "3-D points, reported in the paper", {"paper_points_3d"})};
  auto count = [](double v) {
    const std::string t = fmt::format("{:.0f}", v);
    return cell(t, t, {t});
  };
  for (const DatasetRow& d : datasets) {
    const datasets::DatasetCounts& c = d.metadata.counts;
    std::vector<TableCell> row{plain_cell(d.name), plain_cell(datasets::source_format_name(d.metadata.source_format)),
                               count(static_cast<double>(c.train)), count(static_cast<double>(c.test)),
                               count(static_cast<double>(c.points))};
    const std::string family = paper_dataset_name(d.metadata.source_format);
    row.push_back(family.empty() ? missing_cell() : plain_cell(family));
    for (const char* q : {"scenes", "train_images", "test_images", "points_3d"}) {
      const PaperEntry* e = family.empty() ? nullptr : paper.find("Table 1", family, "", std::nullopt, q);
      row.push_back(e == nullptr ? missing_cell() : count(*e->value));
    }
    table.rows.push_back(std::move(row));
  }
  table.notes.push_back("The paper's counts (" + paper.paper +
                        ", Table 1) are for the whole dataset, all its scenes; ours for the folder imported.");
  return table;
}

}  // namespace geomloss::evaluation
