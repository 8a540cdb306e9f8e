// `geomloss launch`: the ranks of a data-parallel `geomloss train` on this machine, started
// with torchrun's environment as `torchrun --standalone` does (docs/training.md). No LibTorch
// here: the ranks are geomloss-torch processes.
#include <algorithm>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "sibling_binary.h"
#include "geomloss/util/launcher.h"

namespace geomloss::apps {
namespace {

struct LaunchCliOptions {
  int nproc = 2;
  int threads_per_proc = 0;
  int master_port = 0;
  double grace = 10;
};

void run_launch(const LaunchCliOptions& o, const std::vector<std::string>& command) {
  if (command.empty() || command.front() != "train") {
    throw std::invalid_argument("launch starts the ranks of `train`: geomloss launch --nproc N train --data DIR ...");
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = o.threads_per_proc > 0 ? o.threads_per_proc : std::max(1, cores / o.nproc);
  const int port = o.master_port > 0 ? o.master_port : util::free_tcp_port();
  const auto binary = sibling_binary("geomloss-torch");
  std::vector<util::ChildSpec> ranks;
  for (int r = 0; r < o.nproc; ++r) {
    util::ChildSpec c;
    c.argv.push_back(binary.string());
    c.argv.insert(c.argv.end(), command.begin(), command.end());
    const std::string rank = std::to_string(r), n = std::to_string(o.nproc);
    // torchrun's worker environment (its local agent's, for one machine).
    c.env = {{"RANK", rank},
             {"LOCAL_RANK", rank},
             {"GROUP_RANK", "0"},
             {"ROLE_RANK", rank},
             {"WORLD_SIZE", n},
             {"LOCAL_WORLD_SIZE", n},
             {"GROUP_WORLD_SIZE", "1"},
             {"ROLE_WORLD_SIZE", n},
             {"MASTER_ADDR", "127.0.0.1"},
             {"MASTER_PORT", std::to_string(port)},
             {"TORCHELASTIC_USE_AGENT_STORE", "False"},
             {"OMP_NUM_THREADS", std::to_string(threads)}};
    ranks.push_back(std::move(c));
  }
  std::cerr << fmt::format("launch: {} ranks of `train` on this machine, {} thread{} each, rendezvous at 127.0.0.1:{}\n",
                           o.nproc, threads, threads == 1 ? "" : "s", port);
  util::LaunchOptions lo;
  lo.grace_s = o.grace;
  lo.note = [](const std::string& m) { std::cerr << "launch: " << m << "\n"; };
  lo.name = [n = o.nproc](std::size_t i) { return fmt::format("rank {} of {}", i, n); };
  const util::LaunchResult r = util::run_together(ranks, lo);
  if (r.signal != 0) {
    throw std::runtime_error(fmt::format("stopped by signal {} ({}), forwarded to every rank", r.signal,
                                         strsignal(r.signal)));
  }
  if (r.first_failure >= 0) {
    const auto& failed = r.children[static_cast<std::size_t>(r.first_failure)];
    throw std::runtime_error(fmt::format(
        "rank {} of {} {}; the other ranks were stopped (the run's last checkpoint is intact: launch it again "
        "with --resume to continue)",
        r.first_failure, o.nproc, util::LaunchResult::describe(failed.result)));
  }
}

}  // namespace

void add_launch_command(CLI::App& app) {
  auto o = std::make_shared<LaunchCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "launch",
      "Start the ranks of a data-parallel `train` on this machine, with torchrun's environment (docs/training.md)");
  cmd->footer(
      "Everything from `train` on is the ranks' command line: geomloss launch --nproc 2 train --data DIR --out RUN "
      "...\nEach rank gets RANK, LOCAL_RANK, WORLD_SIZE, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT and "
      "OMP_NUM_THREADS; a signal to launch goes to every rank; when one rank fails the others are stopped.");
  cmd->add_option("--nproc", o->nproc, "Ranks (processes) to start; --batch of train is split over them")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_option("--threads-per-proc", o->threads_per_proc,
                  "Intra-op threads of each rank (OMP_NUM_THREADS; 0: the cores divided by --nproc)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--master-port", o->master_port, "Rendezvous port on 127.0.0.1 (0: a free one)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--grace", o->grace,
                  "Seconds the other ranks get to stop (SIGTERM) after one fails, before SIGKILL")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  // Everything from the command name on belongs to the ranks.
  cmd->prefix_command();
  cmd->callback([o, cmd] { run_launch(*o, cmd->remaining()); });
}

}  // namespace geomloss::apps
