#include "geomloss/trainers/pretraining.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <torch/nn/modules/linear.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/splits.h"
#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/memory.h"
#include "geomloss/trainers/posenet.h"
#include "geomloss/trainers/samples.h"
#include "run_settings.h"

namespace geomloss::trainers {

PretrainResult pretrain(const PretrainSettings& s,
                        const std::function<void(std::int64_t, std::int64_t, double)>& progress) {
  if (s.datasets.empty()) throw std::invalid_argument("pretrain: give at least one --data");
  if (s.out.empty()) throw std::invalid_argument("pretrain: --out is required");
  if (s.iterations <= 0 || s.batch <= 0 || !(s.lr > 0)) {
    throw std::invalid_argument("pretrain: --iterations, --batch and --lr must be positive");
  }
  if (s.resize < s.crop || s.crop < 32) throw std::invalid_argument("pretrain: need 32 <= --crop <= --resize");
  const auto start = std::chrono::steady_clock::now();
  retain_freed_memory();
  torch::set_num_threads(s.threads > 0 ? s.threads : default_threads(nullptr));
  torch::manual_seed(s.seed);
  PoseNet model(parse_backbone(s.backbone));
  model->place(torch::kCPU);

  std::vector<std::unique_ptr<BatchLoader>> loaders;
  std::vector<torch::nn::Linear> heads;
  std::vector<torch_ops::HomoscedasticWeighting> weightings;
  std::vector<torch::Tensor> params = model->backbone->parameters();
  for (std::size_t k = 0; k < s.datasets.size(); ++k) {
    const datasets::Dataset d = datasets::read_dataset(s.datasets[k]);
    datasets::require_split_photos(d, "train");
    auto samples = make_samples(d, "train", {});
    LoaderOptions lo;
    lo.batch = std::min<int>(s.batch, static_cast<int>(samples.size()));
    lo.resize = s.resize;
    lo.crop = s.crop;
    lo.seed = s.seed + k;
    lo.workers = s.workers;
    lo.cache_mib = s.cache_mib / s.datasets.size();
    loaders.push_back(std::make_unique<BatchLoader>(std::move(samples), lo));
    heads.emplace_back(model->feature_size(), 7);
    weightings.emplace_back(torch_ops::HomoscedasticWeightingOptions{});
    for (const auto& p : heads.back()->parameters()) params.push_back(p);
    params.push_back(weightings.back()->s_x);
    params.push_back(weightings.back()->s_q);
  }
  torch::optim::Adam optimizer(params, torch::optim::AdamOptions(s.lr));
  const std::size_t n = s.datasets.size();
  std::vector<std::vector<double>> losses(n);
  model->train();
  for (std::int64_t it = 0; it < s.iterations; ++it) {
    const std::size_t k = static_cast<std::size_t>(it) % n;
    const Batch b = loaders[k]->get(it / static_cast<std::int64_t>(n));
    const PoseOutput out = PoseNetImpl::pose_from(heads[k]->forward(model->features(b.images)));
    const torch::Tensor loss = weightings[k]->forward(out.x, out.q, b.x, b.q);
    optimizer.zero_grad();
    loss.backward();
    optimizer.step();
    const double value = loss.item<double>();
    if (!std::isfinite(value)) throw std::runtime_error("pretrain: the loss became " + std::to_string(value) + " at iteration " + std::to_string(it + 1));
    losses[k].push_back(value);
    if (progress) progress(it + 1, s.iterations, value);
  }
  PretrainResult r;
  for (const auto& l : losses) {
    const std::size_t w = std::max<std::size_t>(1, l.size() / 10);
    double first = 0, last = 0;
    for (std::size_t i = 0; i < w && i < l.size(); ++i) first += l[i] / w;
    for (std::size_t i = l.size() >= w ? l.size() - w : 0; i < l.size(); ++i) last += l[i] / w;
    r.first_losses.push_back(first);
    r.last_losses.push_back(last);
  }
  r.tensors = save_backbone_weights(*model, s.out);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace geomloss::trainers
