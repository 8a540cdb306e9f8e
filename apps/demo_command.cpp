// `geomloss demo`: the paper's experiment on the embedded synthetic scenes (experiments/demo.h,
// docs/reproducing.md).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/experiments/demo.h"
#include "sibling_binary.h"
#include "torch_commands.h"

namespace geomloss::apps {

void add_demo_command(CLI::App& app) {
  auto o = std::make_shared<experiments::DemoOptions>();
  auto out = std::make_shared<std::string>("demo-out");
  CLI::App* cmd = app.add_subcommand("demo", torch_command_description("demo"));
  cmd->add_option("--out", *out, "Demo directory (datasets, runs, evaluations, report)")->capture_default_str();
  cmd->add_flag("--quick", o->quick, "Small scenes and short training: about a minute on two cores");
  cmd->add_flag("--force", o->force, "Redo every step, even those cached from an earlier demo");
  cmd->add_option("--threads", o->threads, "Threads for each step (0: all cores)")->capture_default_str();
  cmd->callback([o, out] {
    o->out = *out;
    o->geomloss = step_binary();
    const experiments::DemoResult r = experiments::run_demo(*o);
    std::cout << fmt::format("demo: finished in {:.0f} s; report {} and {}\n", r.seconds, r.index_md.string(),
                             r.index_html.string());
    for (const auto& p : r.findings) std::cout << "  " << p << "\n";
    for (const auto& m : r.skipped) std::cout << "  note: " << m << "\n";
  });
}

}  // namespace geomloss::apps
