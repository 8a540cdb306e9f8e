// Where the geomloss binaries are: each is found next to the running one, so a build folder
// or an installed bin/ works without PATH.
#pragma once

#include <filesystem>
#include <string>

namespace geomloss::apps {

// The running binary (/proc/self/exe); std::runtime_error when it cannot be read.
std::filesystem::path running_binary();

// `name` in the running binary's folder (it may not exist).
std::filesystem::path sibling_binary(const std::string& name);

// The binary the orchestrating commands (demo, sweep-beta) run their steps with: geomloss
// beside this one (without LibTorch, so synth, localize and tables do not load it; it hands
// train and eval on), else this binary.
std::filesystem::path step_binary();

}  // namespace geomloss::apps
