// `geomloss convert --input MODEL --out MODEL2 --to colmap-bin|colmap-txt`: MODEL may be any
// format `inspect` reads; the output is a COLMAP model folder.
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/sfm/colmap_io.h"
#include "model_source.h"

namespace geomloss::apps {
namespace {

struct ConvertOptions {
  ModelSource input;
  std::string out;
  sfm::ColmapFormat to = sfm::ColmapFormat::kBinary;
};

void run_convert(const ConvertOptions& options) {
  const sfm::Scene scene = sfm::open_model(options.input.path, options.input.open_options()).scene;
  sfm::write_colmap_model(scene, options.out, options.to);
  std::cerr << fmt::format("geomloss convert: wrote {} cameras, {} images, {} points to {} ({})\n",
                           scene.cameras.size(), scene.images.size(), scene.points3D.size(),
                           options.out,
                           options.to == sfm::ColmapFormat::kBinary ? "binary" : "text");
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand("convert", "Convert a model between formats");
  add_model_source_options(*cmd, options->input, "--input");
  cmd->add_option("--out", options->out, "Output folder (created if missing)")->required();
  const std::map<std::string, sfm::ColmapFormat> formats = {
      {"colmap-bin", sfm::ColmapFormat::kBinary}, {"colmap-txt", sfm::ColmapFormat::kText}};
  cmd->add_option("--to", options->to, "Output format: colmap-bin or colmap-txt")
      ->required()
      ->transform(CLI::CheckedTransformer(formats, CLI::ignore_case));
  cmd->callback([options] { run_convert(*options); });
}

}  // namespace geomloss::apps
