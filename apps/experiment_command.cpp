// `geomloss experiment --plan PLAN --out DIR` and `geomloss demo`: an experiment plan run step
// by step, aggregated over seeds and reported (experiments/experiment.h, docs/reproducing.md).
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "geomloss/experiments/experiment.h"
#include "geomloss/experiments/experiment_steps.h"
#include "geomloss/experiments/plan.h"
#include "sibling_binary.h"

namespace geomloss::apps {
namespace {

namespace ex = geomloss::experiments;

struct ExperimentCliOptions {
  std::string plan, out = "experiment-out";
  bool force = false, show_plan = false;
  int threads = 0;
};

// A plan given as a file, or the name of a shipped one.
ex::Plan load_plan(const std::string& plan) {
  if (const auto shipped = ex::shipped_plan(plan)) {
    return ex::parse_plan(nlohmann::json::parse(*shipped), "shipped plan '" + plan + "'");
  }
  return ex::read_plan(plan);
}

void run(const ex::Plan& plan, const ExperimentCliOptions& o, const std::string& what) {
  ex::ExperimentOptions options;
  options.out = o.out;
  options.geomloss = step_binary();
  options.force = o.force;
  options.threads = o.threads;
  const ex::ExperimentResult r = ex::run_experiment(plan, options);
  std::cout << fmt::format("{}: finished in {:.0f} s; report {} and {}\n", what, r.seconds, r.index_md.string(),
                           r.index_html.string());
  for (const auto& f : r.findings) std::cout << "  " << f << "\n";
}

std::string plan_names() {
  std::string s;
  for (const auto& n : ex::shipped_plan_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

void add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "Run an experiment plan: datasets, methods, schedules and seeds; every step a geomloss command, cached by its "
      "command line; the report aggregates over seeds and states only what a test over seeds supports "
      "(docs/reproducing.md)");
  cmd->add_option("--plan", o->plan, "Plan file (JSON), or a shipped plan: " + plan_names())->required();
  cmd->add_option("--out", o->out, "Experiment directory (datasets, runs, evaluations, report)")->capture_default_str();
  cmd->add_flag("--force", o->force, "Redo every step, even those cached from an earlier run");
  cmd->add_option("--threads", o->threads, "Threads for each step (0: all cores; the networks follow OMP_NUM_THREADS where set)")->capture_default_str();
  cmd->add_flag("--show-plan", o->show_plan, "Check the plan, print its methods' schedules and the commands of its steps, and stop");
  cmd->callback([o] {
    const ex::Plan plan = load_plan(o->plan);
    if (o->show_plan) {
      std::cout << plan.title << "\n  seeds: " << plan.seeds.size() << ", datasets: " << plan.datasets.size() << "\n";
      for (const auto& m : plan.methods) std::cout << "  " << m.name << ": " << plan.schedule(m) << "\n";
      const ex::ExperimentLayout at{std::filesystem::absolute(o->out).lexically_normal()};
      const std::vector<ex::ExperimentStep> steps = ex::experiment_steps(plan, at, o->threads);
      std::cout << "steps (" << steps.size() << "), each cached by its command line:\n";
      for (const auto& s : steps) std::cout << "  " << s.name << ": " << s.preview() << "\n";
      return;
    }
    run(plan, *o, "experiment");
  });
}

void add_demo_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentCliOptions>();
  o->out = "demo-out";
  auto quick = std::make_shared<bool>(false);
  auto extended = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "The paper's experiment on the embedded synthetic scenes (the shipped plan 'demo': seeds, equal budgets, "
      "controls, reference predictors), written as DIR/index.md and DIR/index.html (docs/reproducing.md)");
  cmd->add_option("--out", o->out, "Demo directory (datasets, runs, evaluations, report)")->capture_default_str();
  auto* q = cmd->add_flag("--quick", *quick, "The small plan 'demo-quick': 2 seeds, small scenes, about 3 minutes on two cores");
  auto* e = cmd->add_flag("--extended", *extended,
                          "The plan 'demo-extended': 6 seeds, pretrained against random initialisation, Figure 2");
  q->excludes(e);
  cmd->add_flag("--force", o->force, "Redo every step, even those cached from an earlier demo");
  cmd->add_option("--threads", o->threads, "Threads for each step (0: all cores; the networks follow OMP_NUM_THREADS where set)")->capture_default_str();
  cmd->callback([o, quick, extended] {
    const std::string name = *quick ? "demo-quick" : *extended ? "demo-extended" : "demo";
    run(load_plan(name), *o, "demo");
  });
}

}  // namespace geomloss::apps
