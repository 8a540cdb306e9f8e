// The options of `geomloss train` that shape a run, registered from the one table of train's
// options (trainers/settings, train_option_table.h) for both commands that take them: `train`
// itself, and `sweep-beta`, which hands every one given to each of its runs, as typed (so a
// sweep trains with any option a single run can).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::apps {

// One option of the table on `cmd`, filling its setting in `s`, with the table's help text, check
// and default (std::logic_error for an option that is not a setting, or --loss, which `train`
// takes as a word).
CLI::Option* add_train_option(CLI::App* cmd, trainers::TrainSettings& s, const trainers::TrainOption& option);

// Every option of the table's run scope (all of train's but --data, --out, --loss, --beta, the
// data-parallel ones, --resume, --allow-other-dataset and --quiet, which name one run, how it
// is spread over processes or how it is shown), stored into `s`.
void add_train_run_options(CLI::App* cmd, trainers::TrainSettings& s);

// The options of add_train_run_options given on `cmd`'s command line, as "--name value"
// (flags as "--name"), in train's --help order.
std::vector<std::string> given_train_run_options(const CLI::App& cmd);

}  // namespace geomloss::apps
