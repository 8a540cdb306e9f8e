// `geomloss pretrain --data DIR [--data DIR ...] --out WEIGHTS`: backbone weights learned on
// other scenes for `geomloss train --pretrained` (trainers/pretraining.h).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/trainers/pretraining.h"
#include "progress.h"
#include "torch_commands.h"

namespace geomloss::apps {

void add_pretrain_command(CLI::App& app) {
  auto s = std::make_shared<trainers::PretrainSettings>();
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
  cmd->add_option("--backbone", s->backbone, "googlenet, resnet18, resnet34 or compact")
      ->check(CLI::IsMember({"googlenet", "resnet18", "resnet34", "compact"}))
      ->capture_default_str();
  cmd->add_option("--iterations", s->iterations, "Iterations in all, over the datasets in turn")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--batch", s->batch, "Images per batch")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--lr", s->lr, "Adam learning rate")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--resize", s->resize, "Shortest image side after resizing")->capture_default_str();
  cmd->add_option("--crop", s->crop, "Square crop size")->capture_default_str();
  cmd->add_option("--seed", s->seed, "Seed of the weights, the batch order and the crops")->capture_default_str();
  cmd->add_option("--threads", s->threads, "Threads for the network (0: all cores)")->capture_default_str();
  cmd->add_option("--workers", s->workers, "Image decoding threads")->capture_default_str();
  cmd->add_flag("--quiet", *quiet, "No progress line");
  cmd->callback([s, datasets, out, quiet] {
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
