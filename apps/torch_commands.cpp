#include "torch_commands.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "sibling_binary.h"

namespace geomloss::apps {

const TorchCommand kTorchCommands[5] = {
    {"train", "Train or fine-tune PoseNet on a dataset directory with the paper's losses (docs/training.md)"},
    {"eval", "Evaluate a trained run, or poses from a file, on a dataset split (docs/evaluation.md)"},
    {"predict", "Poses for photos without labels from a trained run, as CSV or COLMAP images.txt (docs/evaluation.md)"},
    {"export", "Write a trained run's network as TorchScript for torch.jit.load (docs/training.md)"},
    {"pretrain",
     "Learn backbone weights on other scenes for `train --pretrained` (pose regression, one head per dataset; "
     "docs/training.md)"},
};

const char* torch_command_description(const std::string& name) {
  for (const auto& c : kTorchCommands) {
    if (name == c.name) return c.description;
  }
  throw std::invalid_argument("'" + name + "' is not a LibTorch command");
}

bool is_torch_command(const char* argument) {
  if (argument == nullptr) return false;
  for (const auto& c : kTorchCommands) {
    if (std::strcmp(argument, c.name) == 0) return true;
  }
  return false;
}

void add_torch_command_listing(CLI::App& app) {
  for (const auto& c : kTorchCommands) {
    // Extras allowed: the listing only shows in --help; a real command line never gets here.
    app.add_subcommand(c.name, std::string(c.description) + " [runs geomloss-torch]")->allow_extras();
  }
}

std::string exec_torch_binary(char** argv) {
  std::string binary;
  try {
    binary = sibling_binary("geomloss-torch").string();
  } catch (const std::exception& e) {
    return e.what();
  }
  ::execv(binary.c_str(), argv);
  const int err = errno;
  return "'" + std::string(argv[1]) + "' is run by " + binary + ", which " +
         (err == ENOENT ? std::string("does not exist (a build without LibTorch has no train, eval, predict, "
                                      "export or pretrain)")
                        : "cannot be started: " + std::string(std::strerror(err)));
}

}  // namespace geomloss::apps
