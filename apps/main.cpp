// Two binaries are built from this file (apps/torch_commands.h): geomloss, without LibTorch,
// and geomloss-torch (GEOMLOSS_TORCH_BINARY), which adds the commands that train networks.
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "torch_commands.h"

int main(int argc, char** argv) {
#if defined(GEOMLOSS_HAVE_TRAINERS) && !defined(GEOMLOSS_TORCH_BINARY)
  // Before anything else, so `geomloss train --help` is geomloss-torch's own help.
  if (argc > 1 && geomloss::apps::is_torch_command(argv[1])) {
    const std::string why = geomloss::apps::exec_torch_binary(argv);  // returns only on failure
    std::cerr << "geomloss: error: " << why << "\n";
    return 1;
  }
#endif
  CLI::App app{
      "geomloss: camera pose regression with geometric loss functions\n"
      "(Kendall & Cipolla, CVPR 2017). Run `geomloss COMMAND --help` for a command's options."};
  app.require_subcommand(1);
  geomloss::apps::add_inspect_command(app);
  geomloss::apps::add_convert_command(app);
  geomloss::apps::add_import_command(app);
  geomloss::apps::add_reconstruct_command(app);
  geomloss::apps::add_synth_command(app);
  geomloss::apps::add_tables_command(app);
  geomloss::apps::add_localize_command(app);
  geomloss::apps::add_experiment_command(app);
  geomloss::apps::add_demo_command(app);
  geomloss::apps::add_sweep_beta_command(app);
  geomloss::apps::add_launch_command(app);
#if defined(GEOMLOSS_TORCH_BINARY)
  geomloss::apps::add_train_command(app);
  geomloss::apps::add_eval_command(app);
  geomloss::apps::add_predict_command(app);
  geomloss::apps::add_export_command(app);
  geomloss::apps::add_pretrain_command(app);
#elif defined(GEOMLOSS_HAVE_TRAINERS)
  geomloss::apps::add_torch_command_listing(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "geomloss: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
