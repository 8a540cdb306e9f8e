#include "geomloss/experiments/reference_predictors.h"

#include "geomloss/datasets/splits.h"
#include "geomloss/localizer/features.h"

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include <Eigen/Core>
#include <fmt/format.h>

#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/lowe_keys.h"

namespace geomloss::experiments {

namespace gl = geomloss::localizer;

std::vector<evaluation::Prediction> mean_pose_predictions(const datasets::Dataset& dataset,
                                                          const std::string& split) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (sfm::image_t id : dataset.train) {
    const auto& q = dataset.scene.images.at(id).q;
    Eigen::Vector4d v(q[0], q[1], q[2], q[3]);
    v.normalize();
    if (sum.dot(v) < 0) v = -v;
    sum += v;
  }
  const Eigen::Vector4d mean_q = sum.normalized();
  const Eigen::Vector3d mean_centre = datasets::mean_centre(dataset.scene, dataset.train);
  std::vector<evaluation::Prediction> out;
  for (sfm::image_t id : datasets::split_ids(dataset, split)) {
    evaluation::Prediction p;
    p.image = dataset.scene.images.at(id).name;
    p.centre = mean_centre;
    p.q = mean_q;
    out.push_back(std::move(p));
  }
  return out;
}

evaluation::EvalInfo mean_pose_info(const datasets::Dataset& dataset, const std::string& scene,
                                    const std::string& split) {
  return {"mean-pose", "mean training pose", scene, split, true,
          {{"dataset_dir", std::filesystem::absolute(dataset.dir).string()}, {"predictor", "mean training pose"}},
          datasets::dataset_fingerprint(dataset), dataset.metadata.units};
}

RetrievalRun run_retrieval(const datasets::Dataset& dataset, const std::string& split,
                           const localizer::RetrievalOptions& options) {
  // Before the index is built: an empty split is an error, not a minute of work first.
  const std::vector<sfm::image_t>& queries = datasets::split_ids(dataset, split);
  datasets::require_split_photos(dataset, "train");
  datasets::require_split_photos(dataset, split);
  const std::filesystem::path images = dataset.images_path();
  auto gray = [&](sfm::image_t id) {
    const sfm::Image& image = dataset.scene.images.at(id);
    return gl::load_gray(images / image.name, dataset.scene.cameras.at(image.camera_id));
  };
  gl::RetrievalIndex index(options);
  for (sfm::image_t id : dataset.train) index.add(gray(id));
  RetrievalRun run;
  for (sfm::image_t id : queries) {
    const auto start = std::chrono::steady_clock::now();
    const gl::RetrievalMatch match = index.nearest(gray(id));
    const sfm::Image& nearest = dataset.scene.images.at(dataset.train[match.index]);
    evaluation::Prediction p;
    p.image = dataset.scene.images.at(id).name;
    p.centre = nearest.centre();
    p.q = Eigen::Vector4d(nearest.q[0], nearest.q[1], nearest.q[2], nearest.q[3]);
    p.inference_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    run.predictions.push_back(std::move(p));
  }
  run.settings = {{"descriptor", "tiny image"},
                  {"descriptor_width", options.width},
                  {"descriptor_height", options.height},
                  {"similarity", "cosine"},
                  {"database_images", dataset.train.size()},
                  {"dataset_dir", std::filesystem::absolute(dataset.dir).string()}};
  return run;
}

evaluation::EvalInfo retrieval_info(const datasets::Dataset& dataset, const std::string& scene,
                                    const std::string& split, const nlohmann::json& settings) {
  return {"retrieval", "image retrieval (nearest training image)", scene, split, true, settings,
          datasets::dataset_fingerprint(dataset), dataset.metadata.units};
}

MapSource parse_map_source(const std::string& name) {
  for (MapSource s :
       {MapSource::kAuto, MapSource::kDatabase, MapSource::kKeypoints, MapSource::kTriangulate, MapSource::kKeys}) {
    if (map_source_name(s) == name) return s;
  }
  throw std::invalid_argument("unknown map source '" + name +
                              "' (expected auto, database, keypoints, triangulate or keys)");
}

std::string map_source_name(MapSource source) {
  switch (source) {
    case MapSource::kAuto: return "auto";
    case MapSource::kDatabase: return "database";
    case MapSource::kKeypoints: return "keypoints";
    case MapSource::kTriangulate: return "triangulate";
    case MapSource::kKeys: return "keys";
  }
  return "auto";
}

MapSource resolve_map_source(const BaselineOptions& options, const datasets::Dataset& dataset,
                             const std::string& split) {
  if (options.map != MapSource::kAuto) return options.map;
  if (!options.database.empty()) return MapSource::kDatabase;
  if (!dataset.keys_path().empty()) {
    const std::filesystem::path images = dataset.images_path();
    for (const std::vector<sfm::image_t>* ids : {&dataset.train, &datasets::split_ids(dataset, split)}) {
      for (sfm::image_t id : *ids) {
        if (!std::filesystem::is_regular_file(images / dataset.scene.images.at(id).name)) return MapSource::kKeys;
      }
    }
  }
  return dataset.metadata.source_format == datasets::SourceFormat::kSynthetic ? MapSource::kTriangulate
                                                                              : MapSource::kKeypoints;
}

namespace {

gl::Map build_map(const BaselineOptions& o, const datasets::Dataset& dataset, MapSource source) {
  const std::filesystem::path images = dataset.images_path();
  const gl::ImagePathFn path = [images](const sfm::Image& im) { return images / im.name; };
  switch (source) {
    case MapSource::kDatabase:
      if (o.database.empty()) throw std::invalid_argument("--map database needs --database PATH");
      return gl::map_from_database(dataset.scene, dataset.train, o.database);
    case MapSource::kKeys:
      if (dataset.keys_path().empty()) {
        throw std::invalid_argument(dataset.dir.string() + ": --map keys needs a dataset with key files (metadata "
                                    "keys_dir; geomloss import --format dubrovnik records them)");
      }
      return gl::map_from_key_files(dataset.scene, dataset.train, dataset.keys_path());
    case MapSource::kKeypoints: {
      gl::KeypointMapOptions k;
      k.sift = o.localizer.sift;
      return gl::map_from_keypoints(dataset.scene, dataset.train, path, k);
    }
    default: {
      gl::TriangulationOptions t;
      t.sift = o.localizer.sift;
      t.threads = o.threads;
      return gl::map_by_triangulation(dataset.scene, dataset.train, path, t);
    }
  }
}

}  // namespace

BaselineRun run_baseline(const datasets::Dataset& dataset, const std::string& split,
                         const BaselineOptions& o, const BaselineHooks& hooks) {
  const std::vector<sfm::image_t>& ids = datasets::split_ids(dataset, split);
  const MapSource source = resolve_map_source(o, dataset, split);
  // Key files stand in for the photos; a map from keypoints or triangulated matches reads the
  // training photos, every other map the queries'.
  if (source != MapSource::kKeys) datasets::require_split_photos(dataset, split);
  if (source == MapSource::kKeypoints || source == MapSource::kTriangulate) datasets::require_split_photos(dataset, "train");
  const std::string source_name = map_source_name(source);
  auto note = [&](const std::string& m) {
    if (hooks.message) hooks.message(m);
  };

  const auto t_map = std::chrono::steady_clock::now();
  note(fmt::format("building the map ({}) from {} training images", source_name, dataset.train.size()));
  gl::Map map = build_map(o, dataset, source);
  const std::size_t map_points = map.points.size(), map_descriptors = map.descriptor_point.size();
  nlohmann::json map_counts = nlohmann::json::object();
  for (const auto& [key, value] : map.counts) map_counts[key] = value;
  if (map_points == 0) {
    throw std::runtime_error(dataset.dir.string() + ": the map has no points (map source " + source_name + ")");
  }
  const gl::IndexedMap index = gl::index_map(std::move(map));
  BaselineRun run;
  run.map_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_map).count();
  note(fmt::format("map of {} points, {} descriptors, {} words in {:.1f} s", map_points, map_descriptors,
                   index.vocabulary.size(), run.map_seconds));

  const gl::Localizer localizer(index, o.localizer);
  for (sfm::image_t id : ids) {
    const sfm::Image& image = dataset.scene.images.at(id);
    const sfm::Camera& camera = dataset.scene.cameras.at(image.camera_id);
    gl::Localization r;
    if (source == MapSource::kKeys) {
      const std::optional<std::filesystem::path> keys = sfm::find_lowe_key_file(dataset.keys_path(), image.name);
      if (!keys) {
        throw sfm::FormatError((dataset.keys_path() / image.name).replace_extension(".key.gz").string(),
                               "no such key file (or .key) for query image '" + image.name + "'");
      }
      const sfm::PinholeIntrinsics K = sfm::pinhole_intrinsics(camera);
      if (K.cx == 0 && K.cy == 0) {
        throw std::runtime_error(image.name + ": the camera's principal point is unknown (0, 0): import with the key "
                                 "files present (they give it) or with --images");
      }
      r = localizer.localize_key_file(*keys, camera);
    } else {
      r = localizer.localize_file(dataset.images_path() / image.name, camera);
    }
    evaluation::Prediction p;
    p.image = image.name;
    p.localized = r.localized;
    if (r.localized) {
      p.centre = r.centre;
      p.q = Eigen::Vector4d(r.q[0], r.q[1], r.q[2], r.q[3]);
    } else {
      ++run.failed;
      if (hooks.failed) hooks.failed(image.name, r.failure);
    }
    p.inference_ms = r.times.total_ms;
    p.extra_columns = {{"features_ms", r.times.features_ms},
                       {"matching_ms", r.times.matching_ms},
                       {"ransac_ms", r.times.ransac_ms},
                       {"refinement_ms", r.times.refinement_ms},
                       {"total_ms", r.times.total_ms}};
    run.total_ms += r.times.total_ms;
    run.predictions.push_back(std::move(p));
    if (hooks.progress) hooks.progress(run.predictions.size(), ids.size());
  }

  const gl::LocalizerOptions& lo = o.localizer;
  run.settings = {
      {"map", source_name},
      {"database", o.database.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.database)},
      {"query_features", source == MapSource::kKeys ? "key files (every key)" : "SIFT on the photos"},
      {"keys_dir", source == MapSource::kKeys ? nlohmann::json(dataset.keys_path().string()) : nlohmann::json(nullptr)},
      {"map_points", map_points},
      {"map_descriptors", map_descriptors},
      {"map_counts", map_counts},
      {"map_seconds", run.map_seconds},
      {"vocabulary_words", index.vocabulary.size()},
      {"max_features", lo.sift.max_features},
      {"max_correspondences", lo.matching.max_correspondences},
      {"ratio", lo.matching.ratio},
      {"active_ratio", lo.matching.active_ratio},
      {"active_neighbours", lo.matching.active_neighbours},
      {"guided_matching", lo.guided.enabled},
      {"ransac_threshold_px", lo.ransac.threshold_px},
      {"ransac_confidence", lo.ransac.confidence},
      {"minimal_solver", lo.ransac.ap3p ? "AP3P" : "P3P"},
      {"min_inliers", lo.min_inliers},
      {"robust_loss", lo.robust_loss},
      {"loss_scale_px", lo.loss_scale_px},
      {"dataset_dir", std::filesystem::absolute(dataset.dir).string()}};
  return run;
}

evaluation::EvalInfo baseline_info(const datasets::Dataset& dataset, const std::string& scene,
                                   const std::string& split, const nlohmann::json& settings) {
  return {"baseline", "Active Search-style (SIFT + P3P)", scene, split, true, settings,
          datasets::dataset_fingerprint(dataset), dataset.metadata.units};
}

}  // namespace geomloss::experiments
