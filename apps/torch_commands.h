// The commands that need LibTorch (train, eval, predict, export, pretrain) live in a second binary,
// geomloss-torch, built beside geomloss. Loading LibTorch costs about 0.8 s of CPU and 160 MB
// before main() runs; inspect, convert, import, synth, tables and localize should not pay it.
// geomloss lists the torch commands in its --help and hands a command line that starts with
// one of them to geomloss-torch unchanged (exec: same process id, terminal and exit code).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace geomloss::apps {

struct TorchCommand {
  const char* name;
  const char* description;  // the subcommand's one-line help, in both binaries
};

// The commands geomloss-torch adds, in --help order.
extern const TorchCommand kTorchCommands[5];

// The description of a command of kTorchCommands; std::invalid_argument for another name.
const char* torch_command_description(const std::string& name);

// True when `argument` (argv[1]) names a command of kTorchCommands.
bool is_torch_command(const char* argument);

// Lists each command of kTorchCommands on `app` with its description (for geomloss --help);
// the command itself is never parsed here (main execs geomloss-torch first).
void add_torch_command_listing(CLI::App& app);

// Replaces this process with geomloss-torch from the same folder as this binary, with the same
// arguments. Returns only on failure, with a message naming the binary it looked for.
std::string exec_torch_binary(char** argv);

}  // namespace geomloss::apps
