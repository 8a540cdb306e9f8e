// `geomloss import --format colmap|nvm|bundler|cambridge|7scenes|dubrovnik --input PATH --out DIR`:
// reads a model or a dataset folder and writes the canonical dataset directory
// (docs/formats.md, "Dataset directory"). The importers, the split rules and the writer live
// in datasets/; this file maps options onto them and prints the summary.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/importers.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;

struct ImportCliOptions {
  std::string format, input, out, images, list, test_list;
  std::size_t test_every = 8;
  bool overwrite = false;
  std::size_t details = 20;
  std::string nvm_origin = "principal";
  std::size_t nvm_model = 0;
  datasets::CambridgeOptions cambridge;
  datasets::SevenScenesOptions seven;
  bool no_keys = false;
  double scale = 0;                     // 0: not given
  std::vector<std::string> scale_from;  // IMAGE_A IMAGE_B METRES

  datasets::ImportOptions import_options() const {
    datasets::ImportOptions i;
    i.format = *datasets::parse_source_format(format);
    i.input = input;
    i.images = images;
    i.test_list = test_list;
    i.test_every = test_every;
    i.bundler_list = list;
    i.nvm_origin = nvm_origin == "topleft" ? sfm::NvmMeasurementOrigin::kTopLeft
                                           : sfm::NvmMeasurementOrigin::kPrincipalPoint;
    i.nvm_model = nvm_model;
    i.cambridge = cambridge;
    i.seven_scenes = seven;
    i.dubrovnik.use_keys = !no_keys;
    i.dubrovnik.threads = seven.num_threads;
    i.threads = seven.num_threads;
    if (scale != 0) i.scale = scale;
    if (!scale_from.empty()) {
      double metres = 0;
      try {
        std::size_t used = 0;
        metres = std::stod(scale_from[2], &used);
        if (used != scale_from[2].size()) metres = 0;
      } catch (const std::exception&) {
        metres = 0;
      }
      if (!(metres > 0)) {
        throw CLI::ValidationError("--scale-from",
                                   "'" + scale_from[2] + "' is not a positive distance in metres (IMAGE_A IMAGE_B METRES)");
      }
      i.scale_from = datasets::ImportOptions::ScaleFrom{scale_from[0], scale_from[1], metres};
    }
    return i;
  }
};

void run_import(const ImportCliOptions& o) {
  const datasets::ImportedScene imported = datasets::import_scene(o.import_options());
  datasets::WriteDatasetOptions write_options;
  write_options.overwrite = o.overwrite;
  const datasets::DatasetMetadata m = datasets::write_dataset(o.out, imported.scene, imported.split.train,
                                                    imported.split.test, imported.metadata, write_options);

  const datasets::DatasetCounts& c = m.counts;
  std::cout << fmt::format("geomloss import: wrote {} ({} from {})\n", o.out, datasets::source_format_name(m.source_format),
                           m.source_path);
  std::cout << fmt::format("  cameras {}, images {} (train {}, test {}), points {}, observations {}\n",
                           c.cameras, c.images, c.train, c.test, c.points, c.observations);
  std::cout << fmt::format("  frame offset (mean training centre) {:.9g} {:.9g} {:.9g} ({})\n",
                           m.frame_offset.x(), m.frame_offset.y(), m.frame_offset.z(), m.units);
  if (m.units != "metres") {
    std::cout << "  units: unknown (the model's own scale): lengths print as 'units'; give --scale S or --scale-from "
                 "IMAGE_A IMAGE_B METRES to make them metres\n";
  }
  std::cout << fmt::format("  images: {}\n", m.images_dir);
  for (const auto& [key, value] : m.notes) std::cout << fmt::format("  {}: {}\n", key, value);
  if (m.accuracy_threshold) {
    std::cout << fmt::format("  accuracy threshold: < {:g} m and < {:g} deg\n", m.accuracy_threshold->position_m,
                             m.accuracy_threshold->rotation_deg);
  }
  if (!m.keys_dir.empty()) std::cout << fmt::format("  key files: {}\n", m.keys_dir);
  if (m.skipped.empty()) {
    std::cout << "  skipped: nothing\n";
  } else {
    for (const auto& [reason, count] : m.skipped) std::cout << fmt::format("  skipped: {} x {}\n", count, reason);
  }
  for (std::size_t i = 0; i < imported.details.size() && i < o.details; ++i) {
    std::cout << "    " << imported.details[i] << "\n";
  }
  if (imported.details.size() > o.details) {
    std::cout << fmt::format("    ... and {} more (--details N)\n", imported.details.size() - o.details);
  }
  if (c.test == 0) std::cout << "  warning: the test split is empty\n";
  if (o.images.empty()) {
    // Training, eval --run, predict --split and localize read the photos from images_dir.
    const datasets::Dataset written = datasets::read_dataset(o.out);
    std::size_t missing = 0;
    for (const auto* split : {&written.train, &written.test}) {
      for (sfm::image_t id : *split) missing += fs::is_regular_file(written.images_path() / written.scene.images.at(id).name) ? 0 : 1;
    }
    if (missing > 0) {
      std::cout << fmt::format("  warning: {} of {} photos are not in images_dir {}: train, eval --run, predict --split "
                               "and localize need them; import again with --images DIR (the photos' folder), which also "
                               "checks that each decodes at its camera's size\n",
                               missing, c.train + c.test, written.images_path().string());
    } else {
      std::cout << fmt::format("  note: the photos are in {} but were not decoded; --images DIR checks each one\n",
                               written.images_path().string());
    }
  }
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto o = std::make_shared<ImportCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Import a model or dataset into a geomloss dataset directory (docs/formats.md)");
  cmd->add_option("--format", o->format, "colmap, nvm, bundler, cambridge, 7scenes or dubrovnik")
      ->required()
      ->check(CLI::IsMember({"colmap", "nvm", "bundler", "cambridge", "7scenes", "dubrovnik"}));
  cmd->add_option("--input", o->input,
                  "COLMAP model folder, .nvm file, bundle.out, Cambridge scene folder, 7-Scenes scene folder or the "
                  "Dubrovnik6K folder")
      ->required();
  cmd->add_option("--out", o->out, "Dataset directory to write")->required();
  cmd->add_option("--images", o->images,
                  "Images folder recorded in metadata.json (default: the source's); every listed image must be "
                  "there and decode at its camera's size");
  cmd->add_option("--list", o->list, "bundler: list.txt (default: list.txt beside bundle.out)");
  CLI::Option* test_list = cmd->add_option(
      "--test-list", o->test_list,
      "colmap/nvm/bundler: file of test image names, lines 'name' or 'name 0 focal' (the rest train)");
  CLI::Option* test_every = cmd->add_option("--test-every", o->test_every,
                                            "colmap/nvm/bundler: names sorted, every N-th from the first to test (0: none)")
                                ->capture_default_str();
  test_list->excludes(test_every);  // two ways to give the split: one, never a silent choice
  CLI::Option* scale = cmd->add_option("--scale", o->scale,
                                       "Multiply every camera centre and point by S: the model's units become metres "
                                       "(COLMAP, NVM and Bundler models have no scale of their own)")
                           ->check(CLI::PositiveNumber);
  CLI::Option* scale_from =
      cmd->add_option("--scale-from", o->scale_from,
                      "The scale that puts the camera centres of two images a known distance apart: IMAGE_A IMAGE_B "
                      "METRES (their names in the model); the units become metres")
          ->expected(3)
          ->type_name("IMAGE_A IMAGE_B METRES");
  scale->excludes(scale_from);
  cmd->add_flag("--overwrite", o->overwrite, "Replace a dataset already in --out");
  cmd->add_option("--details", o->details, "Skipped items listed in the summary")->capture_default_str();
  cmd->add_option("--nvm-origin", o->nvm_origin,
                  "nvm: measurements relative to the 'principal' point (VisualSFM) or the 'topleft' "
                  "corner (COLMAP's exporter)")
      ->check(CLI::IsMember({"principal", "topleft"}))
      ->capture_default_str();
  cmd->add_option("--nvm-model", o->nvm_model, "nvm: index of the model to import")->capture_default_str();
  // Cambridge
  cmd->add_option("--outlier-factor", o->cambridge.outlier_factor,
                  "cambridge: skip centres farther than this x the median distance from the median")
      ->capture_default_str();
  cmd->add_option("--default-width", o->cambridge.default_width, "cambridge: image width when unreadable")
      ->capture_default_str();
  cmd->add_option("--default-height", o->cambridge.default_height, "cambridge: image height when unreadable")
      ->capture_default_str();
  cmd->add_option("--fallback-focal", o->cambridge.fallback_focal,
                  "cambridge: focal of images without an NVM camera (0: median NVM focal, else width)")
      ->capture_default_str();
  cmd->add_flag("!--no-nvm", o->cambridge.use_nvm, "cambridge: ignore reconstruction.nvm");
  // 7-Scenes
  cmd->add_option("--fx", o->seven.fx, "7scenes: focal x (pixels)")->capture_default_str();
  cmd->add_option("--fy", o->seven.fy, "7scenes: focal y (pixels)")->capture_default_str();
  cmd->add_option("--cx", o->seven.cx, "7scenes: principal point x")->capture_default_str();
  cmd->add_option("--cy", o->seven.cy, "7scenes: principal point y")->capture_default_str();
  cmd->add_option("--width", o->seven.width, "7scenes: image width")->capture_default_str();
  cmd->add_option("--height", o->seven.height, "7scenes: image height")->capture_default_str();
  cmd->add_option("--voxel", o->seven.voxel_size, "7scenes: voxel size of the geometry (metres)")
      ->capture_default_str();
  cmd->add_option("--frame-stride", o->seven.frame_stride, "7scenes: geometry from every N-th training frame")
      ->capture_default_str();
  cmd->add_option("--pixel-stride", o->seven.pixel_stride, "7scenes: every N-th depth pixel")
      ->capture_default_str();
  cmd->add_option("--min-voxel-samples", o->seven.min_voxel_samples, "7scenes: samples a voxel needs")
      ->capture_default_str();
  cmd->add_option("--depth-tolerance", o->seven.depth_tolerance,
                  "7scenes: |z - depth| for a visible point (metres)")
      ->capture_default_str();
  cmd->add_option("--max-observations", o->seven.max_observations_per_image,
                  "7scenes: observations kept per image (0: all)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seven.seed, "7scenes: seed of the observation subsampling")
      ->capture_default_str();
  cmd->add_flag("!--no-colour", o->seven.colour, "7scenes: do not read colour images for point colours");
  cmd->add_option("--threads", o->seven.num_threads,
                  "Threads for 7scenes geometry, dubrovnik key files and the --images check (0: all cores)")
      ->capture_default_str();
  // Dubrovnik 6K
  cmd->add_flag("--no-keys", o->no_keys, "dubrovnik: ignore the db/ and query/ key files");
  cmd->callback([o] { run_import(*o); });
}

}  // namespace geomloss::apps
