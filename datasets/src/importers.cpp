#include "geomloss/datasets/importers.h"

#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "geomloss/datasets/image_header.h"
#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/open_model.h"
#include "geomloss/datasets/image_files.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;

std::string absolute_string(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

// The images folder: --images, else the format's own guess (may not exist).
std::string images_dir_or(const ImportOptions& o, const fs::path& fallback) {
  return o.images.empty() ? absolute_string(fallback) : absolute_string(o.images);
}

// Sizes of the named images found under `dir` (PNG/JPEG headers).
sfm::ImageSizeMap image_sizes(const std::vector<std::string>& names, const fs::path& dir) {
  sfm::ImageSizeMap sizes;
  for (const std::string& name : names) {
    if (const auto s = read_image_size(dir / name)) sizes[name] = *s;
  }
  return sizes;
}

void apply_split(const ImportOptions& o, ImportedScene* imported) {
  if (!o.test_list.empty()) {
    imported->split = split_from_test_list(imported->scene, o.test_list);
    imported->metadata.notes["split"] = "test images from " + absolute_string(o.test_list) + ", the rest train";
  } else {
    imported->split = split_every_nth(imported->scene, o.test_every);
    imported->metadata.notes["split"] =
        o.test_every == 0
            ? std::string("all images train (--test-every 0)")
            : fmt::format("image names sorted; position i (0-based) to test when i % {} == 0, else train",
                          o.test_every);
  }
}

void note_missing_principal_points(std::size_t count, ImportedScene* imported) {
  if (count == 0) return;
  imported->metadata.notes["principal_point"] =
      fmt::format("{} images of unknown size: principal point (0, 0), observations centred", count);
}

ImportedScene import_colmap(const ImportOptions& o) {
  ImportedScene imported;
  imported.scene = sfm::read_colmap_model(o.input);
  imported.metadata.source_format = SourceFormat::kColmap;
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

ImportedScene import_nvm(const ImportOptions& o) {
  sfm::NvmReadOptions read_options;
  read_options.measurement_origin = o.nvm_origin;
  const fs::path images = o.images.empty() ? o.input.parent_path() : o.images;
  sfm::NvmFile file = sfm::read_nvm(o.input, read_options);
  if (o.nvm_model >= file.models.size()) {
    throw sfm::FormatError(o.input.string(), fmt::format("has {} models; --nvm-model {} does not exist",
                                                         file.models.size(), o.nvm_model));
  }
  // The principal point NVM lacks comes from the image sizes: read again when any is found.
  std::vector<std::string> names;
  for (const auto& kv : file.models[o.nvm_model].scene.images) names.push_back(kv.second.name);
  read_options.image_sizes = image_sizes(names, images);
  if (!read_options.image_sizes.empty()) file = sfm::read_nvm(o.input, read_options);

  ImportedScene imported;
  sfm::NvmModel& model = file.models[o.nvm_model];
  imported.scene = std::move(model.scene);
  imported.metadata.source_format = SourceFormat::kNvm;
  imported.metadata.units = "unknown";
  imported.metadata.images_dir = images_dir_or(o, images);
  std::uint64_t other = 0;
  for (std::size_t m = 0; m < file.models.size(); ++m) {
    if (m != o.nvm_model) other += file.models[m].scene.images.size();
  }
  if (other != 0) imported.metadata.skipped["images of other nvm models"] = other;
  imported.metadata.notes["nvm_model"] = fmt::format(
      "model {} of {}; measurements relative to the {}", o.nvm_model, file.models.size(),
      o.nvm_origin == sfm::NvmMeasurementOrigin::kTopLeft ? "top-left corner" : "principal point");
  note_missing_principal_points(model.images_without_principal_point.size(), &imported);
  apply_split(o, &imported);
  return imported;
}

ImportedScene import_bundler(const ImportOptions& o) {
  const fs::path& bundle = o.input;
  const fs::path list = !o.bundler_list.empty() ? o.bundler_list : sfm::find_bundler_list(bundle).value_or(fs::path());
  const fs::path images = o.images.empty() ? bundle.parent_path() : o.images;
  sfm::BundlerReadOptions read_options;
  if (!list.empty()) {
    std::ifstream in(list, std::ios::binary);
    if (!in) throw sfm::FormatError(list.string(), "cannot open the list file");
    std::vector<std::string> names;
    for (const auto& e : sfm::read_bundler_list(in, list.string())) names.push_back(e.name);
    read_options.image_sizes = image_sizes(names, images);
  }
  sfm::BundlerModel model = sfm::read_bundler(bundle, list, read_options);
  ImportedScene imported;
  imported.scene = std::move(model.scene);
  imported.metadata.source_format = SourceFormat::kBundler;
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
      list.empty() ? std::string("none: images named by their 0-based camera index") : absolute_string(list);
  note_missing_principal_points(model.images_without_principal_point.size(), &imported);
  apply_split(o, &imported);
  return imported;
}

// A kapture folder: mapping/ + query/ give the split, one kapture is split as a COLMAP model is.
ImportedScene import_kapture(const ImportOptions& o) {
  KaptureOptions k = o.kapture;
  if (!o.images.empty()) k.images_dir = absolute_string(o.images);
  if (!o.test_list.empty() && fs::is_directory(o.input / "mapping") && fs::is_directory(o.input / "query")) {
    throw std::invalid_argument(o.input.string() + " holds mapping/ and query/, which give the split: --test-list is for "
                                "a folder that is one kapture");
  }
  std::string split_note;
  ImportedScene imported = read_kapture(o.input, k, [&](const sfm::Scene& scene) {
    ImportedScene split;
    split.scene = scene;
    apply_split(o, &split);
    split_note = split.metadata.notes["split"];
    return split.split;
  });
  if (!split_note.empty()) imported.metadata.notes["split"] = split_note;
  return imported;
}

}  // namespace

double scale_between_cameras(const sfm::Scene& scene, const std::string& image_a, const std::string& image_b,
                             double metres) {
  if (!(metres > 0) || !std::isfinite(metres)) {
    throw std::invalid_argument(fmt::format("--scale-from: the distance {:g} is not a positive number of metres", metres));
  }
  const auto centre = [&](const std::string& name) {
    for (const auto& [id, image] : scene.images) {
      if (image.name == name) return image.centre();
    }
    throw std::invalid_argument("--scale-from: the model has no registered image '" + name + "'");
  };
  const double d = (centre(image_a) - centre(image_b)).norm();
  if (!(d > 0)) {
    throw std::invalid_argument("--scale-from: " + image_a + " and " + image_b +
                                " have the same camera centre: their distance gives no scale");
  }
  return metres / d;
}

void scale_scene(sfm::Scene& scene, double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw std::invalid_argument("scale_scene: expected a positive finite factor");
  for (auto& [id, image] : scene.images) image.t *= factor;
  for (auto& [id, point] : scene.points3D) point.xyz *= factor;
}

ImportedScene import_scene(const ImportOptions& o) {
  ImportedScene imported;
  switch (o.format) {
    case SourceFormat::kColmap: imported = import_colmap(o); break;
    case SourceFormat::kNvm: imported = import_nvm(o); break;
    case SourceFormat::kBundler: imported = import_bundler(o); break;
    case SourceFormat::kCambridge: {
      CambridgeOptions c = o.cambridge;
      if (!o.images.empty()) c.images_dir = absolute_string(o.images);
      imported = read_cambridge_scene(o.input, c);
      break;
    }
    case SourceFormat::kSevenScenes: {
      SevenScenesOptions s = o.seven_scenes;
      if (!o.images.empty()) s.images_dir = absolute_string(o.images);
      imported = read_seven_scenes(o.input, s);
      break;
    }
    case SourceFormat::kDubrovnik: {
      DubrovnikOptions d = o.dubrovnik;
      if (!o.images.empty()) d.images_dir = absolute_string(o.images);
      imported = read_dubrovnik(o.input, d);
      break;
    }
    case SourceFormat::kKapture: imported = import_kapture(o); break;
    case SourceFormat::kSynthetic:
      throw std::invalid_argument("synthetic datasets are rendered (geomloss synth), not imported");
  }
  if (imported.metadata.source_path.empty()) imported.metadata.source_path = absolute_string(o.input);
  if (imported.split.train.empty()) {
    throw std::runtime_error(fmt::format("{}: no training images ({} images, {} test)", o.input.string(),
                                         imported.scene.images.size(), imported.split.test.size()));
  }
  if (o.scale && o.scale_from) throw std::invalid_argument("give --scale or --scale-from, not both");
  if (o.scale || o.scale_from) {
    const double factor = o.scale ? *o.scale
                                  : scale_between_cameras(imported.scene, o.scale_from->image_a, o.scale_from->image_b,
                                                          o.scale_from->metres);
    if (!(factor > 0) || !std::isfinite(factor)) {
      throw std::invalid_argument(fmt::format("--scale {:g}: expected a positive finite factor", factor));
    }
    scale_scene(imported.scene, factor);
    DatasetMetadata& m = imported.metadata;
    m.scale = factor;
    m.notes["scale"] =
        o.scale ? fmt::format("every centre and point x {:.9g} (--scale), from {} units", factor, m.units)
                : fmt::format("every centre and point x {:.9g} (--scale-from): the centres of {} and {} put {:g} m apart, "
                              "from {} units",
                              factor, o.scale_from->image_a, o.scale_from->image_b, o.scale_from->metres, m.units);
    m.units = "metres";
  }
  if (!o.images.empty()) {
    std::vector<std::string> names = imported.split.train;
    names.insert(names.end(), imported.split.test.begin(), imported.split.test.end());
    const std::size_t n = check_image_files(imported.scene, names, o.images, o.threads);
    imported.metadata.notes["images_checked"] = fmt::format(
        "{} listed images found in {}, each decoded at its camera's size (as stored: EXIF orientation ignored)", n,
        absolute_string(o.images));
  }
  return imported;
}

}  // namespace geomloss::datasets
