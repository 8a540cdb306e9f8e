// `geomloss import --format colmap|nvm|bundler|cambridge|7scenes --input PATH --out DIR`:
// reads a model or a dataset folder and writes the canonical dataset directory
// (docs/formats.md, "Dataset directory"). The readers, the split rules and the writer live
// in geomloss_sfm; this file maps options onto them and prints the summary.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/cambridge.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/dataset.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/seven_scenes.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;

struct ImportOptions {
  std::string format;
  std::string input;
  std::string out;
  std::string images;
  std::string list;
  std::string test_list;
  std::size_t test_every = 8;
  bool overwrite = false;
  std::size_t details = 20;
  // nvm
  std::string nvm_origin = "principal";
  std::size_t nvm_model = 0;
  sfm::CambridgeOptions cambridge;
  sfm::SevenScenesOptions seven;
};

std::string absolute_string(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

// The images folder: --images, else the format's own guess (may not exist).
std::string images_dir_or(const ImportOptions& o, const fs::path& fallback) {
  return o.images.empty() ? absolute_string(fallback) : absolute_string(o.images);
}

// Sizes of the named images found under `dir` (PNG/JPEG headers).
sfm::ImageSizeMap image_sizes(const std::vector<std::string>& names, const fs::path& dir) {
  sfm::ImageSizeMap sizes;
  for (const std::string& name : names) {
    if (const auto s = sfm::read_image_size(dir / name)) sizes[name] = *s;
  }
  return sizes;
}

void apply_split(const ImportOptions& o, sfm::ImportedScene* imported) {
  if (!o.test_list.empty()) {
    imported->split = sfm::split_from_test_list(imported->scene, o.test_list);
    imported->metadata.notes["split"] = "test images from " + absolute_string(o.test_list) + ", the rest train";
  } else {
    imported->split = sfm::split_every_nth(imported->scene, o.test_every);
    imported->metadata.notes["split"] =
        o.test_every == 0
            ? std::string("all images train (--test-every 0)")
            : fmt::format("image names sorted; position i (0-based) to test when i % {} == 0, else train",
                          o.test_every);
  }
}

sfm::ImportedScene import_colmap(const ImportOptions& o) {
  sfm::ImportedScene imported;
  imported.scene = sfm::read_colmap_model(o.input);
  imported.metadata.source_format = "colmap";
  imported.metadata.units = "unknown";
  if (!o.images.empty()) {
    imported.metadata.images_dir = absolute_string(o.images);
  } else {
    // COLMAP projects keep images/ beside sparse/ (PROJECT/sparse/0 or PROJECT/sparse).
    const fs::path model = fs::absolute(o.input).lexically_normal();
    std::string found;
    for (const fs::path& candidate : {model.parent_path() / "images", model.parent_path().parent_path() / "images"}) {
      if (fs::is_directory(candidate)) {
        found = candidate.lexically_normal().string();
        break;
      }
    }
    if (found.empty()) {
      imported.metadata.notes["images_dir"] = "not located: copy them to DIR/images or edit images_dir";
    }
    imported.metadata.images_dir = found.empty() ? "images" : found;
  }
  apply_split(o, &imported);
  return imported;
}

sfm::ImportedScene import_nvm(const ImportOptions& o) {
  sfm::NvmReadOptions read_options;
  if (o.nvm_origin == "topleft") read_options.measurement_origin = sfm::NvmMeasurementOrigin::kTopLeft;
  const fs::path images = o.images.empty() ? fs::path(o.input).parent_path() : fs::path(o.images);
  sfm::NvmFile file = sfm::read_nvm(fs::path(o.input), read_options);
  if (o.nvm_model >= file.models.size()) {
    throw sfm::FormatError(o.input, fmt::format("has {} models; --nvm-model {} does not exist",
                                                file.models.size(), o.nvm_model));
  }
  // The principal point NVM lacks comes from the image sizes: read again when any is found.
  std::vector<std::string> names;
  for (const auto& kv : file.models[o.nvm_model].scene.images) names.push_back(kv.second.name);
  read_options.image_sizes = image_sizes(names, images);
  if (!read_options.image_sizes.empty()) file = sfm::read_nvm(fs::path(o.input), read_options);

  sfm::ImportedScene imported;
  sfm::NvmModel& model = file.models[o.nvm_model];
  imported.scene = std::move(model.scene);
  imported.metadata.source_format = "nvm";
  imported.metadata.units = "unknown";
  imported.metadata.images_dir = images_dir_or(o, images);
  std::uint64_t other = 0;
  for (std::size_t m = 0; m < file.models.size(); ++m) {
    if (m != o.nvm_model) other += file.models[m].scene.images.size();
  }
  if (other != 0) imported.metadata.skipped["images of other nvm models"] = other;
  imported.metadata.notes["nvm_model"] =
      fmt::format("model {} of {}; measurements relative to the {}", o.nvm_model, file.models.size(),
                  o.nvm_origin == "topleft" ? "top-left corner" : "principal point");
  if (!model.images_without_principal_point.empty()) {
    imported.metadata.notes["principal_point"] =
        fmt::format("{} images of unknown size: principal point (0, 0), observations centred",
                    model.images_without_principal_point.size());
  }
  apply_split(o, &imported);
  return imported;
}

sfm::ImportedScene import_bundler(const ImportOptions& o) {
  const fs::path bundle(o.input);
  fs::path list = o.list;
  if (list.empty() && fs::is_regular_file(bundle.parent_path() / "list.txt")) {
    list = bundle.parent_path() / "list.txt";
  }
  const fs::path images = o.images.empty() ? bundle.parent_path() : fs::path(o.images);
  sfm::BundlerReadOptions read_options;
  if (!list.empty()) {
    std::ifstream in(list, std::ios::binary);
    if (!in) throw sfm::FormatError(list.string(), "cannot open the list file");
    std::vector<std::string> names;
    for (const auto& e : sfm::read_bundler_list(in, list.string())) names.push_back(e.name);
    read_options.image_sizes = image_sizes(names, images);
  }
  sfm::BundlerModel model = sfm::read_bundler(bundle, list, read_options);
  sfm::ImportedScene imported;
  imported.scene = std::move(model.scene);
  imported.metadata.source_format = "bundler";
  imported.metadata.units = "unknown";
  imported.metadata.images_dir = images_dir_or(o, images);
  if (!model.unregistered.empty()) {
    imported.metadata.skipped["unregistered camera"] = model.unregistered.size();
    for (const auto& u : model.unregistered) {
      imported.details.push_back(fmt::format("{}: camera {} ({}) is unregistered (all zeros): skipped",
                                             bundle.string(), u.index, u.name));
    }
  }
  imported.metadata.notes["list"] =
      list.empty() ? std::string("none: images named by their 0-based camera index")
                   : absolute_string(list);
  if (!model.images_without_principal_point.empty()) {
    imported.metadata.notes["principal_point"] =
        fmt::format("{} images of unknown size: principal point (0, 0), observations centred",
                    model.images_without_principal_point.size());
  }
  apply_split(o, &imported);
  return imported;
}

void run_import(const ImportOptions& o) {
  sfm::ImportedScene imported;
  if (o.format == "colmap") {
    imported = import_colmap(o);
  } else if (o.format == "nvm") {
    imported = import_nvm(o);
  } else if (o.format == "bundler") {
    imported = import_bundler(o);
  } else if (o.format == "cambridge") {
    sfm::CambridgeOptions c = o.cambridge;
    if (!o.images.empty()) c.images_dir = absolute_string(o.images);
    imported = sfm::read_cambridge_scene(o.input, c);
  } else {  // 7scenes (CLI11 checks the set)
    sfm::SevenScenesOptions s = o.seven;
    if (!o.images.empty()) s.images_dir = absolute_string(o.images);
    imported = sfm::read_seven_scenes(o.input, s);
  }
  if (imported.metadata.source_path.empty()) imported.metadata.source_path = absolute_string(o.input);
  if (imported.split.train.empty()) {
    throw std::runtime_error(fmt::format("{}: no training images ({} images, {} test)", o.input,
                                         imported.scene.images.size(), imported.split.test.size()));
  }
  sfm::WriteDatasetOptions write_options;
  write_options.overwrite = o.overwrite;
  const sfm::DatasetMetadata m = sfm::write_dataset(o.out, imported.scene, imported.split.train,
                                                    imported.split.test, imported.metadata, write_options);

  const sfm::DatasetCounts& c = m.counts;
  std::cout << fmt::format("geomloss import: wrote {} ({} from {})\n", o.out, m.source_format, m.source_path);
  std::cout << fmt::format("  cameras {}, images {} (train {}, test {}), points {}, observations {}\n",
                           c.cameras, c.images, c.train, c.test, c.points, c.observations);
  std::cout << fmt::format("  frame offset (mean training centre) {:.9g} {:.9g} {:.9g} ({})\n",
                           m.frame_offset.x(), m.frame_offset.y(), m.frame_offset.z(), m.units);
  std::cout << fmt::format("  images: {}\n", m.images_dir);
  for (const auto& [key, value] : m.notes) std::cout << fmt::format("  {}: {}\n", key, value);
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
}

}  // namespace

void add_import_command(CLI::App& app) {
  auto o = std::make_shared<ImportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Import a model or dataset into a geomloss dataset directory (docs/formats.md)");
  cmd->add_option("--format", o->format, "colmap, nvm, bundler, cambridge or 7scenes")
      ->required()
      ->check(CLI::IsMember({"colmap", "nvm", "bundler", "cambridge", "7scenes"}));
  cmd->add_option("--input", o->input,
                  "COLMAP model folder, .nvm file, bundle.out, Cambridge scene folder or 7-Scenes scene folder")
      ->required();
  cmd->add_option("--out", o->out, "Dataset directory to write")->required();
  cmd->add_option("--images", o->images, "Images folder recorded in metadata.json (default: the source's)");
  cmd->add_option("--list", o->list, "bundler: list.txt (default: list.txt beside bundle.out)");
  cmd->add_option("--test-list", o->test_list,
                  "colmap/nvm/bundler: file of test image names (the rest train)");
  cmd->add_option("--test-every", o->test_every,
                  "colmap/nvm/bundler: names sorted, every N-th from the first to test (0: none)")
      ->capture_default_str();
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
  cmd->add_option("--threads", o->seven.num_threads, "7scenes: threads (0: all cores)")->capture_default_str();
  cmd->callback([o] { run_import(*o); });
}

}  // namespace geomloss::apps
