// `geomloss import --format colmap|nvm|bundler|cambridge|7scenes|dubrovnik|kapture --input PATH --out DIR`:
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
#include "dataset_summary.h"
#include "split_scale_options.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/importers.h"
#include "geomloss/datasets/splits.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;

struct ImportCliOptions {
  std::string format, input, out, images, list;
  SplitScaleOptions split_scale;
  bool overwrite = false;
  std::size_t details = 20;
  std::string nvm_origin = "principal";
  std::size_t nvm_model = 0;
  datasets::CambridgeOptions cambridge;
  datasets::SevenScenesOptions seven;
  bool no_keys = false;

  datasets::ImportOptions import_options() const {
    datasets::ImportOptions i;
    i.format = *datasets::parse_source_format(format);
    i.input = input;
    i.images = images;
    i.bundler_list = list;
    i.nvm_origin = nvm_origin == "topleft" ? sfm::NvmMeasurementOrigin::kTopLeft
                                           : sfm::NvmMeasurementOrigin::kPrincipalPoint;
    i.nvm_model = nvm_model;
    i.cambridge = cambridge;
    i.seven_scenes = seven;
    static_cast<datasets::DepthGeometryOptions&>(i.kapture) = seven;  // kapture depth maps: the same options
    i.dubrovnik.use_keys = !no_keys;
    i.dubrovnik.threads = seven.num_threads;
    i.threads = seven.num_threads;
    split_scale.apply(i);
    return i;
  }
};

void run_import(const ImportCliOptions& o) {
  const datasets::ImportedScene imported = datasets::import_scene(o.import_options());
  datasets::WriteDatasetOptions write_options;
  write_options.overwrite = o.overwrite;
  const datasets::DatasetMetadata m = datasets::write_dataset(o.out, imported.scene, imported.split.train,
                                                    imported.split.test, imported.metadata, write_options);
  if (!imported.image_links.empty()) {
    datasets::link_images(fs::path(o.out) / m.images_dir, imported.image_links);
    std::cout << fmt::format("import: {} photos linked under {}\n", imported.image_links.size(),
                             (fs::path(o.out) / m.images_dir).string());
  }

  print_dataset_summary("import", o.out, imported, m, o.details);
  if (o.images.empty()) {
    // Training, eval --run, predict --split and localize read the photos from images_dir.
    const datasets::Dataset written = datasets::read_dataset(o.out);
    std::size_t missing = datasets::missing_photos(written, written.train).size();
    missing += datasets::missing_photos(written, written.test).size();
    if (missing > 0) {
      const datasets::DatasetCounts& c = m.counts;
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
  cmd->add_option("--format", o->format, "colmap, nvm, bundler, cambridge, 7scenes, dubrovnik or kapture")
      ->required()
      ->check(CLI::IsMember({"colmap", "nvm", "bundler", "cambridge", "7scenes", "dubrovnik", "kapture"}));
  cmd->add_option("--input", o->input,
                  "COLMAP model folder, .nvm file, bundle.out, Cambridge scene folder, 7-Scenes scene folder, the "
                  "Dubrovnik6K folder, or a kapture folder (one kapture, or mapping/ and query/)")
      ->required();
  cmd->add_option("--out", o->out, "Dataset directory to write")->required();
  cmd->add_option("--images", o->images,
                  "Images folder recorded in metadata.json (default: the source's); every listed image must be "
                  "there and decode at its camera's size");
  cmd->add_option("--list", o->list, "bundler: list.txt (default: list.txt beside bundle.out)");
  add_split_scale_options(cmd, o->split_scale);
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
  cmd->add_option("--voxel", o->seven.voxel_size, "7scenes, kapture depth maps: voxel size of the geometry (metres)")
      ->capture_default_str();
  cmd->add_option("--frame-stride", o->seven.frame_stride, "7scenes, kapture depth maps: geometry from every N-th training frame")
      ->capture_default_str();
  cmd->add_option("--pixel-stride", o->seven.pixel_stride, "7scenes, kapture depth maps: every N-th depth pixel")
      ->capture_default_str();
  cmd->add_option("--min-voxel-samples", o->seven.min_voxel_samples, "7scenes, kapture depth maps: samples a voxel needs")
      ->capture_default_str();
  cmd->add_option("--depth-tolerance", o->seven.depth_tolerance,
                  "7scenes, kapture depth maps: |z - depth| for a visible point (metres)")
      ->capture_default_str();
  cmd->add_option("--max-observations", o->seven.max_observations_per_image,
                  "7scenes, kapture depth maps: observations kept per image (0: all)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seven.seed, "7scenes, kapture depth maps: seed of the observation subsampling")
      ->capture_default_str();
  cmd->add_flag("!--no-colour", o->seven.colour, "7scenes, kapture depth maps: do not read colour images for point colours");
  cmd->add_option("--threads", o->seven.num_threads,
                  "Threads for 7scenes and kapture depth geometry, dubrovnik key files and the --images check (0: all cores)")
      ->capture_default_str();
  // Dubrovnik 6K
  cmd->add_flag("--no-keys", o->no_keys, "dubrovnik: ignore the db/ and query/ key files");
  cmd->callback([o] { run_import(*o); });
}

}  // namespace geomloss::apps
