// `geomloss eval`: runs a trained PoseNet on a split (or takes the mean training pose, or reads
// poses another program made) and writes the evaluation directory (evaluation/results.h) that
// `geomloss tables` reads.
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <torch/utils.h>

#include "commands.h"
#include "torch_commands.h"
#include "geomloss/evaluation/predictions.h"
#include "geomloss/util/output_dirs.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/experiments/reference_predictors.h"
#include "geomloss/experiments/run_evaluation.h"
#include "geomloss/trainers/reprojection_at_poses.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace ev = geomloss::evaluation;
namespace ex = geomloss::experiments;

struct EvalOptions {
  std::string data, run, out, split = "test", device = "cpu", scene;
  std::string predictions, method, label;
  bool ignore_extra = false;
  bool overwrite = false;
  std::string reprojection_loss_of;
  int batch = 1;
  int threads = 0;
  bool quiet = false;
  bool mean_pose = false;
  bool allow_other_dataset = false;
};

// The reprojection error line (docs/evaluation.md, "Reprojection error").
void print_reprojection(const ev::EvalSummary& s) {
  const std::size_t na = s.count - s.reprojection_images;
  if (s.reprojection_images == 0) {
    std::cout << "  reprojection error: n/a (no image of the split observes a scene point)\n";
    return;
  }
  std::cout << fmt::format("  reprojection error (full image, pixels): median {:.4g} px over {} images ({} failed{}), "
                           "{:.1f} % of their points in view\n",
                           s.median_reprojection_px, s.reprojection_images, s.reprojection_failed,
                           na ? fmt::format(", {} n/a without observed points", na) : std::string(),
                           100 * s.points_in_view);
}

// `unit`: datasets::length_unit of the dataset ("m", or "units" for a model without a scale).
void print_errors(const ev::EvalSummary& s, const std::string& unit) {
  std::cout << fmt::format("  median error {:.3f} {}, {:.2f} deg; mean {:.3f} {}, {:.2f} deg\n", s.median_position_m, unit,
                           s.median_rotation_deg, s.mean_position_m, unit, s.mean_rotation_deg);
  print_reprojection(s);
  for (const auto& [t, fraction] : s.accuracy) {
    std::cout << fmt::format("  within {:g} {} and {:g} deg: {:.1f} %\n", t.position_m, unit, t.rotation_deg, 100 * fraction);
  }
  if (unit != "m") std::cout << ev::kUnitsNote << "\n";
}

void run_eval(const EvalOptions& o) {
  util::prepare_output_dir(o.out, ev::kEvalDirFiles, "an evaluation", o.overwrite);  // before any work
  if (o.threads > 0) torch::set_num_threads(o.threads);
  const datasets::Dataset dataset = datasets::read_dataset(o.data);
  const std::string scene = o.scene.empty() ? datasets::dataset_name(o.data) : o.scene;
  const std::string unit = datasets::length_unit(dataset.metadata.units);
  if (o.mean_pose) {
    const auto predictions = ex::mean_pose_predictions(dataset, o.split);
    const ev::EvalSummary s =
        ev::summarize(ev::write_eval_dir(o.out, dataset, predictions, ex::mean_pose_info(dataset, scene, o.split), 0.0));
    std::cout << fmt::format("eval: mean training pose, {} {} images of {}\n", s.count, o.split, scene);
    std::cout << fmt::format("  median error {:.3f} {}, {:.2f} deg\n", s.median_position_m, unit, s.median_rotation_deg);
    print_reprojection(s);
    std::cout << "  written: " << o.out << "/{per_image.csv,summary.json,predicted_images.txt}\n";
    return;
  }
  if (!o.predictions.empty()) {
    if (o.method.empty()) throw std::invalid_argument("eval: --predictions needs --method (the table row it belongs to)");
    const ev::SplitPredictions given = ev::predictions_for_split(dataset, o.split, o.predictions, o.ignore_extra);
    const std::string label = o.label.empty() ? o.method + " (" + std::filesystem::path(o.predictions).stem().string() + ")" : o.label;
    // write_eval_dir records the dataset's fingerprint and units, as for every evaluation.
    ev::EvalInfo info;
    info.method = o.method;
    info.method_label = label;
    info.scene = scene;
    info.split = o.split;
    info.settings = {{"dataset_dir", std::filesystem::absolute(dataset.dir).string()},
                     {"predictions", std::filesystem::absolute(o.predictions).string()}};
    double total_ms = 0;
    for (const auto& p : given.predictions) total_ms += p.inference_ms;
    const double images_per_s = total_ms > 0 ? 1000.0 * given.predictions.size() / total_ms : 0.0;
    const ev::EvalSummary s = ev::summarize(ev::write_eval_dir(o.out, dataset, given.predictions, info, images_per_s));
    std::cout << fmt::format("eval: {} from {}, {} {} images of {}\n", label, o.predictions, s.count, o.split, scene);
    if (!given.ignored.empty()) {
      std::cout << fmt::format("  {} lines of {} name images outside the {} split and were left out (--ignore-extra; "
                               "first: {})\n",
                               given.ignored.size(), o.predictions, o.split, given.ignored.front());
    }
    if (!given.missing.empty()) {
      std::cout << fmt::format("  {} images of the split have no line in {} and count as failed (first: {})\n",
                               given.missing.size(), o.predictions, given.missing.front());
    }
    print_errors(s, unit);
    std::cout << "  written: " << o.out << "/{per_image.csv,summary.json,predicted_images.txt}\n";
    return;
  }
  if (o.run.empty()) throw std::invalid_argument("eval: give --run RUN_DIR (or --mean-pose, or --predictions FILE)");
  std::unique_ptr<ProgressLine> bar;
  ex::RunEvaluationOptions options;
  options.split = o.split;
  options.batch = o.batch;
  options.device = o.device;
  options.allow_other_dataset = o.allow_other_dataset;
  options.progress = [&](std::size_t done, std::size_t total) {
    if (o.quiet) return;
    if (!bar) bar = std::make_unique<ProgressLine>("eval", "predicted", "images", "img/s", total);
    bar->update(done);
  };
  ex::RunEvaluation r = ex::evaluate_run(o.run, dataset, scene, options);
  if (!o.label.empty()) r.info.method_label = o.label;
  if (bar) bar->finish();
  std::string loss_line;
  if (!o.reprojection_loss_of.empty()) {
    // The training loss as that run feeds it, at these predictions (on centre crops).
    const trainers::TrainSettings fed = trainers::read_run_settings(o.reprojection_loss_of);
    std::vector<trainers::Prediction> poses;
    for (const ev::Prediction& p : r.predictions) {
      trainers::Prediction t;
      t.name = p.image;
      t.centre = p.centre - dataset.metadata.frame_offset;  // the label frame the trainer uses
      t.q = p.q;
      poses.push_back(std::move(t));
    }
    const trainers::ReprojectionAtPoses at = trainers::reprojection_loss_at_poses(fed, dataset, o.split, poses);
    r.info.settings["reprojection_loss_of"] = {{"run", std::filesystem::absolute(o.reprojection_loss_of).string()},
                                               {"loss", at.loss},
                                               {"points_used", at.points_used},
                                               {"images", at.images}};
    loss_line = fmt::format("  reprojection loss as {} feeds it (centre crops, {} norm): {:.6g}, {:.1f} % of the "
                            "points used, over {} images\n",
                            o.reprojection_loss_of, fed.norm, at.loss, 100 * at.points_used, at.images);
  }
  const ev::EvalSummary s = ev::summarize(ev::write_eval_dir(o.out, dataset, r.predictions, r.info, r.images_per_s));
  std::cout << fmt::format("eval: {} ({}), {} {} images of {}\n", r.info.method_label,
                           r.info.converged ? r.run_status : "not converged", s.count, o.split, scene);
  print_errors(s, unit);
  std::cout << loss_line;
  const std::size_t n = r.predictions.size();
  std::cout << fmt::format("  {:.2f} ms per image (batch {}, {}), {:.0f} images/s\n", n == 0 ? 0.0 : r.total_ms / n,
                           o.batch, o.device, r.images_per_s);
  std::cout << "  written: " << o.out << "/{per_image.csv,summary.json,predicted_images.txt}\n";
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", torch_command_description("eval"));
  cmd->add_option("--data", o->data, "Dataset directory")->required();
  CLI::Option* run = cmd->add_option("--run", o->run, "Run directory (its final checkpoint) or a checkpoint file");
  CLI::Option* mean_pose = cmd->add_flag("--mean-pose", o->mean_pose,
                "Evaluate the constant mean training pose instead of a run (the floor a regressor must beat)");
  CLI::Option* predictions = cmd->add_option("--predictions", o->predictions,
                  "Evaluate the poses in this file instead of a run: CSV image,x,y,z,qw,qx,qy,qz in the dataset's "
                  "frame, or a COLMAP images.txt (docs/evaluation.md); split images it lacks count as failed")
      ->check(CLI::ExistingFile)
      ->excludes(run)
      ->excludes(mean_pose);
  mean_pose->excludes(run);  // the mean pose is not the run's: one or the other
  cmd->add_flag("--ignore-extra", o->ignore_extra,
                "With --predictions: leave out lines naming images outside the split (a file for a whole photo "
                "folder), reporting how many; refused otherwise")
      ->needs(predictions);
  cmd->add_option("--method", o->method, "With --predictions: the table row the poses belong to")
      ->check(CLI::IsMember(ev::known_methods()))
      ->needs(predictions);
  cmd->add_option("--label", o->label,
                  "Row label for the tables (default: from the run's loss, e.g. 'beta = 500'; with --predictions: "
                  "METHOD (FILE's stem))");
  cmd->add_option("--out", o->out, "Evaluation directory to write")->required();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an evaluation already in --out (refused otherwise)");
  cmd->add_option("--split", o->split, "train or test")->check(CLI::IsMember({"train", "test"}))->capture_default_str();
  cmd->add_option("--batch", o->batch, "Images per forward pass (1: per-image latency)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--device", o->device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the network (0: LibTorch's default)")->capture_default_str();
  cmd->add_option("--scene", o->scene, "Scene name for the tables (default: the dataset folder's name)");
  cmd->add_flag("--allow-other-dataset", o->allow_other_dataset,
                "Evaluate a run trained on a dataset with another fingerprint (other images, labels or split); "
                "refused otherwise");
  cmd->add_option("--reprojection-loss-of", o->reprojection_loss_of,
                  "With --run: also the reprojection training loss exactly as this run directory's settings feed "
                  "it (crop, points, clipping, mean, norm), at the evaluated predictions on centre crops, in "
                  "summary.json's settings (docs/training.md)")
      ->check(CLI::ExistingDirectory)
      ->needs(run);
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace geomloss::apps
