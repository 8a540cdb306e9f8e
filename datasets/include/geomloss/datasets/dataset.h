// The canonical dataset directory that `geomloss import` writes and `train`, `eval` and the
// structure-based baseline read (docs/formats.md, "Dataset directory"):
//
//   DIR/metadata.json   {"geomloss_dataset": 1, "source_format", "source_path", "images_dir",
//                        "frame_offset": [ox, oy, oz], "units", "counts", "skipped", "notes",
//                        optional "accuracy_threshold": {"position_m", "rotation_deg"},
//                        optional "keys_dir"}
//   DIR/model/          COLMAP binary model (cameras.bin, images.bin, points3D.bin) in the
//                       ORIGINAL frame of the source
//   DIR/train.txt       image names (exactly as in the model), one per line
//   DIR/test.txt
//   DIR/images/         optional; images_dir says where the images are
//
// frame_offset is the mean centre of the TRAINING cameras. Pose labels are expressed in a
// frame centred on it: label centre = Image::centre() - frame_offset, label q = Image::q
// (the rotation is unchanged by a translation of the world). Evaluation adds it back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geomloss/sfm/scene.h"

namespace geomloss::datasets {

inline constexpr int kDatasetVersion = 1;

struct DatasetCounts {
  std::uint64_t cameras = 0;
  std::uint64_t images = 0;
  std::uint64_t train = 0;
  std::uint64_t test = 0;
  std::uint64_t points = 0;
  std::uint64_t observations = 0;  // observations with a 3-D point (Scene::num_observations)
};

// What a dataset was imported from; metadata.json names it "colmap", "nvm", "bundler",
// "cambridge", "7scenes", "dubrovnik", "kapture" or "synthetic".
enum class SourceFormat { kColmap, kNvm, kBundler, kCambridge, kSevenScenes, kDubrovnik, kSynthetic, kKapture };
std::string source_format_name(SourceFormat format);
// std::nullopt for any other name.
std::optional<SourceFormat> parse_source_format(const std::string& name);

// The accuracy threshold a dataset is benchmarked at: an image is within it when its position
// error is below position_m AND its rotation error below rotation_deg (strict "<", as the
// paper's Table 2 writes "<2m, 5°"). Importers set the paper's (docs/evaluation.md).
struct AccuracyThreshold {
  double position_m = 0;
  double rotation_deg = 0;
};

struct DatasetMetadata {
  SourceFormat source_format = SourceFormat::kColmap;
  std::string source_path;
  // Relative to DIR, or absolute.
  std::string images_dir = "images";
  // The mean training camera centre (world frame of the model). write_dataset computes it.
  Eigen::Vector3d frame_offset = Eigen::Vector3d::Zero();
  // "metres" or "unknown".
  std::string units = "unknown";
  // The factor an import multiplied the source's centres and points by to make them metres
  // (import --scale / --scale-from; notes["scale"] says how); std::nullopt: as the source had them.
  std::optional<double> scale;
  DatasetCounts counts;  // write_dataset fills it from the scene and the splits
  // What the import left out, by reason, e.g. {"unregistered camera": 2}. Nothing is
  // dropped without a count here.
  std::map<std::string, std::uint64_t> skipped;
  // Format-specific notes (split rule, intrinsics assumptions, ...). In metadata.json an
  // object; a value that is not a JSON string reads back as its JSON text.
  std::map<std::string, std::string> notes;
  // The dataset's own accuracy threshold (Cambridge 2 m / 5 deg, Dubrovnik 10 m / 10 deg);
  // std::nullopt where the source has none (COLMAP, NVM, Bundler models).
  std::optional<AccuracyThreshold> accuracy_threshold;
  // Where Lowe SIFT key files of the images are (sfm/lowe_keys.h: an image NAME's keys are
  // keys_dir/NAME with its extension replaced by .key.gz or .key); relative to DIR or
  // absolute; empty when the dataset has none. Dubrovnik 6K ships them instead of photos.
  std::string keys_dir;
};

struct Dataset {
  std::filesystem::path dir;
  DatasetMetadata metadata;
  sfm::Scene scene;                 // DIR/model, original frame
  std::vector<sfm::image_t> train;  // image ids, in the order of train.txt
  std::vector<sfm::image_t> test;   // image ids, in the order of test.txt

  // images_dir resolved against dir (unchanged when absolute).
  std::filesystem::path images_path() const;
  // keys_dir resolved the same way; empty when the dataset has no key files.
  std::filesystem::path keys_path() const;
  // The label-frame centre of an image: centre - frame_offset.
  Eigen::Vector3d label_centre(sfm::image_t id) const;
};

// The names of a split, as written to train.txt / test.txt.
struct SplitNames {
  std::vector<std::string> train;
  std::vector<std::string> test;
};

// What a format-specific importer (cambridge.h, seven_scenes.h) hands to write_dataset: the
// scene in the source's frame, its split, and the metadata it knows (source_format, units,
// images_dir, skipped, notes; counts and frame_offset are filled by write_dataset).
struct ImportedScene {
  sfm::Scene scene;
  SplitNames split;
  DatasetMetadata metadata;
  // One line per skipped or suspicious item, for the import summary (e.g.
  // "dataset_train.txt: line 57: seq1/frame00001.png: centre ... is an outlier").
  std::vector<std::string> details;
  // Photos that lie in several folders (a kapture's mapping/ and query/), each image's name and
  // file, for link_images to gather under one images_dir; empty for every other source.
  std::vector<std::pair<std::string, std::filesystem::path>> image_links;
};

// Makes DIR/NAME a symbolic link to FILE (absolute) for every (NAME, FILE), folders as needed; an
// existing link to the same file is kept. std::runtime_error naming the path otherwise.
void link_images(const std::filesystem::path& dir,
                 const std::vector<std::pair<std::string, std::filesystem::path>>& links);

// The deterministic split of formats that have none (COLMAP, NVM, Bundler): image names
// sorted by byte value; the name at 0-based position i goes to test when i % n == 0 (every
// n-th name starting with the first, as LLFF's "llffhold"), else to train. n == 0: all
// train. Both lists are in name order.
SplitNames split_every_nth(const sfm::Scene& scene, std::size_t n);

// A split given by a list of test names; every other image is train (both lists in name
// order). A line is "name" or "name 0 focal" (Bundler's and Dubrovnik 6K's list format: the
// name is the line without a trailing "<integer> <number>" pair); blank lines are skipped.
// FormatError naming the file and line for a name not in the scene or listed twice.
SplitNames split_from_test_list(const sfm::Scene& scene, const std::filesystem::path& test_list);

// The mean of the centres of the given images. std::invalid_argument when empty or when an
// id is not in the scene.
Eigen::Vector3d mean_centre(const sfm::Scene& scene, const std::vector<sfm::image_t>& ids);

struct WriteDatasetOptions {
  // Replace metadata.json, the lists and the model when DIR already holds a dataset.
  bool overwrite = false;
};

// Writes DIR (created if missing) from `scene` and the split. Fills metadata.counts and
// metadata.frame_offset (mean centre of the train images) and returns the metadata written.
// Throws std::invalid_argument for a name not in the scene, a name listed twice or in both
// splits, a name holding a line break or '\r' at its end, an empty train split, or two
// images of the same name; std::runtime_error when DIR holds a dataset and !overwrite, or a
// file cannot be written.
DatasetMetadata write_dataset(const std::filesystem::path& dir, const sfm::Scene& scene,
                              const std::vector<std::string>& train,
                              const std::vector<std::string>& test, DatasetMetadata metadata,
                              const WriteDatasetOptions& options = {});

// What identifies a dataset's content, whatever folder it is in: a 16-hex-digit hash of its
// train and test image names in split order with their labels (centre and q, %.17g) and of
// its frame offset. Runs and evaluation directories record it, so a network is never silently
// evaluated, fine-tuned or resumed on other data.
std::string dataset_fingerprint(const Dataset& dataset);

// The name of the dataset at `dir` for tables and reports: its folder's name, with trailing
// separators and "." components ignored ("data/kings/" and "data/kings/." are both "kings").
std::string dataset_name(const std::filesystem::path& dir);

// Reads DIR. Throws FormatError naming the file (and the line for list files and, where
// it can be located, for metadata.json): a missing file, JSON syntax, a missing key or a
// wrong type, an unsupported version, counts that disagree with the model and lists, an
// unknown image name, a name listed twice, an image in both splits, an empty name line.
// Blank lines in the lists are skipped; a line is otherwise the name exactly (a final '\r'
// removed).
Dataset read_dataset(const std::filesystem::path& dir);

// How a length of a dataset with these units is printed: "m" for "metres", "units" otherwise
// (an SfM model's own, arbitrary scale).
std::string length_unit(const std::string& units);

// The metadata alone (DIR/metadata.json), as read_dataset checks it (without the counts).
DatasetMetadata read_dataset_metadata(const std::filesystem::path& metadata_json);

}  // namespace geomloss::datasets
