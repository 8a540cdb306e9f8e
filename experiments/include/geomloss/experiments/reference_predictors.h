// The predictors PoseNet is compared with, answering on a dataset split like any method and
// written as evaluation directories (docs/evaluation.md): the constant mean training pose and
// the structure-based baseline (localizer/).
#pragma once

#include <string>
#include <vector>

#include "geomloss/datasets/dataset.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/localizer/localizer.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/localizer/retrieval.h"

namespace geomloss::experiments {


// The constant predictor a regressor must beat: for every image, the mean training centre and
// the normalised mean of the training quaternions (signs aligned to the running sum's
// hemisphere).
std::vector<evaluation::Prediction> mean_pose_predictions(const datasets::Dataset& dataset,
                                                          const std::string& split);
evaluation::EvalInfo mean_pose_info(const datasets::Dataset& dataset, const std::string& scene,
                                    const std::string& split);

// Image retrieval (localizer/retrieval.h): each image of the split takes the pose of its most
// similar training image (photos read as stored, at their cameras' sizes).
struct RetrievalRun {
  std::vector<evaluation::Prediction> predictions;
  nlohmann::json settings;
};
RetrievalRun run_retrieval(const datasets::Dataset& dataset, const std::string& split,
                           const localizer::RetrievalOptions& options = {});
evaluation::EvalInfo retrieval_info(const datasets::Dataset& dataset, const std::string& scene,
                                    const std::string& split, const nlohmann::json& settings);

// Where the baseline's map descriptors come from (localizer/map_builders.h). kKeys takes the
// queries' features from key files too (as Active Search is evaluated on Dubrovnik 6K).
enum class MapSource { kAuto, kDatabase, kKeypoints, kTriangulate, kKeys };
MapSource parse_map_source(const std::string& name);  // auto, database, keypoints, triangulate, keys
std::string map_source_name(MapSource source);

struct BaselineOptions {
  MapSource map = MapSource::kAuto;
  std::string database;                 // COLMAP database.db for MapSource::kDatabase
  localizer::LocalizerOptions localizer;
  int threads = 0;                      // the map's SIFT (<= 0: all cores)
};

// kAuto resolved for a dataset: COLMAP's descriptors when a database is given; the key files
// when the dataset has them (metadata keys_dir) and a photo of the training or the localised
// images is missing; triangulated points for synthetic datasets (their points are surface
// samples, not image features); otherwise the SfM observations, which are feature positions,
// take the SIFT found there.
MapSource resolve_map_source(const BaselineOptions& options, const datasets::Dataset& dataset,
                             const std::string& split = "test");

// Hooks for progress and notes while the baseline runs (all optional).
struct BaselineHooks {
  std::function<void(const std::string&)> message;
  std::function<void(std::size_t done, std::size_t total)> progress;
  std::function<void(const std::string& image, const std::string& why)> failed;
};

struct BaselineRun {
  std::vector<evaluation::Prediction> predictions;  // failed queries: localized = false
  nlohmann::json settings;                          // the map and the localizer's settings
  std::size_t failed = 0;
  double total_ms = 0;                              // sum of the per-query times
  double map_seconds = 0;
};

// Builds the map from the training images and localises every image of the split.
BaselineRun run_baseline(const datasets::Dataset& dataset, const std::string& split,
                         const BaselineOptions& options, const BaselineHooks& hooks = {});
evaluation::EvalInfo baseline_info(const datasets::Dataset& dataset, const std::string& scene,
                                   const std::string& split, const nlohmann::json& settings);

}  // namespace geomloss::experiments
