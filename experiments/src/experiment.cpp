#include "geomloss/experiments/experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "geomloss/datasets/dataset.h"
#include "geomloss/evaluation/plots.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/evaluation/tables_report.h"
#include "geomloss/experiments/aggregate.h"
#include "geomloss/experiments/experiment_steps.h"
#include "geomloss/experiments/run_length.h"
#include "geomloss/experiments/scene_difficulty.h"
#include "geomloss/experiments/step_runner.h"
#include "geomloss/experiments/weighting_check.h"
#include "geomloss/util/text_files.h"

namespace geomloss::experiments {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

namespace {

// The evaluations of one method on one dataset: one per seed, or one.
using MethodEvals = std::vector<SeedEvaluation>;

// "x m, q deg, r px (ranges)": the reprojection error third, "n/a" where no image observes a point;
// `u` the dataset's length unit ("units" without a scale).
std::string cell(const MethodAggregate& a, const std::string& u) {
  const bool px = !std::isnan(a.reprojection_px.median);
  const std::string reprojection = px ? fmt::format(", {:.3g} px", a.reprojection_px.median) : ", n/a px";
  if (a.seeds == 1) {
    return fmt::format("{:.3g} {}, {:.3g} deg{}", a.position_m.median, u, a.rotation_deg.median, reprojection);
  }
  return fmt::format("{:.3g} {}, {:.3g} deg{} ({:.3g}-{:.3g} {}, {:.3g}-{:.3g} deg{})", a.position_m.median, u,
                     a.rotation_deg.median, reprojection, a.position_m.min, a.position_m.max, u, a.rotation_deg.min,
                     a.rotation_deg.max,
                     px ? fmt::format(", {:.3g}-{:.3g} px", a.reprojection_px.min, a.reprojection_px.max) : "");
}

// JSON null for a value that is not available, "inf" for +inf (as summary.json writes it).
nlohmann::json number_or_null(double v) {
  if (std::isnan(v)) return nullptr;
  if (std::isinf(v) && v > 0) return "inf";
  return v;
}

std::string percent_cell(const MethodAggregate& a) {
  if (a.seeds == 1) return fmt::format("{:.1f}", 100 * a.accuracy.median);
  return fmt::format("{:.1f} ({:.1f}-{:.1f})", 100 * a.accuracy.median, 100 * a.accuracy.min, 100 * a.accuracy.max);
}

// `command` with the paths under `root` made relative to it, so the report reads the same
// wherever its folder is moved.
std::string relative_to_root(std::string command, const fs::path& root) {
  const std::string prefix = root.generic_string() + "/";
  for (std::size_t at = command.find(prefix); at != std::string::npos; at = command.find(prefix, at)) {
    command.erase(at, prefix.size());
  }
  return command;
}

// What the numbers of a finished plan say: its evaluations read back, then the report built
// section by section (tables, comparisons, checks, figures) and written with experiment.json.
struct ExperimentReport {
  const Plan& plan;
  const ExperimentLayout& at;
  const bool train_split;
  std::map<std::string, std::map<std::string, MethodEvals>> evals;  // dataset -> method -> per seed
  std::map<std::string, std::map<std::string, MethodEvals>> train_evals;  // the same on the training images
  std::vector<std::pair<double, ev::EvalSummary>> figure2_points;
  std::map<std::string, ev::Threshold> thresholds;
  std::map<std::string, std::string> unit;  // dataset -> its length unit

  ExperimentResult result;
  ev::TablesReportOptions report;
  nlohmann::json summary;
  ev::Table headline, accuracy, train_headline;
  ev::ReportSection findings{"Findings", {}};
  ev::ReportSection schedules{"Schedules (images seen = iterations x batch, a fine-tune's init included)", {}};
  ev::ReportSection scenes{"How far the test images are from the training images", {}};
  ev::ReportSection weighting{"Did the learned weighting learn? (s settles at log of its loss term)", {}};

  ExperimentReport(const Plan& p, const ExperimentLayout& layout)
      : plan(p), at(layout),
        train_split(std::find(p.splits.begin(), p.splits.end(), "train") != p.splits.end()),
        summary({{"title", p.title}, {"seeds", p.seeds}, {"datasets", nlohmann::json::object()}}) {
    report.title = plan.title;
    report.tables.paper_only_scenes = true;
    headline.title =
        "Median position, rotation and reprojection error (pixels of the full image, all observed points) over the "
        "test images: the median over seeds (the range)";
    headline.header = {ev::plain_cell("method")};
    accuracy.title = "Accuracy (% of test images strictly within the scene's threshold): the median over seeds (range)";
    accuracy.header = {ev::plain_cell("method")};
    train_headline.title =
        "On the training images (centre crops), median position, rotation and reprojection error: the median over "
        "seeds (the range); not compared with the test tables";
    train_headline.header = {ev::plain_cell("method")};
    for (const PlanDataset& d : plan.datasets) {
      for (const PlanMethod& m : plan.methods) {
        if (!m.uses_seed()) {
          evals[d.name][m.name].push_back(read_seed_evaluation(at.eval(d.name, m, 0), 0));
          continue;
        }
        for (std::uint64_t seed : plan.seeds) {
          evals[d.name][m.name].push_back(read_seed_evaluation(at.eval(d.name, m, seed), seed));
          if (train_split) train_evals[d.name][m.name].push_back(read_seed_evaluation(at.train_eval(d.name, m, seed), seed));
        }
      }
    }
    if (plan.figure2) {
      figure2_points = read_beta_sweep_points(at.figure2(), plan.figure2->betas).points;
    }

  }

  // The headline tables, each dataset's difficulty and each method's schedule.
  void add_tables() {
    for (const PlanDataset& d : plan.datasets) {
      const ev::Threshold t = d.threshold ? ev::Threshold{d.threshold->first, d.threshold->second} : ev::Threshold{2, 5};
      thresholds[d.name] = t;
      headline.header.push_back(ev::plain_cell(d.name));
      train_headline.header.push_back(ev::plain_cell(d.name));
      const SceneDifficulty sd = scene_difficulty(datasets::read_dataset(dataset_dir(d, at)));
      unit[d.name] = sd.unit;
      accuracy.header.push_back(
          ev::plain_cell(fmt::format("{} (< {:g} {}, {:g} deg)", d.name, t.position_m, sd.unit, t.rotation_deg)));
      report.tables.scene_thresholds[ev::scene_key(d.name)] = t;
      scenes.paragraphs.push_back(describe(sd, d.name));
      summary["datasets"][d.name] = {{"fingerprint", sd.fingerprint},
                                     {"nearest_training_camera_m", sd.median_nearest_centre_m},
                                     {"nearest_training_camera_fraction_of_extent", sd.nearest_fraction_of_extent},
                                     {"closest_looking_training_view_deg", sd.median_nearest_angle_deg},
                                     {"methods", nlohmann::json::object()}};
    }
    for (const PlanMethod& m : plan.methods) {
      std::vector<ev::TableCell> row = {ev::plain_cell(m.label)};
      std::vector<ev::TableCell> acc_row = {ev::plain_cell(m.label)};
      for (const PlanDataset& d : plan.datasets) {
        const MethodEvals& e = evals.at(d.name).at(m.name);
        const MethodAggregate a = aggregate(e, thresholds.at(d.name));
        row.push_back(ev::plain_cell(cell(a, unit.at(d.name))));
        acc_row.push_back(ev::plain_cell(percent_cell(a)));
        nlohmann::json per_seed = nlohmann::json::array();
        for (const SeedEvaluation& s : e) {
          per_seed.push_back({{"seed", s.seed}, {"eval_dir", fs::relative(s.dir, at.root).generic_string()},
                              {"median_position_m", s.summary.median_position_m},
                              {"median_rotation_deg", s.summary.median_rotation_deg},
                              {"median_reprojection_px", number_or_null(s.summary.median_reprojection_px)}});
        }
        summary["datasets"][d.name]["methods"][m.name] = {
            {"label", m.label}, {"seeds", a.seeds},
            {"median_position_m", a.position_m.median}, {"min_position_m", a.position_m.min},
            {"max_position_m", a.position_m.max}, {"median_rotation_deg", a.rotation_deg.median},
            {"min_rotation_deg", a.rotation_deg.min}, {"max_rotation_deg", a.rotation_deg.max},
            {"median_reprojection_px", number_or_null(a.reprojection_px.median)},
            {"min_reprojection_px", number_or_null(a.reprojection_px.min)},
            {"max_reprojection_px", number_or_null(a.reprojection_px.max)},
            {"accuracy", a.accuracy.median}, {"per_seed", per_seed}};
      }
      headline.rows.push_back(row);
      accuracy.rows.push_back(acc_row);
      if (train_split && m.uses_seed()) {
        std::vector<ev::TableCell> train_row = {ev::plain_cell(m.label)};
        for (const PlanDataset& d : plan.datasets) {
          const MethodAggregate a = aggregate(train_evals.at(d.name).at(m.name), thresholds.at(d.name));
          train_row.push_back(ev::plain_cell(cell(a, unit.at(d.name))));
          summary["datasets"][d.name]["methods"][m.name]["train_split"] = {
              {"median_position_m", a.position_m.median},
              {"median_rotation_deg", a.rotation_deg.median},
              {"median_reprojection_px", number_or_null(a.reprojection_px.median)}};
        }
        train_headline.rows.push_back(train_row);
      }
      schedules.paragraphs.push_back(m.label + ": " + plan.schedule(m) + ".");
    }

  }

  void add_comparisons() {
    // Comparisons, one sentence per error and dataset.
    nlohmann::json comparisons = nlohmann::json::array();
    for (const auto& [a, b] : plan.comparisons) {
      const PlanMethod& ma = plan.method(a);
      const PlanMethod& mb = plan.method(b);
      for (const PlanDataset& d : plan.datasets) {
        const auto& ea = evals.at(d.name).at(a);
        const auto& eb = evals.at(d.name).at(b);
        const auto has_reprojection = [](const MethodEvals& e) {
          return std::all_of(e.begin(), e.end(), [](const SeedEvaluation& s) { return s.summary.reprojection_images > 0; });
        };
        std::vector<std::pair<ErrorKind, const char*>> errors = {{ErrorKind::kPosition, "position"},
                                                                 {ErrorKind::kRotation, "rotation"}};
        if (has_reprojection(ea) && has_reprojection(eb)) errors.emplace_back(ErrorKind::kReprojection, "reprojection error");
        for (const auto& [kind, what] : errors) {
          const SeedComparison c = compare_methods(evals.at(d.name).at(a), evals.at(d.name).at(b), kind);
          const std::string sentence = d.name + ": " + describe(c, ma.label, mb.label, what) + ".";
          findings.paragraphs.push_back(sentence);
          result.findings.push_back(sentence);
          comparisons.push_back({{"dataset", d.name}, {"a", a}, {"b", b}, {"error", what},
                                 {"verdict", c.verdict == SeedComparison::Verdict::kABetter   ? a
                                             : c.verdict == SeedComparison::Verdict::kBBetter ? b
                                                                                              : "no clear difference"},
                                 {"test", c.test}, {"p", c.p}, {"p_reverse", c.p_reverse},
                                 {"median_a", c.median_a}, {"median_b", c.median_b}});
        }
      }
    }
    summary["comparisons"] = comparisons;

  }

  void add_learning_checks() {
    // Did PoseNet learn: each sigma run's medians against half the mean pose's.
    nlohmann::json learned = nlohmann::json::array();
    for (const PlanDataset& d : plan.datasets) {
      const auto& by_method = evals.at(d.name);
      const auto mean = std::find_if(plan.methods.begin(), plan.methods.end(),
                                     [](const PlanMethod& m) { return m.kind == MethodKind::kMeanPose; });
      if (mean == plan.methods.end()) break;
      const SeedEvaluation& floor = by_method.at(mean->name).front();
      for (const PlanMethod& m : plan.methods) {
        if (m.kind != MethodKind::kTrain || m.loss != "sigma" || !m.init.empty()) continue;
        std::size_t halved = 0;
        std::string per_seed;
        for (const SeedEvaluation& s : by_method.at(m.name)) {
          const double px = s.summary.median_position_m / floor.summary.median_position_m;
          const double pq = s.summary.median_rotation_deg / floor.summary.median_rotation_deg;
          halved += px <= 0.5 && pq <= 0.5 ? 1 : 0;
          per_seed += fmt::format("{}seed {}: {:.2f} / {:.2f}", per_seed.empty() ? "" : "; ", s.seed, px, pq);
        }
        const std::size_t n = by_method.at(m.name).size();
        const std::string sentence = fmt::format(
            "{}: {} has at most half the mean training pose's median errors (position and rotation) on {} of {} seeds "
            "(ratios position / rotation: {}).",
            d.name, m.label, halved, n, per_seed);
        findings.paragraphs.push_back(sentence);
        result.findings.push_back(sentence);
        learned.push_back({{"dataset", d.name}, {"method", m.name}, {"seeds_halved", halved}, {"seeds", n}});
      }
    }
    summary["posenet_halves_the_mean_pose"] = learned;

  }

  void add_weighting_checks() {
    // The learned weighting's log variances against log of their loss terms.
    nlohmann::json s_checks = nlohmann::json::array();
    for (const PlanDataset& d : plan.datasets) {
      for (const PlanMethod& m : plan.methods) {
        if (m.kind != MethodKind::kTrain || m.loss != "sigma") continue;
        for (std::uint64_t seed : plan.seeds) {
          const WeightingCheck w = check_learned_weighting(at.run(d.name, seed, m.name) / "log.jsonl");
          weighting.paragraphs.push_back(fmt::format("{}, {}, seed {}: {}", d.name, m.label, seed, describe(w)));
          s_checks.push_back({{"dataset", d.name}, {"method", m.name}, {"seed", seed}, {"s_x", w.s_x},
                              {"log_loss_x", w.log_loss_x}, {"s_q", w.s_q}, {"log_loss_q", w.log_loss_q},
                              {"settled", w.settled()}});
        }
      }
    }
    summary["learned_weighting"] = s_checks;

  }

  void add_against_iterations() {
    // Errors against training length: each length series at the iterations its runs took.
    if (!plan.against_iterations.empty()) {
      nlohmann::json lengths = nlohmann::json::object();
      for (const PlanDataset& d : plan.datasets) {
        std::vector<ev::LengthSeries> curves;
        for (const PlanLengthSeries& s : plan.against_iterations) {
          ev::LengthSeries curve{s.label, {}};
          nlohmann::json points = nlohmann::json::array();
          for (const std::string& name : s.methods) {
            std::vector<double> iterations;
            for (std::uint64_t seed : plan.seeds) iterations.push_back(static_cast<double>(iterations_run(at.run(d.name, seed, name))));
            const MethodAggregate a = aggregate(evals.at(d.name).at(name), thresholds.at(d.name));
            curve.points.push_back({ev::median(iterations), a.position_m.median, a.rotation_deg.median, a.reprojection_px.median});
            points.push_back({{"method", name}, {"iterations_per_seed", iterations},
                              {"median_position_m", a.position_m.median}, {"median_rotation_deg", a.rotation_deg.median},
                              {"median_reprojection_px", number_or_null(a.reprojection_px.median)}});
          }
          curves.push_back(std::move(curve));
          lengths[d.name][s.label] = points;
        }
        const std::string caption = fmt::format(
            "{}: median test errors against the iterations trained (each point the median over seeds)", d.name);
        report.key_figures.push_back(
            {caption, ev::plot_errors_against_length(curves, caption, unit.at(d.name), at.root / "plots" / ("against_iterations_" + d.name))});
      }
      summary["against_iterations"] = lengths;
    }

  }

  ExperimentResult write(const StepRunner& steps, double seconds) {
    ev::ReportSection about{"What this is", {fmt::format(
        "{} datasets x {} methods, {} seed(s) per trained method ({}). Numbers are from this run ({:.0f} s; {} of {} "
        "steps reused from an earlier run with the same commands). A sentence 'A beats B' needs, with 6 or more seeds, "
        "A's median error smaller on every seed, and with fewer a one-sided Wilcoxon signed-rank test on the "
        "per-image errors at p < 0.05 and A's median error smaller, both within every seed; otherwise the report "
        "says there is no clear difference. The reprojection error is each test image's median distance, in pixels "
        "of the full image, between its observed points projected with the label and with the predicted pose "
        "(docs/evaluation.md). The detailed tables and plots below show seed {}.",
        plan.datasets.size(), plan.methods.size(), plan.seeds.size(),
        fmt::join(plan.seeds.begin(), plan.seeds.end(), ", "), seconds,
        std::count_if(steps.records().begin(), steps.records().end(), [](const StepRecord& r) { return r.cached; }),
        steps.records().size(), plan.seeds.front())}};

    // Detailed tables and plots: the first seed's runs and every predictor.
    std::vector<fs::path> detail_dirs;
    for (const PlanDataset& d : plan.datasets) {
      for (const PlanMethod& m : plan.methods) detail_dirs.push_back(evals.at(d.name).at(m.name).front().dir);
    }
    if (plan.figure2 && !figure2_points.empty()) {
      const ev::PlotFiles f2 = ev::plot_beta_sweep(
          figure2_points, fmt::format("{}: median error against beta (paper Figure 2)", plan.figure2->dataset),
          at.root / "plots" / "figure2_beta_sweep", {}, unit.at(plan.figure2->dataset));
      report.key_figures.push_back({fmt::format("{}: median error against beta (paper Figure 2), seed {}",
                                                plan.figure2->dataset, plan.seeds.front()),
                                    f2});
    }
    report.headline = {{headline, "headline_errors"}, {accuracy, "headline_accuracy"}};
    if (train_split) report.headline.push_back({train_headline, "headline_train_errors"});
    report.preface = {about, findings, scenes, weighting, schedules};
    ev::ReportSection step_list{
        "Steps, commands and timings",
        {"Each command as run from this folder: paths inside it are relative to it (experiment.json has them as "
         "they ran)."}};
    for (const StepRecord& r : steps.records()) {
      step_list.paragraphs.push_back(fmt::format("{}: {} `{}`", r.name,
                                                 r.cached ? std::string("cached")
                                                          : fmt::format("{:.1f} s{}", r.seconds, r.resumed ? ", resumed" : ""),
                                                 relative_to_root(r.command, at.root)));
    }
    report.appendix = {step_list};
    const ev::TablesReportResult written = ev::write_tables_report(detail_dirs, at.root, report);

    summary["seconds"] = seconds;
    nlohmann::json step_json = nlohmann::json::array();
    for (const StepRecord& r : steps.records()) {
      step_json.push_back({{"name", r.name}, {"command", r.command}, {"seconds", r.seconds}, {"cached", r.cached},
                           {"resumed", r.resumed}, {"exit_code", r.exit_code}});
    }
    summary["steps"] = step_json;
    summary["findings"] = result.findings;
    util::write_text(at.root / "experiment.json", summary.dump(2) + "\n");
    result.seconds = seconds;
    result.index_md = at.root / "index.md";
    result.index_html = at.root / "index.html";
    for (const std::string& s : written.skipped) result.findings.push_back("note: " + s);
    return result;
  }
};

}  // namespace

ExperimentResult run_experiment(const Plan& plan, const ExperimentOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const ExperimentLayout at{fs::absolute(o.out).lexically_normal()};
  fs::create_directories(at.root);
  StepRunner steps(o.geomloss, o.force);
  const std::vector<ExperimentStep> planned = experiment_steps(plan, at, o.threads);
  steps.expect_steps(planned.size());
  // args() when the step runs: a control's length is read from a run that finished before it.
  for (const ExperimentStep& s : planned) steps.run(s.name, s.args(), s.out, s.done, s.kind);

  ExperimentReport r(plan, at);
  r.add_tables();
  r.add_comparisons();
  r.add_learning_checks();
  r.add_weighting_checks();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.add_against_iterations();
  return r.write(steps, seconds);
}

}  // namespace geomloss::experiments
