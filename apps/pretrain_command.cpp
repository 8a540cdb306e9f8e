// `geomloss pretrain --data DIR [--data DIR ...] --out WEIGHTS`: backbone weights learned on
// other scenes for `geomloss train --pretrained` (trainers/pretraining.h).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/trainers/pretraining.h"
#include "progress.h"
#include "torch_commands.h"
#include "train_options.h"

namespace geomloss::apps {
namespace {

namespace tr = geomloss::trainers;

// The settings pretrain shares with train, copied either way (the fields have the same names).
template <typename From, typename To>
void copy_shared_settings(const From& from, To& to) {
  to.backbone = from.backbone;
  to.iterations = from.iterations;
  to.batch = from.batch;
  to.lr = from.lr;
  to.resize = from.resize;
  to.crop = from.crop;
  to.seed = from.seed;
  to.threads = from.threads;
  to.workers = from.workers;
}

}  // namespace

void add_pretrain_command(CLI::App& app) {
  auto s = std::make_shared<trainers::PretrainSettings>();
  // Every option but --data, --out and --quiet is train's, from its option table (flag, type,
  // check, help), with pretrain's defaults; --iterations counts over all the datasets.
  auto given = std::make_shared<tr::TrainSettings>();
  copy_shared_settings(*s, *given);
  auto datasets = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("pretrain", torch_command_description("pretrain"));
  cmd->add_option("--data", *datasets,
                  "Dataset directories to learn on (repeat the option); never the scene the weights will be "
                  "evaluated on")
      ->required();
  cmd->add_option("--out", *out, "Weights file to write (the format of scripts/export_torchvision_weights.py)")
      ->required();
  for (const std::string& name : tr::pretrain_option_names()) {
    if (name == "data" || name == "out" || name == "quiet") continue;
    CLI::Option* option = add_train_option(cmd, *given, *tr::find_train_option(name));
    if (name == "iterations") option->description("Iterations in all, over the datasets in turn")->capture_default_str();
  }
  cmd->add_flag("--quiet", *quiet, "No progress line");
  cmd->callback([s, given, datasets, out, quiet] {
    copy_shared_settings(*given, *s);
    s->datasets.assign(datasets->begin(), datasets->end());
    s->out = *out;
    std::unique_ptr<ProgressLine> bar;
    const trainers::PretrainResult r = trainers::pretrain(*s, [&](std::int64_t done, std::int64_t total, double loss) {
      if (*quiet) return;
      if (!bar) bar = std::make_unique<ProgressLine>("pretrain", "trained", "iterations", "it/s", static_cast<std::size_t>(total));
      bar->update(static_cast<std::size_t>(done), fmt::format("loss {:.4g}", loss));
    });
    if (bar) bar->finish();
    std::cout << fmt::format("pretrain: {} backbone tensors written to {} in {:.1f} s\n", r.tensors, s->out.string(),
                             r.seconds);
    for (std::size_t k = 0; k < r.first_losses.size(); ++k) {
      std::cout << fmt::format("  {}: loss {:.4g} -> {:.4g} (means of the first and last tenth)\n",
                               s->datasets[k].string(), r.first_losses[k], r.last_losses[k]);
    }
  });
}

}  // namespace geomloss::apps
