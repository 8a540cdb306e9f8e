#include "geomloss/experiments/run_evaluation.h"

#include <optional>

#include <fmt/format.h>

#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/prediction.h"

namespace geomloss::experiments {

namespace tr = geomloss::trainers;

MethodLabel method_of(const tr::TrainSettings& s) {
  switch (s.loss) {
    case tr::LossKind::kBeta: return {"beta", fmt::format("beta = {:g}", s.beta)};
    case tr::LossKind::kSigma: return {"sigma", "learned sigma weighting"};
    case tr::LossKind::kWeightedReprojection:
      return {"weighted-reprojection", "learned weighting of reprojection, position and rotation"};
    case tr::LossKind::kReprojection: break;
  }
  if (s.two_step) return {"sigma+reprojection", "sigma, then reprojection"};
  if (s.init.empty()) return {"reprojection", "reprojection from scratch"};
  bool from_sigma = true;  // an init run that moved since: the settings still say it was a fine-tune
  try {
    from_sigma = tr::TrainSettings::from_json(nlohmann::json::parse(tr::checkpoint_settings(tr::resolve_checkpoint(s.init))))
                     .loss == tr::LossKind::kSigma;
  } catch (const std::exception&) {
  }
  if (from_sigma) return {"sigma+reprojection", "sigma, then reprojection"};
  return {"reprojection", "reprojection, fine-tuned from " + s.init};
}

RunEvaluation evaluate_run(const std::filesystem::path& run_or_checkpoint, const datasets::Dataset& dataset,
                           const std::string& scene, const RunEvaluationOptions& options) {
  tr::LoadedRun run = tr::load_run(run_or_checkpoint, options.device);
  const std::string fingerprint = datasets::dataset_fingerprint(dataset);
  const std::string& trained_on = run.settings.dataset_fingerprint;
  if (!trained_on.empty() && trained_on != fingerprint && !options.allow_other_dataset) {
    throw std::runtime_error("the run " + run_or_checkpoint.string() + " was trained on " + run.settings.data.string() +
                             " (dataset fingerprint " + trained_on + "), not on " + dataset.dir.string() +
                             " (fingerprint " + fingerprint +
                             "): other images, labels or split. Pass --allow-other-dataset to evaluate it anyway");
  }
  RunEvaluation out;
  const std::optional<tr::RunStatus> status = tr::read_run_status(run_or_checkpoint);
  out.run_status = status ? tr::status_name(*status) : "unknown";
  const bool converged = !status || (*status != tr::RunStatus::kNotConverged && *status != tr::RunStatus::kDiverged);

  tr::PredictOptions po;
  po.split = options.split;
  po.batch = options.batch;
  po.progress = options.progress;
  for (const tr::Prediction& p : tr::predict(run, dataset, po)) {
    evaluation::Prediction e;
    e.image = p.name;
    e.centre = p.centre + dataset.metadata.frame_offset;  // back to the model's frame
    e.q = p.q;
    e.inference_ms = p.inference_ms;
    out.total_ms += p.inference_ms;
    out.predictions.push_back(std::move(e));
  }
  out.images_per_s = out.total_ms > 0 ? 1000.0 * out.predictions.size() / out.total_ms : 0.0;

  const MethodLabel m = method_of(run.settings);
  nlohmann::json settings = run.settings.to_json();
  // Absolute, so `geomloss tables` finds them from wherever it runs.
  settings["run_dir"] = std::filesystem::absolute(run_or_checkpoint).string();
  settings["dataset_dir"] = std::filesystem::absolute(dataset.dir).string();
  settings["checkpoint"] = run.checkpoint.string();
  settings["run_status"] = out.run_status;
  settings["eval_batch"] = options.batch;
  settings["eval_device"] = options.device;
  out.info = {m.method, m.label, scene, options.split, converged, std::move(settings), fingerprint, ""};  // units: write_eval_dir's
  return out;
}

}  // namespace geomloss::experiments
