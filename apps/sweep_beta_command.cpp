// `geomloss sweep-beta`: one beta-loss run per beta, each evaluated, and the paper's Figure 2
// (experiments/beta_sweep.h).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/experiments/beta_sweep.h"
#include "sibling_binary.h"
#include "train_options.h"

namespace geomloss::apps {
namespace {

struct SweepCliOptions {
  experiments::BetaSweepOptions sweep;
  std::string data, out, betas = "100,250,500,750,1000,2000";
  trainers::TrainSettings train;  // what the pass-through options parse into (checked, then passed as typed)
};

void run_sweep(SweepCliOptions& o, const CLI::App& cmd) {
  o.sweep.train_args = given_train_run_options(cmd);
  o.sweep.data = o.data;
  o.sweep.out = o.out;
  o.sweep.betas = experiments::parse_betas(o.betas);
  o.sweep.geomloss = step_binary();
  const experiments::BetaSweepResult r = experiments::run_beta_sweep(o.sweep);
  std::cout << fmt::format("sweep-beta: {} runs\n  beta      {:>19}  median rotation (deg)\n", r.points.size(),
                           "median position (" + r.unit + ")");
  for (const auto& [beta, s] : r.points) {
    std::cout << fmt::format("  {:<9g} {:>19.3f}  {:>21.2f}\n", beta, s.median_position_m, s.median_rotation_deg);
  }
  std::cout << "  plot: " << r.plot.png.string() << ", " << r.plot.svg.string() << "\n";
}

}  // namespace

void add_sweep_beta_command(CLI::App& app) {
  auto o = std::make_shared<SweepCliOptions>();
  experiments::BetaSweepOptions& s = o->sweep;
  CLI::App* cmd = app.add_subcommand(
      "sweep-beta", "Train and evaluate one beta-loss run per beta and plot the errors against beta (paper Figure 2)");
  cmd->add_option("--data", o->data, "Dataset directory")->required();
  cmd->add_option("--out", o->out, "Sweep directory (runs/, evals/, beta_sweep.png/.svg)")->required();
  cmd->add_option("--betas", o->betas, "Comma-separated betas")->capture_default_str();
  // Every option of `geomloss train` but --data, --out, --loss and --beta, passed to each run.
  add_train_run_options(cmd, o->train);
  cmd->add_flag("--force", s.force, "Redo runs cached from an earlier sweep with the same settings");
  cmd->callback([o, cmd] { run_sweep(*o, *cmd); });
}

}  // namespace geomloss::apps
