#include "geomloss/sfm/open_model.h"

#include <utility>

#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/nvm_io.h"

namespace geomloss::sfm {

namespace fs = std::filesystem;

std::string model_format_name(ModelFormat format) {
  switch (format) {
    case ModelFormat::kColmap: return "colmap";
    case ModelFormat::kNvm: return "nvm";
    case ModelFormat::kBundler: return "bundler";
  }
  return "colmap";
}

ModelFormat detect_model_format(const fs::path& path) {
  if (fs::is_directory(path)) return ModelFormat::kColmap;
  if (path.extension() == ".nvm") return ModelFormat::kNvm;
  if (path.extension() == ".out") return ModelFormat::kBundler;
  if (!fs::exists(path)) throw FormatError(path.string(), "no such file or folder");
  throw FormatError(path.string(), "expected a COLMAP model folder, an .nvm file or a Bundler .out file");
}

std::optional<fs::path> find_bundler_list(const fs::path& bundle_out) {
  const std::string stem = bundle_out.stem().string();  // bundle.bundle.out -> bundle.bundle
  for (const fs::path& candidate : {bundle_out.parent_path() / "list.txt",
                                    bundle_out.parent_path() / (stem.substr(0, stem.find('.')) + ".list.txt")}) {
    if (fs::is_regular_file(candidate)) return candidate;
  }
  return std::nullopt;
}

OpenedModel open_model(const fs::path& path, const OpenModelOptions& options) {
  OpenedModel opened;
  opened.format = detect_model_format(path);
  switch (opened.format) {
    case ModelFormat::kColmap:
      opened.scene = read_colmap_model(path);
      break;
    case ModelFormat::kNvm: {
      NvmReadOptions read_options;
      read_options.measurement_origin = options.nvm_origin;
      opened.scene = read_nvm_model(path, read_options).scene;
      break;
    }
    case ModelFormat::kBundler: {
      fs::path list = options.bundler_list;
      if (list.empty()) list = find_bundler_list(path).value_or(fs::path());
      BundlerModel model = read_bundler(path, list);
      opened.unregistered = model.unregistered.size();
      opened.scene = std::move(model.scene);
      break;
    }
  }
  return opened;
}

ModelSummary summarize_model(const fs::path& path, const OpenModelOptions& options) {
  if (fs::is_directory(path) && detect_colmap_format(path) == ColmapFormat::kBinary) {
    return {compute_colmap_binary_statistics(path), ModelFormat::kColmap};
  }
  if (path.extension() == ".nvm" && fs::is_regular_file(path)) {
    return {compute_nvm_statistics(path), ModelFormat::kNvm};
  }
  const OpenedModel opened = open_model(path, options);
  ModelSummary summary{compute_statistics(opened.scene), opened.format};
  summary.statistics.images += opened.unregistered;
  return summary;
}

}  // namespace geomloss::sfm
