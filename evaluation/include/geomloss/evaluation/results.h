// Pose errors, their summary, and the evaluation directory that `geomloss eval` and
// `geomloss localize` write and `geomloss tables` reads (docs/evaluation.md):
//
//   EVAL_DIR/per_image.csv          one row per test image (header below)
//   EVAL_DIR/summary.json           counts, medians, means, accuracies, + the caller's info
//   EVAL_DIR/predicted_images.txt   COLMAP images.txt of the predicted poses (no 2-D points)
//
// Conventions: centres in the ORIGINAL frame of the dataset (not centred); quaternions
// Hamilton (w, x, y, z) rotating world into camera. A failed image (no pose) has errors +inf,
// which count in medians, means (=> inf) and accuracies (never within a threshold). Beside the
// pose errors, each image's reprojection error (reprojection_error.h) and its errors in the
// label camera's axes (error_directions.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "geomloss/datasets/dataset.h"
#include "geomloss/evaluation/reprojection_error.h"

namespace geomloss::evaluation {

// 2: per_image.csv has the reprojection and error-direction columns and summary.json their
// summary. Directories of version 1 (without them) are still read: their reprojection errors
// are not available.
inline constexpr int kEvalDirVersion = 2;

// A method's answer for one image of a dataset split: the pose in the dataset's ORIGINAL
// frame, or none (a failed query). write_eval_dir looks the image's label up in the dataset.
struct Prediction {
  std::string image;                 // image name as in the dataset
  bool localized = true;             // false: no pose
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z, world-to-camera
  double inference_ms = 0;           // time for this image
  // Extra named timing columns of per_image.csv (see PoseResult::extra_columns).
  std::vector<std::pair<std::string, double>> extra_columns;
};

// What summary.json records about the method beside the numbers.
struct EvalInfo {
  std::string method;        // one of known_methods()
  std::string method_label;  // e.g. "beta = 500"
  std::string scene;         // dataset name for the tables
  std::string split = "test";
  bool converged = true;     // false for a training run recorded as not converged
  nlohmann::json settings = nlohmann::json::object();  // the method's settings
  // datasets::dataset_fingerprint of the data it was evaluated on (and, for a network, trained
  // on); empty in directories written before fingerprints existed.
  std::string dataset_fingerprint;
  // The dataset's units ("metres" or "unknown": an SfM model's own scale); empty in directories
  // written before units were recorded.
  std::string units;

  // How its lengths print: "units" for a dataset of unknown units, else "m" (also when not recorded,
  // as before).
  std::string length_unit() const { return units.empty() ? "m" : datasets::length_unit(units); }

  nlohmann::json to_json() const;
  // The info keys of a summary.json; FormatError naming `path` and the key when one is
  // missing, of the wrong type, or names an unknown method.
  static EvalInfo from_json(const nlohmann::json& summary, const std::string& path);
};

// A prediction beside its label: one row of per_image.csv.
struct PoseResult {
  std::string image;                 // image name as in the dataset
  bool localized = true;             // false: no pose (a failed baseline query); errors are +inf
  Eigen::Vector3d predicted_centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d label_centre = Eigen::Vector3d::Zero();  // ORIGINAL frame of the dataset
  Eigen::Vector4d predicted_q = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector4d label_q = Eigen::Vector4d(1, 0, 0, 0);    // w, x, y, z, world-to-camera
  double inference_ms = 0;           // time for this image
  // Over the image's observed points (not available: the image observes none, or the directory
  // predates the metric).
  ReprojectionError reprojection;
  // Extra named timing columns appended to the CSV in this order, e.g. the localizer's
  // {"features_ms", x}, {"matching_ms", x}, {"ransac_ms", x}, {"refinement_ms", x},
  // {"total_ms", x}. Every result of one directory must name the same columns in the same
  // order.
  std::vector<std::pair<std::string, double>> extra_columns;
};

// position_m, rotation_deg; within means both errors below them (strict "<", as the paper).
using Threshold = datasets::AccuracyThreshold;
// Five pairs from fine to coarse: (0.25, 2) (0.5, 5) (2, 5) (5, 10) (10, 10).
std::vector<Threshold> default_thresholds();

// What a command prints below the numbers of a dataset without a scale.
inline constexpr const char* kUnitsNote =
    "  (the dataset has no scale: positions, errors and thresholds are in the model's own units; import it with "
    "--scale S or --scale-from IMAGE_A IMAGE_B METRES for metres)";

struct EvalSummary {
  std::size_t count = 0, failed = 0;
  double median_position_m = 0, mean_position_m = 0;
  double median_rotation_deg = 0, mean_rotation_deg = 0;
  // Fraction in [0, 1] of ALL images (failed included) with position error < position_m
  // and rotation error < rotation_deg (strict, as the paper's "<2m, 5°").
  std::vector<std::pair<Threshold, double>> accuracy;
  double images_per_s = 0;
  // The reprojection error over the images that observe points (reprojection_error.h): the
  // median over those images of each one's median, the mean of each one's mean (+inf when one
  // failed), and the fraction of all their points in view. NaN when no image observes a point.
  std::size_t reprojection_images = 0;  // images with observed points
  std::size_t reprojection_failed = 0;  // of those, failed (no pose, or no point in view)
  double median_reprojection_px = std::numeric_limits<double>::quiet_NaN();
  double mean_reprojection_px = std::numeric_limits<double>::quiet_NaN();
  double points_in_view = std::numeric_limits<double>::quiet_NaN();
  // Over the localized images (error_directions.h); NaN where undefined.
  double correlation_right_yaw = std::numeric_limits<double>::quiet_NaN();
  double correlation_down_pitch = std::numeric_limits<double>::quiet_NaN();
};

// Euclidean distance of the centres; +inf when !localized.
double position_error_m(const PoseResult& result);
// Geodesic angle 2 atan2(|vec(q1* q2)|, |w(q1* q2)|) in degrees (q and -q are equal,
// neither needs to be unit); +inf when !localized.
double rotation_error_deg(const PoseResult& result);

// The median of the values (mean of the two middle ones for an even count; +inf values sort
// last). std::invalid_argument when empty or a value is NaN.
double median(std::vector<double> values);

// Summary of the results; images_per_s is left 0 (the caller knows the timing). Throws
// std::invalid_argument for no results or a localized result with a non-finite pose.
EvalSummary summarize(const std::vector<PoseResult>& results,
                      const std::vector<Threshold>& thresholds = default_thresholds());

// The summary's keys as summary.json holds them ("count", ..., "accuracy", "images_per_s";
// +inf as the string "inf"), and back. summary_from_json throws sfm::FormatError naming
// `path` and the key for a missing key or a value of the wrong type.
nlohmann::json summary_to_json(const EvalSummary& summary);
EvalSummary summary_from_json(const nlohmann::json& summary, const std::string& path);

// A number of summary.json: a JSON number, or the string "inf" (+inf). FormatError naming
// `path` and `key` when missing or neither.
double json_number_or_inf(const nlohmann::json& object, const std::string& key,
                          const std::string& path);

// The methods summary.json's "method" may name.
const std::vector<std::string>& known_methods();

// The methods that are trained networks, in the paper's order (beta, sigma, reprojection,
// sigma+reprojection), then weighted-reprojection (beyond the paper): their evaluations have runs
// with training curves, and they are the rows of the loss-functions tables; the reference
// predictors are not.
const std::vector<std::string>& trained_methods();
bool is_trained_method(const std::string& method);

// The predictions beside the dataset's labels (in its original frame), in the same order,
// with each image's reprojection error over all the points it observes.
// std::invalid_argument for an image not in the dataset or listed twice.
std::vector<PoseResult> results_against_labels(const datasets::Dataset& dataset,
                                               const std::vector<Prediction>& predictions);

// The files write_eval_dir writes (util::prepare_output_dir refuses a folder holding one).
inline const std::vector<std::string> kEvalDirFiles = {"summary.json", "per_image.csv", "predicted_images.txt"};

// Writes EVAL_DIR/per_image.csv, EVAL_DIR/summary.json and EVAL_DIR/predicted_images.txt
// (created if missing; existing files replaced) for predictions on a split of `dataset`; the
// labels come from the dataset. summary.json holds the summary, images_per_s and the info,
// whose dataset_fingerprint is the dataset's (computed here when the info has none; an info
// naming another one is an error).
// Images in predicted_images.txt keep the dataset's image and camera ids; failed images are
// left out of it (they have no pose). Throws std::invalid_argument for an unknown method, an
// image not in the dataset or listed twice, a localized prediction with a non-finite or zero
// quaternion, or mismatched extra columns; std::runtime_error when a file cannot be written.
// Returns the results it wrote (results_against_labels), so a caller that prints a summary does
// not compute the reprojection errors again.
std::vector<PoseResult> write_eval_dir(const std::filesystem::path& eval_dir, const datasets::Dataset& dataset,
                    const std::vector<Prediction>& predictions, const EvalInfo& info,
                    double images_per_s);

// summary.json (+ per_image.csv) read back. Throws sfm::FormatError naming the file and the
// line (CSV) or byte offset (JSON syntax) on bad input: a missing file, a wrong header, a row
// with the wrong number of fields, a number that does not parse, a partly empty prediction,
// errors that disagree with the poses, or counts that disagree with summary.json.
struct EvalRecord {
  nlohmann::json summary;  // the whole file
  EvalInfo info;           // its info keys
  std::vector<PoseResult> results;
};
EvalRecord read_eval_dir(const std::filesystem::path& eval_dir);

// The exact per_image.csv header before any extra columns (version 2; version 1 had the
// first 18, up to inference_ms).
const std::vector<std::string>& per_image_columns();

}  // namespace geomloss::evaluation
