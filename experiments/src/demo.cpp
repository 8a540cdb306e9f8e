#include "geomloss/experiments/demo.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "geomloss/evaluation/paper_results.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/experiments/step_runner.h"

namespace geomloss::experiments {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

std::vector<DemoScene> demo_scenes(bool quick) {
  DemoScene street;
  street.preset = "street";
  street.scene = "synthetic-street";
  street.threshold_m = 5;
  street.threshold_deg = 10;
  DemoScene room = street;
  room.preset = "room";
  room.scene = "synthetic-room";
  room.threshold_m = 0.5;
  for (DemoScene* s : {&street, &room}) {
    s->lr = 1e-3;
    if (quick) {
      s->train_images = 160, s->test_images = 40, s->width = 160, s->height = 120;
      s->resize = 64, s->crop = 56, s->batch = 16, s->iterations = 150, s->finetune_iterations = 60;
    } else {
      s->train_images = 480, s->test_images = 120, s->width = 320, s->height = 240;
      s->resize = 96, s->crop = 88, s->batch = 32, s->iterations = 500, s->finetune_iterations = 200;
    }
  }
  return {street, room};
}

namespace {

// One evaluated method of a scene: its summary.json, read back and checked.
struct MethodResult {
  ev::EvalSummary summary;
  ev::EvalInfo info;
};

struct SceneEvals {
  DemoScene config;
  std::map<std::string, fs::path> dirs;  // method -> eval dir
  std::map<std::string, MethodResult> results;
};

MethodResult read_method(const fs::path& eval_dir) {
  const ev::EvalRecord record = ev::read_eval_dir(eval_dir);
  return {ev::summary_from_json(record.summary, (eval_dir / "summary.json").string()), record.info};
}

std::string errors_text(const MethodResult& r) {
  return fmt::format("{:.2f} m / {:.1f} deg", r.summary.median_position_m, r.summary.median_rotation_deg);
}

// How a's median errors compare with b's: "better in both position and rotation", "worse in
// both ...", or "better in position, worse in rotation" (and the reverse).
std::string compare(const MethodResult& a, const MethodResult& b) {
  const bool x = a.summary.median_position_m < b.summary.median_position_m;
  const bool q = a.summary.median_rotation_deg < b.summary.median_rotation_deg;
  if (x && q) return "better in both position and rotation";
  if (!x && !q) return "worse in both position and rotation";
  return x ? "better in position, worse in rotation" : "worse in position, better in rotation";
}

std::vector<ev::ReportSection> findings(const std::vector<SceneEvals>& scenes, const std::vector<StepRecord>& steps,
                                        bool quick, double total_seconds) {
  std::vector<ev::ReportSection> out;
  ev::ReportSection what{"What this is", {}};
  what.paragraphs.push_back(fmt::format(
      "`geomloss demo{}` rendered two synthetic scenes (a street like Cambridge Landmarks, a room like "
      "7-Scenes), trained the compact PoseNet with each of the paper's losses, evaluated every run on the "
      "test sequences and ran the structure-based baseline on the same images. Numbers below are from this "
      "run ({:.0f} s, {} of {} steps reused from an earlier run with the same commands); the paper's published numbers are in the scenes table, "
      "marked 'reported in the paper'. Synthetic scenes are small and the networks tiny and briefly trained, "
      "so compare methods with each other, not with the paper's absolute errors.",
      quick ? " --quick" : "", total_seconds,
      std::count_if(steps.begin(), steps.end(), [](const StepRecord& r) { return r.cached; }), steps.size()));
  out.push_back(what);

  ev::ReportSection q{"Findings", {}};
  for (const SceneEvals& s : scenes) {
    const auto& m = s.results;
    auto has = [&](const char* k) { return m.count(k) > 0; };
    std::string p = s.config.scene + ": ";
    if (has("mean-pose")) p += "the mean training pose is off by " + errors_text(m.at("mean-pose")) + ". ";
    if (has("beta") && has("sigma")) {
      p += fmt::format("Learned weighting ({}) is {} than beta = 500 ({}). ", errors_text(m.at("sigma")),
                       compare(m.at("sigma"), m.at("beta")), errors_text(m.at("beta")));
    }
    if (has("reprojection")) {
      const auto& r = m.at("reprojection");
      const bool conv = r.info.converged;
      const bool useless = has("mean-pose") && compare(r, m.at("mean-pose")).rfind("worse in both", 0) == 0;
      if (!conv) {
        p += fmt::format("Reprojection from scratch did not converge ({}). ", errors_text(r));
      } else if (useless) {
        p += fmt::format("Reprojection from scratch lowered its loss but its poses ({}) are worse than the mean "
                         "training pose: it did not learn the pose. ",
                         errors_text(r));
      } else {
        p += fmt::format("Reprojection from scratch trained ({}). ", errors_text(r));
      }
    }
    if (has("sigma+reprojection") && has("sigma")) {
      p += fmt::format("Fine-tuning the sigma model with reprojection is {} than sigma alone ({} vs {}). ",
                       compare(m.at("sigma+reprojection"), m.at("sigma")), errors_text(m.at("sigma+reprojection")),
                       errors_text(m.at("sigma")));
    }
    if (has("baseline")) {
      const auto& b = m.at("baseline");
      p += fmt::format("The SIFT + P3P baseline reaches {} with {} of {} queries failed", errors_text(b),
                       b.summary.failed, b.summary.count);
      if (has("sigma")) {
        const double ratio = m.at("sigma").summary.median_position_m / b.summary.median_position_m;
        p += fmt::format(", {:.0f}x more accurate in position than learned-sigma PoseNet", ratio);
      }
      p += ". ";
    }
    q.paragraphs.push_back(p);
  }
  out.push_back(q);

  ev::ReportSection speed{"Speed per image", {}};
  for (const SceneEvals& s : scenes) {
    const auto& m = s.results;
    if (!m.count("sigma") || !m.count("baseline")) continue;
    const double posenet_ms = 1000.0 / std::max(1e-9, m.at("sigma").summary.images_per_s);
    const double baseline_ms = 1000.0 / std::max(1e-9, m.at("baseline").summary.images_per_s);
    speed.paragraphs.push_back(fmt::format(
        "{}: PoseNet (compact, {}x{} crop, batch 1, CPU) {:.2f} ms per image; the baseline {:.1f} ms per query "
        "({:.0f}x slower). The paper states about 5 ms for PoseNet on a GPU and over 100 ms for SIFT methods.",
        s.config.scene, s.config.crop, s.config.crop, posenet_ms, baseline_ms, baseline_ms / posenet_ms));
  }
  if (!speed.paragraphs.empty()) out.push_back(speed);

  ev::ReportSection timing{"Steps and timings", {}};
  for (const StepRecord& r : steps) {
    timing.paragraphs.push_back(fmt::format("{}: {} ({}) `{}`", r.name,
                                            r.cached ? "cached" : fmt::format("{:.1f} s", r.seconds),
                                            r.exit_code == 0 ? "ok" : fmt::format("exit {}", r.exit_code),
                                            r.command));
  }
  out.push_back(timing);
  return out;
}

}  // namespace

DemoResult run_demo(const DemoOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path root = fs::absolute(o.out).lexically_normal();
  fs::create_directories(root);
  StepRunner steps(o.geomloss, o.force);
  const std::string threads = std::to_string(o.threads);
  std::vector<SceneEvals> scenes;
  std::vector<fs::path> eval_dirs;
  ev::TablesReportOptions report_options;
  // The synthetic scenes are not the paper's: list the paper's scenes under them, so its
  // published numbers stand beside ours instead of "--" in every paper column.
  report_options.tables.paper_only_scenes = true;
  for (const DemoScene& c : demo_scenes(o.quick)) {
    SceneEvals se;
    se.config = c;
    const fs::path data = root / "data" / c.scene;
    steps.run(c.scene + ": synthesise",
              {"synth", "--preset", c.preset, "--out", data.string(), "--train", std::to_string(c.train_images), "--test",
               std::to_string(c.test_images), "--width", std::to_string(c.width), "--height", std::to_string(c.height),
               "--preview", "--overwrite", "--threads", threads},
              data, data / "metadata.json");
    const std::vector<std::string> common = {"--data", data.string(), "--backbone", "compact", "--batch",
                                             std::to_string(c.batch), "--resize", std::to_string(c.resize),
                                             "--crop", std::to_string(c.crop), "--threads", threads, "--log-every", "10", "--checkpoint-every", "100"};
    // beta and sigma train with the config's rate; the reprojection runs with the paper's
    // 1e-4 (a larger rate throws a fine-tuned model off its initialisation: pixel residuals
    // of near points are large).
    struct RunSpec {
      std::string method;
      std::vector<std::string> extra;
    };
    const fs::path runs = root / "runs" / c.scene;
    const std::string sigma_dir = (runs / "sigma").string();
    const std::string lr = fmt::format("{:g}", c.lr);
    const std::vector<RunSpec> specs = {
        {"beta", {"--loss", "beta", "--beta", "500", "--iterations", std::to_string(c.iterations), "--lr", lr}},
        {"sigma", {"--loss", "sigma", "--iterations", std::to_string(c.iterations), "--lr", lr}},
        {"reprojection", {"--loss", "reprojection", "--iterations", std::to_string(c.finetune_iterations), "--lr", "1e-4"}},
        {"sigma+reprojection",
         {"--loss", "reprojection", "--init", sigma_dir, "--iterations", std::to_string(c.finetune_iterations),
          "--lr", "1e-4"}},
    };
    for (const RunSpec& spec : specs) {
      const fs::path run = runs / spec.method;
      std::vector<std::string> args = {"train"};
      args.insert(args.end(), common.begin(), common.end());
      args.insert(args.end(), spec.extra.begin(), spec.extra.end());
      args.insert(args.end(), {"--out", run.string()});
      steps.run(c.scene + ": train " + spec.method, args, run, run / "summary.json");
      const fs::path eval = root / "evals" / c.scene / spec.method;
      steps.run(c.scene + ": eval " + spec.method,
                {"eval", "--data", data.string(), "--run", run.string(), "--out", eval.string(), "--scene", c.scene,
                 "--threads", threads},
                eval, eval / "summary.json");
      se.dirs[spec.method] = eval;
    }
    const fs::path mean = root / "evals" / c.scene / "mean-pose";
    steps.run(c.scene + ": eval mean pose",
              {"eval", "--data", data.string(), "--mean-pose", "--out", mean.string(), "--scene", c.scene}, mean,
              mean / "summary.json");
    se.dirs["mean-pose"] = mean;
    const fs::path baseline = root / "evals" / c.scene / "baseline";
    steps.run(c.scene + ": localize (baseline)",
              {"localize", "--data", data.string(), "--out", baseline.string(), "--scene", c.scene, "--threads", threads},
              baseline,
              baseline / "summary.json");
    se.dirs["baseline"] = baseline;
    for (const auto& [method, dir] : se.dirs) {
      se.results[method] = read_method(dir);
      eval_dirs.push_back(dir);
    }
    report_options.tables.scene_thresholds[ev::scene_key(c.scene)] = {c.threshold_m, c.threshold_deg};
    scenes.push_back(std::move(se));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report_options.title = "geomloss demo: geometric loss functions for camera pose regression";
  report_options.preface = findings(scenes, steps.records(), o.quick, seconds);
  const auto written = ev::write_tables_report(eval_dirs, root, report_options);
  // The machine-readable version of what the report says, for scripts and the end-to-end test.
  nlohmann::json demo = {{"quick", o.quick}, {"seconds", seconds}, {"steps", nlohmann::json::array()},
                         {"scenes", nlohmann::json::object()}};
  for (const auto& r : steps.records()) {
    demo["steps"].push_back({{"name", r.name}, {"command", r.command}, {"seconds", r.seconds}, {"cached", r.cached},
                             {"exit_code", r.exit_code}});
  }
  for (const auto& s : scenes) {
    for (const auto& [method, dir] : s.dirs) demo["scenes"][s.config.scene][method] = dir.string();
  }
  std::ofstream(root / "demo.json") << demo.dump(2) << "\n";
  DemoResult result;
  result.seconds = seconds;
  result.index_md = root / "index.md";
  result.index_html = root / "index.html";
  for (const auto& sec : report_options.preface) {
    if (sec.heading != "Findings" && sec.heading != "Speed per image") continue;
    result.findings.insert(result.findings.end(), sec.paragraphs.begin(), sec.paragraphs.end());
  }
  result.skipped = written.skipped;
  return result;
}

}  // namespace geomloss::experiments
