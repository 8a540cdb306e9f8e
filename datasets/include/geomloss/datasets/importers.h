// Every way a dataset directory is made from someone else's files (docs/formats.md): a
// COLMAP model, a VisualSFM NVM file, a Bundler bundle.out, a Cambridge Landmarks scene folder,
// a 7-Scenes scene folder, the Dubrovnik 6K distribution or a kapture, read into an ImportedScene
// that write_dataset writes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "geomloss/datasets/cambridge.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/dubrovnik.h"
#include "geomloss/datasets/kapture.h"
#include "geomloss/datasets/seven_scenes.h"
#include "geomloss/sfm/nvm_io.h"

namespace geomloss::datasets {

struct ImportOptions {
  SourceFormat format = SourceFormat::kColmap;  // kSynthetic is not imported (geomloss synth)
  std::filesystem::path input;                  // model folder or file, or dataset folder
  std::filesystem::path images;                 // images folder; empty: the source's own
  // COLMAP, NVM, Bundler and a single kapture have no split of their own: a list of test names,
  // else every test_every-th sorted name (split_every_nth).
  std::filesystem::path test_list;
  std::size_t test_every = 8;
  std::filesystem::path bundler_list;           // empty: sfm::find_bundler_list
  sfm::NvmMeasurementOrigin nvm_origin = sfm::NvmMeasurementOrigin::kPrincipalPoint;
  std::size_t nvm_model = 0;
  CambridgeOptions cambridge;
  SevenScenesOptions seven_scenes;
  DubrovnikOptions dubrovnik;
  KaptureOptions kapture;  // its depth geometry options
  int threads = 0;  // decoding the images of `images` (<= 0: all cores)
  // The model's scale, for a source without one (COLMAP, NVM, Bundler: "unknown" units): every
  // camera centre and point multiplied by `scale`, or by the factor that puts the camera centres
  // of two images `scale_from` metres apart; either makes the dataset's units metres. At most
  // one of the two.
  std::optional<double> scale;
  struct ScaleFrom {
    std::string image_a, image_b;
    double metres = 0;
  };
  std::optional<ScaleFrom> scale_from;
};

// The factor that puts the centres of images a and b (by name) `metres` apart.
// std::invalid_argument naming what is wrong: an image the scene does not hold, two centres at
// the same place, a distance that is not a positive number.
double scale_between_cameras(const sfm::Scene& scene, const std::string& image_a, const std::string& image_b,
                             double metres);
// Every camera centre and 3-D point of `scene` multiplied by `factor` (> 0 and finite): the
// rotations stay, a translation t = -R c becomes factor t.
void scale_scene(sfm::Scene& scene, double factor);

// Reads the source, splits it and fills the metadata it knows (source_path absolute). With
// `images` given, every image of both splits must exist there and decode at its camera's size
// (check_image_files); metadata.notes["images_checked"] says how many did.
// FormatError naming the file for bad input; std::runtime_error when no image is left to
// train on.
ImportedScene import_scene(const ImportOptions& options);

}  // namespace geomloss::datasets
