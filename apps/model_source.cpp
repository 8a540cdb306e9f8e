#include "model_source.h"

namespace geomloss::apps {

sfm::OpenModelOptions ModelSource::open_options() const {
  sfm::OpenModelOptions options;
  options.bundler_list = list;
  options.nvm_origin = nvm_origin == "topleft" ? sfm::NvmMeasurementOrigin::kTopLeft
                                               : sfm::NvmMeasurementOrigin::kPrincipalPoint;
  return options;
}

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

}  // namespace geomloss::apps
