#include "model_source.h"

#include <filesystem>
#include <utility>

#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"

namespace geomloss::apps {

namespace fs = std::filesystem;

void add_model_source_options(CLI::App& cmd, ModelSource& source, const std::string& name) {
  cmd.add_option(name, source.path,
                 "COLMAP model folder (cameras/images/points3D as .bin or .txt), a VisualSFM "
                 ".nvm file (first model) or a Bundler .out file")
      ->required();
  cmd.add_option("--list", source.list,
                 "Bundler list.txt (default: list.txt or <stem>.list.txt beside the .out)");
  cmd.add_option("--nvm-origin", source.nvm_origin,
                 "NVM measurement origin: principal (VisualSFM) or topleft (COLMAP's export)")
      ->check(CLI::IsMember({"principal", "topleft"}))
      ->capture_default_str();
}

// MODEL is a COLMAP folder, an .nvm file, or a Bundler .out file (list.txt, or the
// `<stem>.list.txt` COLMAP's exporter writes, beside it, or --list).
LoadedModel load_model(const ModelSource& options) {
  const fs::path path(options.path);
  LoadedModel loaded;
  if (fs::is_directory(path)) {
    loaded.scene = sfm::read_colmap_model(path);
    loaded.format = "colmap";
  } else if (path.extension() == ".nvm") {
    sfm::NvmReadOptions read_options;
    if (options.nvm_origin == "topleft") {
      read_options.measurement_origin = sfm::NvmMeasurementOrigin::kTopLeft;
    }
    loaded.scene = sfm::read_nvm_model(path, read_options).scene;
    loaded.format = "nvm";
  } else if (path.extension() == ".out") {
    fs::path list = options.list;
    if (list.empty()) {
      std::string stem = path.stem().string();  // bundle.bundle.out -> bundle.bundle
      const auto dot = stem.find('.');
      for (const fs::path& candidate :
           {path.parent_path() / "list.txt",
            path.parent_path() / (stem.substr(0, dot) + ".list.txt")}) {
        if (fs::is_regular_file(candidate)) {
          list = candidate;
          break;
        }
      }
    }
    sfm::BundlerModel model = sfm::read_bundler(path, list);
    loaded.unregistered = model.unregistered.size();
    loaded.scene = std::move(model.scene);
    loaded.format = "bundler";
  } else if (!fs::exists(path)) {
    throw sfm::FormatError(options.path, "no such file or folder");
  } else {
    throw sfm::FormatError(options.path,
                           "expected a COLMAP model folder, an .nvm file or a Bundler .out file");
  }
  return loaded;
}

}  // namespace geomloss::apps
