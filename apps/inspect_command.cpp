// `geomloss inspect MODEL`: the numbers `colmap model_analyzer` prints, with the same labels
// and formatting, then extents and visible points per image; `--json` for scripts.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene_statistics.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;

struct InspectOptions {
  std::string model;
  std::string list;
  std::string nvm_origin = "principal";
  bool json = false;
};

struct LoadedModel {
  sfm::Scene scene;
  std::string format;
  std::size_t unregistered = 0;  // Bundler cameras without a pose
};

// MODEL is a COLMAP folder, an .nvm file, or a Bundler .out file (list.txt, or the
// `<stem>.list.txt` COLMAP's exporter writes, beside it, or --list).
LoadedModel load_model(const InspectOptions& options) {
  const fs::path path(options.model);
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
    throw sfm::FormatError(options.model, "no such file or folder");
  } else {
    throw sfm::FormatError(options.model,
                           "expected a COLMAP model folder, an .nvm file or a Bundler .out file");
  }
  return loaded;
}

nlohmann::json extent_json(const sfm::Extent& e) {
  if (e.empty) return nullptr;
  return {{"min", {e.min.x(), e.min.y(), e.min.z()}},
          {"max", {e.max.x(), e.max.y(), e.max.z()}},
          {"size", {e.size().x(), e.size().y(), e.size().z()}}};
}

std::string extent_text(const sfm::Extent& e) {
  if (e.empty) return "--";
  const Eigen::Vector3d s = e.size();
  return fmt::format("x [{:.3f}, {:.3f}] y [{:.3f}, {:.3f}] z [{:.3f}, {:.3f}] (size {:.3f} x {:.3f} x {:.3f})",
                     e.min.x(), e.max.x(), e.min.y(), e.max.y(), e.min.z(), e.max.z(), s.x(),
                     s.y(), s.z());
}

void run_inspect(const InspectOptions& options) {
  const LoadedModel loaded = load_model(options);
  sfm::SceneStatistics s = sfm::compute_statistics(loaded.scene);
  s.images += loaded.unregistered;
  if (options.json) {
    nlohmann::json j = {
        {"model", options.model},
        {"format", loaded.format},
        {"cameras", s.cameras},
        {"images", s.images},
        {"registered_images", s.registered_images},
        {"points", s.points},
        {"observations", s.observations},
        {"mean_track_length", s.mean_track_length},
        {"mean_observations_per_image", s.mean_observations_per_image},
        {"mean_reprojection_error_px", s.mean_reprojection_error},
        {"point_extent", extent_json(s.point_extent)},
        {"centre_extent", extent_json(s.centre_extent)},
        {"visible_points_per_image",
         {{"min", s.min_visible_per_image},
          {"median", s.median_visible_per_image},
          {"max", s.max_visible_per_image}}},
    };
    std::cout << j.dump(2) << "\n";
    return;
  }
  // The first eight lines are formatted as COLMAP 3.8's model_analyzer ("%f").
  std::cout << fmt::format("Cameras: {}\n", s.cameras)
            << fmt::format("Images: {}\n", s.images)
            << fmt::format("Registered images: {}\n", s.registered_images)
            << fmt::format("Points: {}\n", s.points)
            << fmt::format("Observations: {}\n", s.observations)
            << fmt::format("Mean track length: {:.6f}\n", s.mean_track_length)
            << fmt::format("Mean observations per image: {:.6f}\n", s.mean_observations_per_image)
            << fmt::format("Mean reprojection error: {:.6f}px\n", s.mean_reprojection_error)
            << fmt::format("Point extent: {}\n", extent_text(s.point_extent))
            << fmt::format("Camera centre extent: {}\n", extent_text(s.centre_extent))
            << fmt::format("Visible points per image: min {} median {} max {}\n",
                           s.min_visible_per_image, s.median_visible_per_image,
                           s.max_visible_per_image);
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Print a model's summary (as `colmap model_analyzer`), extents and visibility");
  cmd->add_option("MODEL", options->model,
                  "COLMAP model folder (cameras/images/points3D as .bin or .txt), a VisualSFM "
                  ".nvm file (first model) or a Bundler .out file")
      ->required();
  cmd->add_option("--list", options->list,
                  "Bundler list.txt (default: list.txt or <stem>.list.txt beside the .out)");
  cmd->add_option("--nvm-origin", options->nvm_origin,
                  "NVM measurement origin: principal (VisualSFM) or topleft (COLMAP's export)")
      ->check(CLI::IsMember({"principal", "topleft"}))
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "Print one JSON object instead of text");
  cmd->callback([options] { run_inspect(*options); });
}

}  // namespace geomloss::apps
