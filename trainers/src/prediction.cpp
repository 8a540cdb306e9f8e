#include "geomloss/trainers/prediction.h"

#include <chrono>
#include <stdexcept>

#include <torch/cuda.h>
#include <torch/utils.h>

#include "geomloss/datasets/splits.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/image_preparation.h"
#include "geomloss/trainers/memory.h"

namespace geomloss::trainers {

LoadedRun load_run(const std::filesystem::path& run_or_checkpoint, const std::string& device) {
  LoadedRun run;
  run.checkpoint = resolve_checkpoint(run_or_checkpoint);
  run.settings = TrainSettings::from_json(nlohmann::json::parse(checkpoint_settings(run.checkpoint)));
  run.model = PoseNet(parse_backbone(run.settings.backbone));
  const CheckpointState st = load_checkpoint(run.checkpoint, *run.model, nullptr, false);
  run.s_x = st.s_x;
  run.s_q = st.s_q;
  if (device != "cpu" && !torch::cuda::is_available()) {
    throw std::runtime_error("--device " + device + ": this LibTorch has no CUDA device (Debian's libtorch-dev is "
                             "CPU-only)");
  }
  run.model->place(torch::Device(device));
  run.model->eval();
  return run;
}

namespace {

std::vector<Prediction> predict_samples(LoadedRun& run, const std::vector<PoseSample>& samples,
                                        const PredictOptions& options) {
  LoaderOptions lo;
  lo.batch = std::max(1, options.batch);
  lo.resize = run.settings.resize;
  lo.crop = run.settings.crop;
  lo.random_crop = false;
  lo.shuffle = false;
  lo.workers = options.workers;
  lo.cache_mib = 0;  // each image is read once
  BatchLoader loader(samples, lo);
  retain_freed_memory();
  const auto device = run.model->parameters().front().device();
  torch::NoGradGuard no_grad;
  std::vector<Prediction> out;
  out.reserve(samples.size());
  for (std::int64_t i = 0; i < loader.batches_per_epoch(); ++i) {
    const Batch b = loader.get(i);
    const auto start = std::chrono::steady_clock::now();
    const PoseOutput pose = run.model->forward(b.images.to(device));
    const auto x = pose.x.to(torch::kCPU, torch::kFloat64).contiguous();
    const auto q = pose.q.to(torch::kCPU, torch::kFloat64).contiguous();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const auto xa = x.accessor<double, 2>();
    const auto qa = q.accessor<double, 2>();
    for (std::size_t k = 0; k < b.indices.size(); ++k) {
      const PoseSample& s = samples[b.indices[k]];
      Prediction p;
      p.name = s.name;
      p.image_id = s.image_id;
      p.centre = {xa[k][0], xa[k][1], xa[k][2]};
      p.q = {qa[k][0], qa[k][1], qa[k][2], qa[k][3]};
      if (p.q[0] < 0) p.q = -p.q;
      p.inference_ms = ms / static_cast<double>(b.indices.size());
      out.push_back(std::move(p));
    }
    if (options.progress) options.progress(out.size(), samples.size());
  }
  return out;
}

}  // namespace

std::vector<Prediction> predict(LoadedRun& run, const datasets::Dataset& dataset, const PredictOptions& options) {
  datasets::require_split_photos(dataset, options.split);
  return predict_samples(run, make_samples(dataset, options.split), options);
}

std::vector<Prediction> predict_photos(LoadedRun& run, const std::vector<PhotoFile>& photos,
                                       const PredictOptions& options) {
  if (photos.empty()) throw std::invalid_argument("predict: no photos");
  std::vector<PoseSample> samples;
  samples.reserve(photos.size());
  for (std::size_t i = 0; i < photos.size(); ++i) {
    PoseSample s;  // no label and no camera: the image is decoded at the size it has
    s.name = photos[i].name;
    s.path = photos[i].path;
    s.image_id = static_cast<sfm::image_t>(i + 1);
    s.centre.setZero();
    s.q = Eigen::Vector4d(1, 0, 0, 0);
    samples.push_back(std::move(s));
  }
  return predict_samples(run, samples, options);
}

}  // namespace geomloss::trainers
