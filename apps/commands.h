// Each subcommand registers itself on the top-level CLI11 app; its callback runs the job
// and throws on failure (main turns the exception into one line and a non-zero exit).
#pragma once

#include <CLI/CLI.hpp>

namespace geomloss::apps {

void add_inspect_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_import_command(CLI::App& app);
void add_reconstruct_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_tables_command(CLI::App& app);
void add_localize_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_experiment_command(CLI::App& app);
void add_pretrain_command(CLI::App& app);
void add_sweep_beta_command(CLI::App& app);
void add_launch_command(CLI::App& app);

}  // namespace geomloss::apps
