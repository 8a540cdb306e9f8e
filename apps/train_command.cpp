// `geomloss train`: trains or fine-tunes PoseNet with the paper's losses (trainers/).
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "commands.h"
#include "geomloss/util/output_dirs.h"
#include "torch_commands.h"
#include "train_options.h"
#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/training.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace tr = geomloss::trainers;

struct TrainCliOptions {
  tr::TrainSettings s;
  std::string loss = "sigma";
  bool resume = false;
  bool overwrite = false;
  bool quiet = false;
  std::string dist_url;
  int rank = 0, world_size = 1;
  std::string dist_backend;  // "": gloo, or nccl with --device cuda
  double dist_timeout = 300;
};

// This process's place in a data-parallel run: --dist-url with --rank and --world-size,
// else torchrun's environment, else one process.
tr::DistributedOptions distribution(const TrainCliOptions& o, const CLI::App& cmd) {
  const bool ranked = cmd.count("--rank") > 0 || cmd.count("--world-size") > 0;
  tr::DistributedOptions d;
  if (!o.dist_url.empty()) {
    if (cmd.count("--rank") == 0 || cmd.count("--world-size") == 0) {
      throw std::invalid_argument("--dist-url needs --rank and --world-size");
    }
    d = tr::distributed_from_url(o.dist_url, o.rank, o.world_size);
  } else if (ranked) {
    throw std::invalid_argument("--rank and --world-size go with --dist-url tcp://HOST:PORT (under torchrun or "
                                "`geomloss launch` the environment gives them)");
  } else if (auto env = tr::distributed_from_environment()) {
    d = *env;
  }
  d.backend = !o.dist_backend.empty() ? o.dist_backend : o.s.device.rfind("cuda", 0) == 0 ? "nccl" : "gloo";
  d.timeout_s = o.dist_timeout;
  if (d.distributed()) {
    const std::string why = tr::backend_unavailable(d.backend);
    if (!why.empty()) throw std::runtime_error("--dist-backend " + d.backend + ": " + why);
  }
  return d;
}

// A resumed run continues with its settings.json: an option given with --resume that differs
// from the stored value is an error naming both (the table says which may change: the budget,
// threads, workers, device).
void refuse_changed_settings(const tr::TrainSettings& given, const CLI::App& cmd) {
  if (!std::filesystem::is_regular_file(given.out / "settings.json")) return;  // train() says what is missing
  std::vector<std::string> named;
  for (const tr::TrainOption& option : tr::train_option_table()) {
    if (option.scope != tr::TrainOption::Scope::kStoredOnly && cmd.count("--" + option.name) > 0) named.push_back(option.name);
  }
  const std::vector<std::string> conflicts = tr::resume_conflicts(given, tr::read_run_settings(given.out), named);
  if (conflicts.empty()) return;
  throw std::invalid_argument(fmt::format(
      "--resume continues {} with the settings it stored ({}), but {}: drop {}, or train a new run with another "
      "--out (a resume may change only --iterations, --epochs, --threads, --workers and --device)",
      given.out.string(), (given.out / "settings.json").string(), fmt::join(conflicts, "; "),
      conflicts.size() == 1 ? "that option" : "those options"));
}

void run_train(TrainCliOptions& o, const CLI::App& cmd) {
  o.s.loss = tr::parse_loss(o.loss);
  const tr::DistributedOptions dist = distribution(o, cmd);
  // Rank 0 speaks for the run; the other ranks print only their errors.
  const bool lead = dist.rank == 0;
  if (!lead) o.quiet = true;
  if (dist.distributed() && lead) {
    std::cerr << fmt::format("train: data-parallel, {} ranks ({}, rendezvous at {}:{}); --batch {} is split over them\n",
                             dist.world_size, dist.backend, dist.host, dist.port, o.s.batch);
  }
  if (o.resume) refuse_changed_settings(o.s, cmd);
  if (o.overwrite) {
    // One process removes the old run; ranks of a data-parallel run would race to.
    if (dist.distributed()) throw std::invalid_argument("--overwrite: remove the run folder before a data-parallel run");
    util::prepare_output_dir(o.s.out, tr::kRunDirEntries, "a run", true);
  }
  std::unique_ptr<ProgressLine> progress;
  tr::TrainHooks hooks;
  hooks.message = [&](const std::string& m) { std::cerr << "train: " << m << "\n"; };
  hooks.started = [&](std::int64_t first, std::int64_t total) {
    if (o.quiet) return;
    progress = std::make_unique<ProgressLine>("train", "trained", "iterations", "it/s", static_cast<std::size_t>(total));
    progress->set_start(static_cast<std::size_t>(first));
  };
  hooks.progress = [&](const tr::TrainProgress& p) {
    if (!progress) return;
    std::string detail = fmt::format("{} loss {:.4g}", p.stage, p.loss);
    if (p.has_s) detail += fmt::format(", s_x {:.3f}, s_q {:.3f}", p.s_x, p.s_q);
    detail += fmt::format(", {:.1f} img/s", p.images_per_s);
    progress->update(static_cast<std::size_t>(p.iteration), detail);
  };
  const tr::TrainResult r = tr::train(o.s, o.resume, hooks, dist);
  if (progress) progress->finish();
  if (r.status == tr::RunStatus::kDiverged && !lead) throw std::runtime_error("training diverged (see rank 0's summary.json)");
  if (!lead) return;
  std::cout << fmt::format("run: {}\n", o.s.out.string());
  for (const auto& st : r.stages) {
    std::cout << fmt::format("  {}: {} after {} iterations in {:.1f} s ({:.2f} s per epoch, {} thread{})", st.loss,
                             tr::status_name(st.status), st.iterations, st.seconds, st.seconds_per_epoch, r.threads,
                             r.threads == 1 ? "" : "s");
    if (st.final.contains("loss")) std::cout << fmt::format(", final loss {:.5g}", st.final["loss"].get<double>());
    std::cout << "\n";
    if (!st.message.empty()) std::cout << "    " << st.message << "\n";
  }
  if (!r.final_checkpoint.empty()) std::cout << "  checkpoint: " << r.final_checkpoint.string() << "\n";
  std::cout << "  log: " << (o.s.out / "log.jsonl").string() << ", summary: " << (o.s.out / "summary.json").string()
            << "\n";
  if (r.status == tr::RunStatus::kDiverged) throw std::runtime_error("training diverged (see summary.json)");
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto o = std::make_shared<TrainCliOptions>();
  tr::TrainSettings& s = o->s;
  CLI::App* cmd = app.add_subcommand("train", torch_command_description("train"));
  const auto option = [](const char* name) -> const tr::TrainOption& { return *tr::find_train_option(name); };
  add_train_option(cmd, s, option("data"))->required();
  add_train_option(cmd, s, option("out"))->required();
  // The loss is a word on the command line (LossKind in the settings).
  cmd->add_option("--loss", o->loss, option("loss").help)
      ->check(CLI::IsMember(option("loss").check.members))
      ->capture_default_str();
  add_train_option(cmd, s, option("beta"));
  add_train_run_options(cmd, s);
  cmd->add_option("--dist-url", o->dist_url,
                  "Data-parallel: the rendezvous tcp://HOST:PORT (rank 0 listens there), with --rank and "
                  "--world-size; without it torchrun's RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT are used when set "
                  "(docs/training.md)");
  cmd->add_option("--rank", o->rank, "With --dist-url: this process's rank in [0, --world-size)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--world-size", o->world_size, "With --dist-url: the number of ranks; --batch is split over them")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--dist-backend", o->dist_backend,
                  "Data-parallel collectives: gloo (CPU) or nccl (a CUDA LibTorch); default gloo, nccl with --device "
                  "cuda")
      ->check(CLI::IsMember({"gloo", "nccl"}));
  cmd->add_option("--dist-timeout", o->dist_timeout,
                  "Data-parallel: seconds for all ranks to join and for any one collective; a rank that dies is "
                  "named within about 15 s by the heartbeat")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI::Option* resume = cmd->add_flag("--resume", o->resume, "Continue the run in --out from its latest checkpoint, exactly");
  cmd->add_flag("--overwrite", o->overwrite,
                "Replace a run already in --out (its settings, log, summary and checkpoints) instead of refusing it")
      ->excludes(resume);
  add_train_option(cmd, s, option("allow-other-dataset"));
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o, cmd] {
    if (!o->resume && o->s.iterations == 0 && !(o->s.epochs > 0)) o->s.epochs = 100;
    // A fine-tune is of the network it starts from: without --backbone, the init run's.
    if (!o->resume && !o->s.init.empty() && cmd->count("--backbone") == 0) {
      std::filesystem::path run = o->s.init;
      if (std::filesystem::is_regular_file(run)) run = run.parent_path().parent_path();  // RUN/checkpoints/x.pt
      if (std::filesystem::is_regular_file(run / "settings.json")) {
        o->s.backbone = tr::read_run_settings(run).backbone;
        std::cerr << "train: --init " << o->s.init << " is a " << o->s.backbone << " network: training a "
                  << o->s.backbone << "\n";
      }
    }
    run_train(*o, *cmd);
  });
}

}  // namespace geomloss::apps
