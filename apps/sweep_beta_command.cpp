// `geomloss sweep-beta`: one beta-loss run per beta, each evaluated, and the paper's
// Figure 2 (median position and rotation error against beta on a log axis).
#include <iostream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "commands.h"
#include "torch_commands.h"
#include "geomloss/evaluation/plots.h"
#include "geomloss/evaluation/results.h"
#include "step_runner.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;
namespace ev = geomloss::evaluation;

struct SweepOptions {
  std::string data, out, betas = "100,250,500,750,1000,2000";
  std::string backbone = "compact", norm = "l1", iterations, epochs, batch = "64", lr = "1e-4", resize = "256",
              crop = "224", threads = "0", seed = "1";
  bool force = false;
};

std::vector<double> parse_betas(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    std::size_t used = 0;
    double b = 0;
    try {
      b = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(b > 0)) {
      throw std::invalid_argument("--betas: '" + item + "' is not a positive number (expected e.g. 100,250,500)");
    }
    out.push_back(b);
  }
  if (out.empty()) throw std::invalid_argument("--betas: no value");
  return out;
}

void run_sweep(const SweepOptions& o) {
  const std::vector<double> betas = parse_betas(o.betas);
  if (o.iterations.empty() && o.epochs.empty()) throw std::invalid_argument("give --iterations N or --epochs N");
  StepRunner steps(o.force);
  const fs::path root = o.out;
  std::vector<std::pair<double, ev::EvalSummary>> points;
  for (double beta : betas) {
    const std::string tag = fmt::format("beta-{:g}", beta);
    const fs::path run = root / "runs" / tag, eval = root / "evals" / tag;
    std::vector<std::string> args = {"train", "--data", o.data, "--out", run.string(), "--loss", "beta", "--beta",
                                     fmt::format("{:g}", beta), "--norm", o.norm, "--backbone", o.backbone,
                                     "--batch", o.batch, "--lr", o.lr, "--resize", o.resize, "--crop", o.crop,
                                     "--threads", o.threads, "--seed", o.seed};
    if (!o.iterations.empty()) args.insert(args.end(), {"--iterations", o.iterations});
    else args.insert(args.end(), {"--epochs", o.epochs});
    steps.run("train " + tag, args, run, run / "summary.json");
    steps.run("eval " + tag,
              {"eval", "--data", o.data, "--run", run.string(), "--out", eval.string(), "--threads", o.threads,
               "--quiet"},
              eval, eval / "summary.json");
    points.emplace_back(beta, ev::summarize(ev::read_eval_dir(eval).results));
  }
  const auto files = ev::plot_beta_sweep(points, "median error against beta", root / "beta_sweep");
  std::cout << fmt::format("sweep-beta: {} runs\n  beta      median position (m)  median rotation (deg)\n",
                           points.size());
  for (const auto& [beta, s] : points) {
    std::cout << fmt::format("  {:<9g} {:>19.3f}  {:>21.2f}\n", beta, s.median_position_m, s.median_rotation_deg);
  }
  std::cout << "  plot: " << files.png.string() << ", " << files.svg.string() << "\n";
}

}  // namespace

void add_sweep_beta_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep-beta", torch_command_description("sweep-beta"));
  cmd->add_option("--data", o->data, "Dataset directory")->required();
  cmd->add_option("--out", o->out, "Sweep directory (runs/, evals/, beta_sweep.png/.svg)")->required();
  cmd->add_option("--betas", o->betas, "Comma-separated betas")->capture_default_str();
  cmd->add_option("--backbone", o->backbone, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--norm", o->norm, "As `geomloss train`")->capture_default_str();
  auto* it = cmd->add_option("--iterations", o->iterations, "Iterations per run");
  auto* ep = cmd->add_option("--epochs", o->epochs, "Epochs per run, when --iterations is not given");
  it->excludes(ep);
  cmd->add_option("--batch", o->batch, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--lr", o->lr, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--resize", o->resize, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--crop", o->crop, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--threads", o->threads, "As `geomloss train`")->capture_default_str();
  cmd->add_option("--seed", o->seed, "As `geomloss train` (the same for every beta)")->capture_default_str();
  cmd->add_flag("--force", o->force, "Redo runs cached from an earlier sweep with the same settings");
  cmd->callback([o] { run_sweep(*o); });
}

}  // namespace geomloss::apps
