// `geomloss eval`: runs a trained PoseNet on a split and writes the evaluation directory
// (evaluation/results.h) that `geomloss tables` reads.
#include <fstream>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <torch/utils.h>

#include "commands.h"
#include "torch_commands.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/prediction.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace tr = geomloss::trainers;
namespace ev = geomloss::evaluation;

struct EvalOptions {
  std::string data, run, out, split = "test", device = "cpu", scene;
  int batch = 1;
  int threads = 0;
  bool quiet = false;
  bool mean_pose = false;
};

// The constant predictor a regressor must beat: the mean training centre and the
// normalised mean of the training quaternions (signs aligned to the first one's hemisphere).
void run_mean_pose(const EvalOptions& o, const sfm::Dataset& dataset, const std::string& scene) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (sfm::image_t id : dataset.train) {
    const auto& q = dataset.scene.images.at(id).q;
    Eigen::Vector4d v(q[0], q[1], q[2], q[3]);
    v.normalize();
    if (sum.dot(v) < 0) v = -v;
    sum += v;
  }
  const Eigen::Vector4d mean_q = sum.normalized();
  const Eigen::Vector3d mean_centre = sfm::mean_centre(dataset.scene, dataset.train);
  const auto& ids = o.split == "train" ? dataset.train : dataset.test;
  std::vector<ev::PoseResult> results;
  for (sfm::image_t id : ids) {
    const sfm::Image& image = dataset.scene.images.at(id);
    ev::PoseResult r;
    r.image = image.name;
    r.predicted_centre = mean_centre;
    r.predicted_q = mean_q;
    r.label_centre = image.centre();
    r.label_q = Eigen::Vector4d(image.q[0], image.q[1], image.q[2], image.q[3]);
    results.push_back(std::move(r));
  }
  const nlohmann::json info = {{"method", "mean-pose"}, {"method_label", "mean training pose"}, {"scene", scene},
                               {"split", o.split}, {"converged", true},
                               {"settings", {{"dataset_dir", std::filesystem::absolute(o.data).string()}, {"predictor", "mean training pose"}}}};
  ev::write_eval_dir(o.out, dataset, results, info, 0.0);
  const ev::EvalSummary s = ev::summarize(results);
  std::cout << fmt::format("eval: mean training pose, {} {} images of {}\n", s.count, o.split, scene);
  std::cout << fmt::format("  median error {:.3f} m, {:.2f} deg\n", s.median_position_m, s.median_rotation_deg);
  std::cout << "  written: " << o.out << "/{per_image.csv,summary.json,predicted_images.txt}\n";
}

// The method row a run belongs to in the paper's Table 2.
std::pair<std::string, std::string> method_of(const tr::TrainSettings& s) {
  switch (s.loss) {
    case tr::LossKind::kBeta: return {"beta", fmt::format("beta = {:g}", s.beta)};
    case tr::LossKind::kSigma: return {"sigma", "learned sigma weighting"};
    case tr::LossKind::kReprojection: break;
  }
  if (s.two_step) return {"sigma+reprojection", "sigma, then reprojection"};
  if (!s.init.empty()) {
    std::string init_loss = "unknown";
    try {
      init_loss = tr::TrainSettings::from_json(nlohmann::json::parse(
                                                   tr::checkpoint_settings(tr::resolve_checkpoint(s.init))))
                      .loss == tr::LossKind::kSigma
                      ? "sigma"
                      : "other";
    } catch (const std::exception&) {
      // The init run may have moved since; the settings still say it was a fine-tune.
    }
    if (init_loss != "other") return {"sigma+reprojection", "sigma, then reprojection"};
    return {"reprojection", "reprojection, fine-tuned from " + s.init};
  }
  return {"reprojection", "reprojection from scratch"};
}

void run_eval(const EvalOptions& o) {
  if (o.threads > 0) torch::set_num_threads(o.threads);
  const sfm::Dataset dataset = sfm::read_dataset(o.data);
  const std::string scene = o.scene.empty() ? std::filesystem::path(o.data).lexically_normal().filename().string()
                                            : o.scene;
  if (o.mean_pose) {
    run_mean_pose(o, dataset, scene);
    return;
  }
  if (o.run.empty()) throw std::invalid_argument("eval: give --run RUN_DIR (or --mean-pose)");
  tr::LoadedRun run = tr::load_run(o.run, o.device);
  // The run's own verdict (summary.json), when there is one.
  bool converged = true;
  std::string status = "unknown";
  const auto run_summary = std::filesystem::path(o.run) / "summary.json";
  if (std::filesystem::is_regular_file(run_summary)) {
    std::ifstream in(run_summary);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_discarded()) status = j.value("status", "unknown");
    converged = status != "not_converged" && status != "diverged";
  }
  std::unique_ptr<ProgressLine> bar;
  tr::PredictOptions po;
  po.split = o.split;
  po.batch = o.batch;
  po.progress = [&](std::size_t done, std::size_t total) {
    if (o.quiet) return;
    if (!bar) bar = std::make_unique<ProgressLine>("eval", "predicted", "images", "img/s", total);
    bar->update(done);
  };
  const auto predictions = tr::predict(run, dataset, po);
  if (bar) bar->finish();

  std::vector<ev::PoseResult> results;
  double total_ms = 0;
  for (const auto& p : predictions) {
    const sfm::Image& image = dataset.scene.images.at(p.image_id);
    ev::PoseResult r;
    r.image = p.name;
    r.predicted_centre = p.centre + dataset.metadata.frame_offset;  // back to the model's frame
    r.predicted_q = p.q;
    r.label_centre = image.centre();
    r.label_q = Eigen::Vector4d(image.q[0], image.q[1], image.q[2], image.q[3]);
    r.inference_ms = p.inference_ms;
    total_ms += p.inference_ms;
    results.push_back(std::move(r));
  }
  const auto [method, label] = method_of(run.settings);
  nlohmann::json settings = run.settings.to_json();
  // Absolute, so `geomloss tables` finds them from wherever it runs.
  settings["run_dir"] = std::filesystem::absolute(o.run).string();
  settings["dataset_dir"] = std::filesystem::absolute(o.data).string();
  settings["checkpoint"] = run.checkpoint.string();
  settings["run_status"] = status;
  settings["eval_batch"] = o.batch;
  settings["eval_device"] = o.device;
  const nlohmann::json info = {{"method", method}, {"method_label", label}, {"scene", scene},
                               {"split", o.split}, {"converged", converged}, {"settings", settings}};
  const double images_per_s = total_ms > 0 ? 1000.0 * results.size() / total_ms : 0.0;
  ev::write_eval_dir(o.out, dataset, results, info, images_per_s);
  const ev::EvalSummary s = ev::summarize(results);
  std::cout << fmt::format("eval: {} ({}), {} {} images of {}\n", label, converged ? status : "not converged",
                           s.count, o.split, scene);
  std::cout << fmt::format("  median error {:.3f} m, {:.2f} deg; mean {:.3f} m, {:.2f} deg\n", s.median_position_m,
                           s.median_rotation_deg, s.mean_position_m, s.mean_rotation_deg);
  for (const auto& [t, fraction] : s.accuracy) {
    std::cout << fmt::format("  within {:g} m and {:g} deg: {:.1f} %\n", t.position_m, t.rotation_deg, 100 * fraction);
  }
  std::cout << fmt::format("  {:.2f} ms per image (batch {}, {}), {:.0f} images/s\n",
                           results.empty() ? 0.0 : total_ms / results.size(), o.batch, o.device, images_per_s);
  std::cout << "  written: " << o.out << "/{per_image.csv,summary.json,predicted_images.txt}\n";
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand("eval", torch_command_description("eval"));
  cmd->add_option("--data", o->data, "Dataset directory")->required();
  cmd->add_option("--run", o->run, "Run directory (its final checkpoint) or a checkpoint file");
  cmd->add_flag("--mean-pose", o->mean_pose,
                "Evaluate the constant mean training pose instead of a run (the floor a regressor must beat)");
  cmd->add_option("--out", o->out, "Evaluation directory to write")->required();
  cmd->add_option("--split", o->split, "train or test")->check(CLI::IsMember({"train", "test"}))->capture_default_str();
  cmd->add_option("--batch", o->batch, "Images per forward pass (1: per-image latency)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--device", o->device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the network (0: LibTorch's default)")->capture_default_str();
  cmd->add_option("--scene", o->scene, "Scene name for the tables (default: the dataset folder's name)");
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace geomloss::apps
