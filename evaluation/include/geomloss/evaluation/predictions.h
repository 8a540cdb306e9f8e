// Poses made by any program for photos (docs/evaluation.md, "Predictions files"):
// `geomloss predict` writes them, `geomloss eval --predictions` evaluates them against a dataset
// split, so poses from a Python loop or another method reach `geomloss tables` beside ours.
//
//   CSV (a name not ending in .txt): the header exactly image,x,y,z,qw,qx,qy,qz[,inference_ms],
//     then one row per image: the camera centre in the dataset's ORIGINAL frame and q = (w, x,
//     y, z), world to camera (any non-zero scale). All seven pose fields empty: no pose (a
//     failed image). Blank lines are skipped. RFC 4180 quoting; each number a whole finite field.
//   COLMAP images.txt (a name ending in .txt): as COLMAP writes it (q and t = -R c); the image
//     and camera ids are not used, images are matched by name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/datasets/dataset.h"
#include "geomloss/evaluation/results.h"

namespace geomloss::evaluation {

// The file's predictions in file order; lines (when given) receives each one's 1-based line.
// sfm::FormatError naming the file and the line: a wrong header, a wrong number of fields, a
// number that does not parse, a partly empty pose, a zero quaternion, an empty or repeated name,
// and every error of the images.txt reader.
std::vector<Prediction> read_predictions(const std::filesystem::path& file,
                                         std::vector<std::uint64_t>* lines = nullptr);

// The CSV form (with inference_ms; `%.17g` numbers, so poses read back exactly). std::runtime_error
// when the file cannot be written.
void write_predictions_csv(const std::filesystem::path& file, const std::vector<Prediction>& predictions);

// The images.txt form: image ids 1, 2, ... in the given order, camera id 1 for all (no
// cameras.txt is written), q normalised; images without a pose are left out.
// std::invalid_argument for a name images.txt cannot hold (empty, a blank or a line break).
void write_predictions_images_txt(const std::filesystem::path& file, const std::vector<Prediction>& predictions);

// The visual-localization benchmarks' submission lines (visuallocalization.net): "NAME qw qx qy qz
// tx ty tz", world to camera, q normalised, %.17g; NAME the prediction's image name, or its last
// path component with `basename`. Images without a pose are left out. std::invalid_argument for a
// name that a line cannot hold (empty, a blank or a line break).
void write_predictions_visloc(const std::filesystem::path& file, const std::vector<Prediction>& predictions,
                              bool basename = false);

struct SplitPredictions {
  std::vector<Prediction> predictions;  // one per image of the split, in the split's order
  std::vector<std::string> missing;     // split images the file has no line for (no pose)
  std::vector<std::string> ignored;     // lines naming images outside the split (ignore_extra)
};

// The file's predictions for `split` ("train" or "test") of the dataset. An image of the split
// that the file leaves out counts as failed (no pose), as a query a method could not answer.
// sfm::FormatError naming the file and the line of an image that is not in the split, unless
// `ignore_extra` (then it is left out and listed in `ignored`: a file of poses for a whole photo
// folder, train and test images together); std::invalid_argument for an unknown split.
SplitPredictions predictions_for_split(const datasets::Dataset& dataset, const std::string& split,
                                       const std::filesystem::path& file, bool ignore_extra = false);

}  // namespace geomloss::evaluation
