// The options of `geomloss train` that shape a run, registered once for both commands that take
// them: `train` itself, and `sweep-beta`, which hands every one given to each of its runs, as
// typed (so a sweep trains with any option a single run can).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "geomloss/trainers/training.h"

namespace geomloss::apps {

// Every option of trainers::train_option_names() but --data, --out, --loss, --beta, the
// data-parallel ones, --resume, --allow-other-dataset and --quiet (which name one run, how it
// is spread over processes or how it is shown), stored into `s`.
void add_train_run_options(CLI::App* cmd, trainers::TrainSettings& s);

// The options of add_train_run_options given on `cmd`'s command line, as "--name value"
// (flags as "--name"), in train's --help order.
std::vector<std::string> given_train_run_options(const CLI::App& cmd);

}  // namespace geomloss::apps
