// `geomloss demo`: the paper's experiment on the embedded synthetic scenes, end to end
// (docs/reproducing.md). Every step is a `geomloss` command run as a child process and
// printed, so a reader can rerun any of them by hand; a step whose command line and output are
// unchanged since the last demo is reused (the cache key is the command line itself).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "torch_commands.h"
#include "step_runner.h"
#include "geomloss/evaluation/paper_results.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/evaluation/tables_report.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

struct DemoOptions {
  std::string out = "demo-out";
  bool quick = false;
  bool force = false;
  int threads = 0;
};

// One scene's sizes and schedule. Limits on two cores: the full demo 15 minutes (it takes about
// 4), --quick 3 (it takes about 1; the end-to-end test runs it).
struct SceneConfig {
  std::string preset, scene;
  int train = 0, test = 0, width = 0, height = 0;
  int resize = 0, crop = 0, batch = 0;
  int iterations = 0;          // beta and sigma
  int finetune_iterations = 0; // reprojection, from scratch and from sigma
  double lr = 0;
  double threshold_m = 0, threshold_deg = 0;  // the loss-functions table's accuracy column
};

std::vector<SceneConfig> scene_configs(bool quick) {
  if (quick) {
    return {{"street", "synthetic-street", 160, 40, 160, 120, 64, 56, 16, 150, 60, 1e-3, 5, 10},
            {"room", "synthetic-room", 160, 40, 160, 120, 64, 56, 16, 150, 60, 1e-3, 0.5, 10}};
  }
  return {{"street", "synthetic-street", 480, 120, 320, 240, 96, 88, 32, 500, 200, 1e-3, 5, 10},
          {"room", "synthetic-room", 480, 120, 320, 240, 96, 88, 32, 500, 200, 1e-3, 0.5, 10}};
}

struct SceneEvals {
  SceneConfig config;
  std::map<std::string, fs::path> dirs;  // method -> eval dir
  std::map<std::string, nlohmann::json> summaries;
};

nlohmann::json read_summary(const fs::path& eval_dir) {
  std::ifstream in(eval_dir / "summary.json");
  return nlohmann::json::parse(in);
}

double number(const nlohmann::json& s, const char* key) {
  const auto& v = s.at(key);
  return v.is_string() ? INFINITY : v.get<double>();
}

std::string errors_text(const nlohmann::json& s) {
  return fmt::format("{:.2f} m / {:.1f} deg", number(s, "median_position_m"), number(s, "median_rotation_deg"));
}

// How a's median errors compare with b's: "better in both position and rotation", "worse in
// both ...", or "better in position, worse in rotation" (and the reverse).
std::string compare(const nlohmann::json& a, const nlohmann::json& b) {
  const bool x = number(a, "median_position_m") < number(b, "median_position_m");
  const bool q = number(a, "median_rotation_deg") < number(b, "median_rotation_deg");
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
      "run ({:.0f} s, {} of {} steps reused from an earlier run with the same commands); the paper's published numbers, where we have them, are in the scenes table "
      "marked 'reported in the paper'. Synthetic scenes are small and the networks tiny and briefly trained, "
      "so compare methods with each other, not with the paper's absolute errors.",
      quick ? " --quick" : "", total_seconds,
      std::count_if(steps.begin(), steps.end(), [](const StepRecord& r) { return r.cached; }), steps.size()));
  out.push_back(what);

  ev::ReportSection q{"Findings", {}};
  for (const SceneEvals& s : scenes) {
    const auto& m = s.summaries;
    auto has = [&](const char* k) { return m.count(k) > 0; };
    std::string p = s.config.scene + ": ";
    if (has("mean-pose")) p += "the mean training pose is off by " + errors_text(m.at("mean-pose")) + ". ";
    if (has("beta") && has("sigma")) {
      p += fmt::format("Learned weighting ({}) is {} than beta = 500 ({}). ", errors_text(m.at("sigma")),
                       compare(m.at("sigma"), m.at("beta")), errors_text(m.at("beta")));
    }
    if (has("reprojection")) {
      const auto& r = m.at("reprojection");
      const bool conv = r.value("converged", true);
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
                       b.value("failed", 0), b.value("count", 0));
      if (has("sigma")) {
        const double ratio = number(m.at("sigma"), "median_position_m") / number(b, "median_position_m");
        p += fmt::format(", {:.0f}x more accurate in position than learned-sigma PoseNet", ratio);
      }
      p += ". ";
    }
    q.paragraphs.push_back(p);
  }
  out.push_back(q);

  ev::ReportSection speed{"Speed per image", {}};
  for (const SceneEvals& s : scenes) {
    const auto& m = s.summaries;
    if (!m.count("sigma") || !m.count("baseline")) continue;
    const double posenet_ms = 1000.0 / std::max(1e-9, number(m.at("sigma"), "images_per_s"));
    const double baseline_ms = 1000.0 / std::max(1e-9, number(m.at("baseline"), "images_per_s"));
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

void run_demo(const DemoOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path root = fs::absolute(o.out).lexically_normal();
  fs::create_directories(root);
  StepRunner steps(o.force);
  const std::string threads = std::to_string(o.threads);
  std::vector<SceneEvals> scenes;
  std::vector<fs::path> eval_dirs;
  ev::TablesReportOptions report_options;
  // The synthetic scenes are not the paper's: list the paper's scenes under them, so its
  // published numbers stand beside ours instead of "--" in every paper column.
  report_options.tables.paper_only_scenes = true;
  for (const SceneConfig& c : scene_configs(o.quick)) {
    SceneEvals se;
    se.config = c;
    const fs::path data = root / "data" / c.scene;
    steps.run(c.scene + ": synthesise",
              {"synth", "--preset", c.preset, "--out", data.string(), "--train", std::to_string(c.train), "--test",
               std::to_string(c.test), "--width", std::to_string(c.width), "--height", std::to_string(c.height),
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
      se.summaries[method] = read_summary(dir);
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
  std::cout << fmt::format("demo: finished in {:.0f} s; report {} and {}\n", seconds, (root / "index.md").string(),
                           (root / "index.html").string());
  for (const auto& sec : report_options.preface) {
    if (sec.heading != "Findings" && sec.heading != "Speed per image") continue;
    for (const auto& p : sec.paragraphs) std::cout << "  " << p << "\n";
  }
  for (const auto& m : written.skipped) std::cout << "  note: " << m << "\n";
}

}  // namespace

void add_demo_command(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo", torch_command_description("demo"));
  cmd->add_option("--out", o->out, "Demo directory (datasets, runs, evaluations, report)")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "Small scenes and short training: about a minute on two cores");
  cmd->add_flag("--force", o->force, "Redo every step, even those cached from an earlier demo");
  cmd->add_option("--threads", o->threads, "Threads for each step (0: all cores)")->capture_default_str();
  cmd->callback([o] { run_demo(*o); });
}

}  // namespace geomloss::apps
