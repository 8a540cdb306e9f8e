// A folder of photos to a dataset through COLMAP (`geomloss reconstruct`): feature_extractor
// (one camera for all photos by default), exhaustive_matcher or sequential_matcher (video
// frames), mapper, then image_undistorter on the model with the most registered photos (the
// datasets' visibility and the losses ignore lens distortion, so the photos are undistorted to a
// pinhole camera first), imported with import's split and scale options (importers.h).
//
//   OUT/metadata.json, model/, train.txt, test.txt   the dataset (docs/formats.md)
//   OUT/colmap/database.db, sparse/K/                COLMAP's database and models
//   OUT/colmap/undistorted/images/, sparse/          the undistorted photos: the dataset's images_dir
//   OUT/colmap/logs/STAGE.log                        each COLMAP run's output
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/importers.h"

namespace geomloss::datasets {

struct ReconstructOptions {
  std::filesystem::path images;  // the photos (COLMAP reads sub-folders too and names photos by their path under it)
  std::filesystem::path out;
  std::string colmap = "colmap";      // the program, looked up in PATH
  std::string matcher = "exhaustive";  // or "sequential": each frame with its neighbours (video)
  int max_image_size = 0;             // SIFT's longest side (--SiftExtraction.max_image_size); 0: COLMAP's
  int max_features = 0;               // SIFT features per photo (--SiftExtraction.max_num_features); 0: COLMAP's
  bool single_camera = true;          // one camera (intrinsics) for every photo
  int threads = 0;                    // COLMAP's threads (<= 0: all cores)
  bool overwrite = false;             // replace a dataset or a COLMAP folder already in `out`
  // The split and the scale, as for `geomloss import` (format, input and images are set here).
  ImportOptions import;
};

struct ReconstructHooks {
  // Before each stage: its name ("feature_extractor", ...), 1-based index, the stage count.
  std::function<void(const std::string& stage, int index, int count)> stage;
};

struct ReconstructResult {
  std::size_t photos = 0;      // image files under `images`
  std::size_t registered = 0;  // in the largest model
  std::size_t models = 0;      // COLMAP's models
  std::filesystem::path model;  // the largest model's folder
  DatasetMetadata metadata;     // the written dataset's
  ImportedScene imported;       // what was written (details of what the import skipped)
  std::vector<std::pair<std::string, double>> stage_seconds;
  // What went unusually but did no harm: a matcher that finished its work and was stopped
  // because it did not exit (COLMAP 3.8 now and then hangs joining a thread at its end).
  std::vector<std::string> notes;
};

// std::runtime_error naming the stage and its log when COLMAP fails or registers no photo, when
// `colmap` cannot be started ("install it: apt-get install colmap, or give --colmap PATH"), when
// `out` already holds a dataset or a COLMAP folder (naming --overwrite); what import_scene and
// write_dataset throw for the import.
ReconstructResult reconstruct(const ReconstructOptions& options, const ReconstructHooks& hooks = {});

// The image files under `dir` (sub-folders too) that COLMAP reads: .jpg, .jpeg, .png, .tif,
// .tiff, .bmp in any case.
std::size_t count_photos(const std::filesystem::path& dir);

}  // namespace geomloss::datasets
