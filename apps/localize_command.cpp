// `geomloss localize --data DIR [--split test] --out EVAL_DIR`: the structure-based baseline
// (localizer/, docs/localizer.md) on a dataset split, written as the same evaluation
// directory `geomloss eval` writes (docs/evaluation.md), so `geomloss tables` compares both.
// Failed queries are kept as rows with infinite errors; per-stage times are extra columns.
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/experiments/reference_predictors.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/util/output_dirs.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace gl = geomloss::localizer;
namespace ex = geomloss::experiments;

struct LocalizeOptions {
  std::string data;
  std::string split = "test";
  std::string out;
  std::string scene;  // for the tables; empty: the dataset folder's name
  std::string map = "auto";
  std::string database;
  int max_correspondences = gl::MatchOptions().max_correspondences;
  double ratio = gl::MatchOptions().ratio;
  int active_neighbours = gl::MatchOptions().active_neighbours;
  bool no_guided = false;
  double threshold_px = gl::RansacOptions().threshold_px;
  int min_inliers = gl::LocalizerOptions().min_inliers;
  int max_features = gl::SiftOptions().max_features;
  int threads = 0;
  bool quiet = false;
  bool retrieval = false;
  bool overwrite = false;
};

// `--retrieval`: the pose of the most similar training image instead of the SIFT baseline.
void run_retrieval(const LocalizeOptions& o, const datasets::Dataset& dataset) {
  const ex::RetrievalRun run = ex::run_retrieval(dataset, o.split);
  double total_ms = 0;
  for (const auto& p : run.predictions) total_ms += p.inference_ms;
  const std::size_t n = run.predictions.size();
  const double images_per_s = total_ms > 0 ? 1000.0 * n / total_ms : 0.0;
  const std::string scene = o.scene.empty() ? datasets::dataset_name(o.data) : o.scene;
  const evaluation::EvalSummary s = evaluation::summarize(evaluation::write_eval_dir(
      o.out, dataset, run.predictions, ex::retrieval_info(dataset, scene, o.split, run.settings), images_per_s));
  std::cout << fmt::format("geomloss localize --retrieval: {} {} images against {} training images; wrote {}\n", n,
                           o.split, dataset.train.size(), o.out);
  std::cout << fmt::format("  median error {:.4g} {}, {:.4g} deg; {:.2f} ms per image\n", s.median_position_m,
                           datasets::length_unit(dataset.metadata.units), s.median_rotation_deg, n ? total_ms / n : 0.0);
}

void run_localize(const LocalizeOptions& o) {
  util::prepare_output_dir(o.out, evaluation::kEvalDirFiles, "an evaluation", o.overwrite);  // before the map is built
  const datasets::Dataset dataset = datasets::read_dataset(o.data);
  if (o.retrieval) {
    run_retrieval(o, dataset);
    return;
  }
  ex::BaselineOptions b;
  b.map = ex::parse_map_source(o.map);
  b.database = o.database;
  b.localizer.sift.max_features = o.max_features;
  b.localizer.matching.max_correspondences = o.max_correspondences;
  b.localizer.matching.ratio = o.ratio;
  b.localizer.matching.active_neighbours = o.active_neighbours;
  b.localizer.guided.enabled = !o.no_guided;
  b.localizer.ransac.threshold_px = o.threshold_px;
  b.localizer.min_inliers = o.min_inliers;
  b.threads = o.threads;

  std::unique_ptr<ProgressLine> progress;
  ex::BaselineHooks hooks;
  if (!o.quiet) {
    hooks.message = [](const std::string& m) { std::cerr << "localize: " << m << "\n"; };
    hooks.failed = [](const std::string& image, const std::string& why) {
      std::cerr << fmt::format("\nlocalize: {}: not localised: {}\n", image, why);
    };
    hooks.progress = [&](std::size_t done, std::size_t total) {
      if (!progress) progress = std::make_unique<ProgressLine>("localize", "localised", "images", "img/s", total);
      progress->update(done);
    };
  }
  const ex::BaselineRun run = ex::run_baseline(dataset, o.split, b, hooks);
  if (progress) progress->finish();

  const std::size_t n = run.predictions.size();
  const double images_per_s = run.total_ms > 0 ? 1000.0 * n / run.total_ms : 0.0;
  const std::string scene = o.scene.empty() ? datasets::dataset_name(o.data) : o.scene;
  const evaluation::EvalSummary s = evaluation::summarize(evaluation::write_eval_dir(
      o.out, dataset, run.predictions, ex::baseline_info(dataset, scene, o.split, run.settings), images_per_s));
  std::cout << fmt::format("geomloss localize: {} {} images, {} localised, {} failed; wrote {}\n", n, o.split,
                           n - run.failed, run.failed, o.out);
  const std::string unit = datasets::length_unit(dataset.metadata.units);
  std::cout << fmt::format("  median error {:.4g} {}, {:.4g} deg; {:.1f} ms per image ({:.2f} img/s); map {:.1f} s\n",
                           s.median_position_m, unit, s.median_rotation_deg, run.total_ms / n, images_per_s,
                           run.map_seconds);
  for (const auto& [t, fraction] : s.accuracy) {
    std::cout << fmt::format("  within {} {}, {} deg: {:.1f} %\n", t.position_m, unit, t.rotation_deg, 100 * fraction);
  }
  if (unit != "m") std::cout << evaluation::kUnitsNote << "\n";
}

}  // namespace

void add_localize_command(CLI::App& app) {
  auto o = std::make_shared<LocalizeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "localize", "Structure-based baseline (Active Search-style SIFT + P3P) on a dataset split; writes an "
                  "evaluation directory as `geomloss eval` (docs/localizer.md)");
  cmd->add_option("--data", o->data, "Dataset directory (docs/formats.md)")->required();
  cmd->add_option("--split", o->split, "Images to localise")->check(CLI::IsMember({"test", "train"}))->capture_default_str();
  cmd->add_option("--out", o->out, "Evaluation directory to write (per_image.csv, summary.json, predicted_images.txt)")
      ->required();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an evaluation already in --out (refused otherwise)");
  cmd->add_option("--map", o->map,
                  "Map descriptors: database (COLMAP database.db), keypoints (SIFT at the observations), "
                  "triangulate (SIFT matched between training images, triangulated with their poses), keys (the "
                  "dataset's Lowe key files, queries too: Dubrovnik 6K without photos), or auto")
      ->check(CLI::IsMember({"auto", "database", "keypoints", "triangulate", "keys"}))
      ->capture_default_str();
  cmd->add_option("--database", o->database, "COLMAP database.db of the dataset's model (keypoints, descriptors)");
  cmd->add_option("--max-correspondences", o->max_correspondences, "Stop the 2D-3D search at this many")
      ->capture_default_str();
  cmd->add_option("--ratio", o->ratio, "Ratio test of the 2D-3D search")->capture_default_str();
  cmd->add_option("--active-neighbours", o->active_neighbours, "Points tried 3D-to-2D per match (0: no active search)")
      ->capture_default_str();
  cmd->add_flag("--no-guided", o->no_guided, "No pose-guided matching after RANSAC");
  cmd->add_option("--threshold", o->threshold_px, "RANSAC inlier threshold (pixels)")->capture_default_str();
  cmd->add_option("--min-inliers", o->min_inliers, "Fewer final inliers: the image is reported as failed")
      ->capture_default_str();
  cmd->add_option("--max-features", o->max_features, "SIFT features per image (strongest kept)")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the map's SIFT (<= 0: all cores)")->capture_default_str();
  cmd->add_option("--scene", o->scene, "Scene name for the tables (default: the dataset folder's name)");
  CLI::Option* retrieval = cmd->add_flag("--retrieval", o->retrieval,
                                         "Image retrieval instead of the SIFT baseline: each image takes the pose of "
                                         "its most similar training image (tiny-image descriptors, cosine similarity)");
  // The baseline's own options mean nothing to retrieval: given together, refused, never ignored.
  for (const char* baseline : {"--map", "--database", "--max-correspondences", "--ratio", "--active-neighbours",
                               "--no-guided", "--threshold", "--min-inliers", "--max-features"}) {
    retrieval->excludes(cmd->get_option(baseline));
  }
  cmd->add_flag("--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o] { run_localize(*o); });
}

}  // namespace geomloss::apps
