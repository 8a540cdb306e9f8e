// A model named by its path, read with the reader its path implies: a COLMAP model folder
// (cameras/images/points3D as .bin or .txt), a VisualSFM .nvm file (its first model) or a
// Bundler .out file. `geomloss inspect`, `convert` and `import` open models this way.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene.h"
#include "geomloss/sfm/scene_statistics.h"

namespace geomloss::sfm {

enum class ModelFormat { kColmap, kNvm, kBundler };
std::string model_format_name(ModelFormat format);  // "colmap", "nvm", "bundler"

// The format of `path` by its kind and extension: a folder is COLMAP, *.nvm NVM, *.out
// Bundler. FormatError naming the path when it does not exist or is none of them.
ModelFormat detect_model_format(const std::filesystem::path& path);

// The list.txt of a Bundler bundle.out: list.txt beside it, else the `<stem>.list.txt` that
// COLMAP's exporter writes beside `<stem>.bundle.out` (bundle.bundle.out -> bundle.list.txt);
// std::nullopt when neither exists.
std::optional<std::filesystem::path> find_bundler_list(const std::filesystem::path& bundle_out);

struct OpenModelOptions {
  std::filesystem::path bundler_list;  // empty: find_bundler_list
  NvmMeasurementOrigin nvm_origin = NvmMeasurementOrigin::kPrincipalPoint;
};

struct OpenedModel {
  Scene scene;
  ModelFormat format = ModelFormat::kColmap;
  std::size_t unregistered = 0;  // Bundler cameras without a pose
};

OpenedModel open_model(const std::filesystem::path& path, const OpenModelOptions& options = {});

// `colmap model_analyzer`'s numbers for the model at `path`. A COLMAP binary model or an NVM
// file (its first model) is summarised in one streaming pass (no Scene: several times faster
// and smaller on large models, with the same checks and numbers); anything else is opened.
// Bundler's unregistered cameras count as images.
struct ModelSummary {
  SceneStatistics statistics;
  ModelFormat format = ModelFormat::kColmap;
};
ModelSummary summarize_model(const std::filesystem::path& path, const OpenModelOptions& options = {});

}  // namespace geomloss::sfm
