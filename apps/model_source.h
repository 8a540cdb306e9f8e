// The options that name a model on the command line (`inspect`, `convert`): its path,
// Bundler's --list and NVM's --nvm-origin.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "geomloss/sfm/open_model.h"

namespace geomloss::apps {

struct ModelSource {
  std::string path;
  std::string list;                      // Bundler list.txt
  std::string nvm_origin = "principal";  // or "topleft"

  sfm::OpenModelOptions open_options() const;
};

// Adds the positional or named path option (`name`, e.g. "MODEL" or "--input") and --list,
// --nvm-origin.
void add_model_source_options(CLI::App& cmd, ModelSource& source, const std::string& name);

}  // namespace geomloss::apps
