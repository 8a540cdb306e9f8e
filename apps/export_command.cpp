// `geomloss export`: a trained run's network as TorchScript that plain torch.jit.load reads
// (trainers/export.h).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/trainers/export.h"
#include "torch_commands.h"

namespace geomloss::apps {
namespace {

struct ExportOptions {
  std::string run, out;
};

void run_export(const ExportOptions& o) {
  trainers::LoadedRun run = trainers::load_run(o.run, "cpu");
  trainers::export_torchscript(run, o.out);
  std::cout << fmt::format("export: {} ({} backbone, {} x {} crops of images resized to {}) -> {}\n",
                           run.checkpoint.string(), run.settings.backbone, run.settings.crop, run.settings.crop,
                           run.settings.resize, o.out);
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", torch_command_description("export"));
  cmd->add_option("--run", o->run, "Run directory (its final checkpoint) or a checkpoint file")->required();
  cmd->add_option("--out", o->out, "TorchScript file to write (torch.jit.load reads it)")->required();
  cmd->callback([o] { run_export(*o); });
}

}  // namespace geomloss::apps
