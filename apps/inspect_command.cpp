// `geomloss inspect MODEL`: the numbers `colmap model_analyzer` prints, with the same labels
// and formatting, then extents and visible points per image; `--json` for scripts.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "model_source.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene_statistics.h"

namespace geomloss::apps {
namespace {

struct InspectOptions {
  ModelSource source;
  bool json = false;
};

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

// The metadata of the dataset whose model MODEL is (DIR/model), if it is one.
std::optional<datasets::DatasetMetadata> dataset_metadata(const std::filesystem::path& model) {
  std::filesystem::path p = model.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "DIR/model/"
  const std::filesystem::path meta = p.parent_path() / "metadata.json";
  if (p.filename() == "model" && std::filesystem::is_regular_file(meta)) return datasets::read_dataset_metadata(meta);
  return std::nullopt;
}

std::string units_text(const datasets::DatasetMetadata& m) {
  if (m.units != "metres") return "unknown (the model's own scale; `geomloss import --scale` or --scale-from gives metres)";
  if (!m.scale) return "metres";
  return m.notes.count("scale") ? "metres (" + m.notes.at("scale") + ")" : fmt::format("metres (the source x {:.9g})", *m.scale);
}

void run_inspect(const InspectOptions& options) {
  // A dataset directory is inspected as its model (DIR/model), with its units.
  const std::filesystem::path given = options.source.path;
  const std::filesystem::path model =
      std::filesystem::is_regular_file(given / "metadata.json") && std::filesystem::is_directory(given / "model")
          ? given / "model"
          : given;
  const sfm::ModelSummary summary = sfm::summarize_model(model.string(), options.source.open_options());
  const sfm::SceneStatistics& s = summary.statistics;
  const std::optional<datasets::DatasetMetadata> dataset = dataset_metadata(model);
  if (options.json) {
    nlohmann::json j = {
        {"model", options.source.path},
        {"format", sfm::model_format_name(summary.format)},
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
    if (dataset) {
      j["units"] = dataset->units;
      j["scale"] = dataset->scale ? nlohmann::json(*dataset->scale) : nlohmann::json();
    }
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
  if (dataset) std::cout << "Units: " << units_text(*dataset) << "\n";
}

}  // namespace

void add_inspect_command(CLI::App& app) {
  auto options = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Print a model's summary (as `colmap model_analyzer`), extents and visibility");
  add_model_source_options(*cmd, options->source, "MODEL");
  cmd->add_flag("--json", options->json, "Print one JSON object instead of text");
  cmd->callback([options] { run_inspect(*options); });
}

}  // namespace geomloss::apps
