// A model given on the command line: a COLMAP folder, an .nvm file or a Bundler .out file,
// read with the reader its path implies. Shared by `inspect` and `convert`.
#pragma once

#include <cstddef>
#include <string>

#include <CLI/CLI.hpp>

#include "geomloss/sfm/scene.h"

namespace geomloss::apps {

struct ModelSource {
  std::string path;
  std::string list;                      // Bundler list.txt
  std::string nvm_origin = "principal";  // or "topleft"
};

struct LoadedModel {
  sfm::Scene scene;
  std::string format;            // colmap, nvm or bundler
  std::size_t unregistered = 0;  // Bundler cameras without a pose
};

// Adds the positional or named path option (`name`, e.g. "MODEL" or "--input") and --list,
// --nvm-origin.
void add_model_source_options(CLI::App& cmd, ModelSource& source, const std::string& name);

LoadedModel load_model(const ModelSource& source);

}  // namespace geomloss::apps
