#include "geomloss/trainers/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <torch/cuda.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>

#include "geomloss/norms.h"
#include "geomloss/sfm/dataset.h"
#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/data.h"
#include "geomloss/trainers/memory.h"
#include "geomloss/trainers/posenet.h"
#include "run_files.h"

namespace geomloss::trainers {

LossKind parse_loss(const std::string& name) {
  if (name == "beta") return LossKind::kBeta;
  if (name == "sigma") return LossKind::kSigma;
  if (name == "reprojection") return LossKind::kReprojection;
  throw std::invalid_argument("unknown loss '" + name + "' (expected beta, sigma or reprojection)");
}

std::string loss_name(LossKind loss) {
  switch (loss) {
    case LossKind::kBeta: return "beta";
    case LossKind::kSigma: return "sigma";
    case LossKind::kReprojection: return "reprojection";
  }
  return "unknown";
}

nlohmann::json TrainSettings::to_json() const {
  return {{"data", data.string()},
          {"out", out.string()},
          {"loss", loss_name(loss)},
          {"beta", beta},
          {"norm", norm},
          {"init", init.empty() ? nlohmann::json(nullptr) : nlohmann::json(init)},
          {"two_step", two_step},
          {"backbone", backbone},
          {"pretrained", pretrained.empty() ? nlohmann::json(nullptr) : nlohmann::json(pretrained)},
          {"batch", batch},
          {"lr", lr},
          {"iterations", iterations},
          {"epochs", epochs},
          {"resize", resize},
          {"crop", crop},
          {"threads", threads},
          {"workers", workers},
          {"device", device},
          {"seed", seed},
          {"s_x_init", s_x_init},
          {"s_q_init", s_q_init},
          {"points_per_image", points_per_image},
          {"identity_intrinsics", identity_intrinsics},
          {"margin", margin},
          {"log_every", log_every},
          {"checkpoint_every", checkpoint_every},
          {"cache_mib", cache_mib}};
}

TrainSettings TrainSettings::from_json(const nlohmann::json& j) {
  TrainSettings s;
  auto str = [&](const char* k) {
    return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
  };
  s.data = str("data");
  s.out = str("out");
  s.loss = parse_loss(j.at("loss").get<std::string>());
  s.beta = j.value("beta", s.beta);
  s.norm = j.value("norm", s.norm);
  s.init = str("init");
  s.two_step = j.value("two_step", s.two_step);
  s.backbone = j.value("backbone", s.backbone);
  s.pretrained = str("pretrained");
  s.batch = j.value("batch", s.batch);
  s.lr = j.value("lr", s.lr);
  s.iterations = j.value("iterations", s.iterations);
  s.epochs = j.value("epochs", s.epochs);
  s.resize = j.value("resize", s.resize);
  s.crop = j.value("crop", s.crop);
  s.threads = j.value("threads", s.threads);
  s.workers = j.value("workers", s.workers);
  s.device = j.value("device", s.device);
  s.seed = j.value("seed", s.seed);
  s.s_x_init = j.value("s_x_init", s.s_x_init);
  s.s_q_init = j.value("s_q_init", s.s_q_init);
  s.points_per_image = j.value("points_per_image", s.points_per_image);
  s.identity_intrinsics = j.value("identity_intrinsics", s.identity_intrinsics);
  s.margin = j.value("margin", s.margin);
  s.log_every = j.value("log_every", s.log_every);
  s.checkpoint_every = j.value("checkpoint_every", s.checkpoint_every);
  s.cache_mib = j.value("cache_mib", s.cache_mib);
  return s;
}

TrainSettings read_run_settings(const std::filesystem::path& run_dir) {
  const auto file = run_dir / "settings.json";
  try {
    return TrainSettings::from_json(detail::read_json_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not the settings of a geomloss run (" + e.what() + ")");
  }
}

namespace {

using Clock = std::chrono::steady_clock;

void validate(const TrainSettings& s) {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (s.data.empty()) fail("--data is required");
  if (s.out.empty()) fail("--out is required");
  if (s.batch <= 0) fail("--batch must be positive");
  if (!(s.lr > 0)) fail("--lr must be positive");
  if (s.iterations < 0 || s.epochs < 0) fail("--iterations and --epochs must not be negative");
  if (s.iterations == 0 && !(s.epochs > 0)) fail("give --iterations N or --epochs N");
  if (s.crop < 32) fail("--crop must be at least 32");
  if (s.resize < s.crop) fail("--resize must be at least --crop");
  if (s.log_every <= 0 || s.checkpoint_every <= 0) fail("--log-every and --checkpoint-every must be positive");
  if (s.two_step && s.loss != LossKind::kReprojection) fail("--two-step is sigma then reprojection: use it with --loss reprojection");
  if (s.two_step && !s.init.empty()) fail("--two-step trains its own sigma stage: do not combine it with --init");
  if (s.device != "cpu" && s.device.rfind("cuda", 0) != 0) fail("--device must be cpu or cuda[:N]");
  parse_backbone(s.backbone);
  geomloss::Norm::parse(s.norm);
}

torch::Device pick_device(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (!torch::cuda::is_available()) {
    throw std::runtime_error("--device " + name + ": this LibTorch has no CUDA device (Debian's libtorch-dev is "
                             "CPU-only; build geomloss against a CUDA LibTorch to train on a GPU)");
  }
  return torch::Device(name);
}

struct StepLosses {
  torch::Tensor loss;  // with graph
  double value = 0, loss_x = 0, loss_q = 0, loss_reprojection = 0, points_used = 0;
};

// The stage's loss on one batch, from the libgeomloss ops (CPU kernels: the network's
// outputs come to the CPU, and autograd carries the gradient back to the device).
StepLosses stage_loss(LossKind loss, const TrainSettings& s, const PoseOutput& out, const Batch& b,
                      torch_ops::HomoscedasticWeighting& weighting) {
  const auto x = out.x.to(torch::kCPU);
  const auto q = out.q.to(torch::kCPU);
  StepLosses r;
  switch (loss) {
    case LossKind::kBeta:
      r.loss = torch_ops::beta_loss(x, q, b.x, b.q, s.beta, s.norm).mean();
      break;
    case LossKind::kSigma:
      r.loss = weighting->forward(x, q, b.x, b.q);
      break;
    case LossKind::kReprojection: {
      auto [per_image, count] = torch_ops::reprojection_loss(
          x, q, b.x, b.q, b.points, b.offsets, b.intrinsics, b.image_sizes, s.norm, s.margin);
      // The mean over images that use at least one point: images whose points all left the
      // view give 0 and must not dilute the others.
      const auto used_images = (count > 0).sum().clamp_min(1).to(per_image.dtype());
      r.loss = per_image.sum() / used_images;
      const double total_points = static_cast<double>(b.points.size(0));
      r.points_used = total_points > 0 ? count.sum().item<double>() / total_points : 0.0;
      break;
    }
  }
  r.value = r.loss.item<double>();
  if (loss == LossKind::kReprojection) r.loss_reprojection = r.value;
  torch::NoGradGuard no_grad;
  r.loss_x = torch_ops::position_loss(x, b.x, s.norm).mean().item<double>();
  r.loss_q = torch_ops::orientation_loss(q, b.q, s.norm).mean().item<double>();
  return r;
}

// Running means between two log lines.
struct Window {
  std::int64_t steps = 0;
  double loss = 0, loss_x = 0, loss_q = 0, loss_reprojection = 0, points_used = 0;
  Clock::time_point start = Clock::now();
  void add(const StepLosses& l) {
    ++steps;
    loss += l.value;
    loss_x += l.loss_x;
    loss_q += l.loss_q;
    loss_reprojection += l.loss_reprojection;
    points_used += l.points_used;
  }
};

// Whether a stage trained: a reprojection stage still uses a fair share of the points (a
// network can "lower" the reprojection loss by looking away from the scene), and, when there
// are enough log lines to tell (6), its logged loss fell (from scratch: by 10 %).
std::string convergence_problem(const std::vector<nlohmann::json>& log, bool from_init, bool reprojection) {
  if (log.empty()) return "";
  const std::size_t w = std::max<std::size_t>(1, log.size() / 10);
  double first = 0, last = 0, used = 0;
  for (std::size_t i = 0; i < w; ++i) first += log[i]["loss"].get<double>() / w;
  for (std::size_t i = log.size() - w; i < log.size(); ++i) {
    last += log[i]["loss"].get<double>() / w;
    if (reprojection) used += log[i]["points_used"].get<double>() / w;
  }
  std::ostringstream why;
  if (reprojection && used < 0.05) {
    why << "the predicted poses see only " << 100 * used << " % of the images' points at the end";
    return why.str();
  }
  const double needed = from_init ? first : 0.9 * first;
  if (log.size() >= 6 && !(last < needed)) {
    why << "the loss did not fall (mean of the first logged tenth " << first << ", of the last " << last << ")";
  }
  return why.str();
}

}  // namespace

TrainResult train(TrainSettings settings, bool resume, const TrainHooks& hooks) {
  auto note = [&](const std::string& m) {
    if (hooks.message) hooks.message(m);
  };
  const auto run_dir = settings.out;
  if (resume) {
    TrainSettings stored = read_run_settings(run_dir);
    if (settings.iterations > 0 || settings.epochs > 0) {
      stored.iterations = settings.iterations;
      stored.epochs = settings.epochs;
    }
    stored.threads = settings.threads;
    stored.workers = settings.workers;
    stored.device = settings.device;
    stored.out = run_dir;
    settings = stored;
  } else if (std::filesystem::exists(run_dir / "settings.json")) {
    throw std::runtime_error(run_dir.string() + " already holds a run (settings.json): pass --resume to "
                             "continue it, or choose another --out");
  }
  validate(settings);
  retain_freed_memory();
  torch::set_num_threads(settings.threads > 0 ? settings.threads
                                              : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  const torch::Device device = pick_device(settings.device);

  const sfm::Dataset dataset = sfm::read_dataset(settings.data);
  std::vector<LossKind> stages = settings.two_step ? std::vector<LossKind>{LossKind::kSigma, LossKind::kReprojection}
                                                   : std::vector<LossKind>{settings.loss};
  const bool need_points = std::find(stages.begin(), stages.end(), LossKind::kReprojection) != stages.end();
  SampleOptions sample_options;
  sample_options.with_points = need_points;
  sample_options.max_points_per_image = settings.points_per_image;
  sample_options.seed = settings.seed;
  auto samples = make_samples(dataset, "train", sample_options);
  if (static_cast<std::size_t>(settings.batch) > samples.size()) {
    note("batch " + std::to_string(settings.batch) + " is more than the " + std::to_string(samples.size()) +
         " training images: using batch " + std::to_string(samples.size()));
    settings.batch = static_cast<int>(samples.size());
  }
  LoaderOptions lo;
  lo.batch = settings.batch;
  lo.resize = settings.resize;
  lo.crop = settings.crop;
  lo.random_crop = true;
  lo.shuffle = true;
  lo.seed = settings.seed;
  lo.workers = settings.workers;
  lo.cache_mib = settings.cache_mib;
  lo.identity_intrinsics = settings.identity_intrinsics;
  BatchLoader loader(std::move(samples), lo);
  const std::int64_t per_epoch = loader.batches_per_epoch();
  const std::int64_t stage_iterations =
      settings.iterations > 0 ? settings.iterations
                              : std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(settings.epochs * per_epoch)));
  const std::int64_t total_iterations = stage_iterations * static_cast<std::int64_t>(stages.size());

  torch::manual_seed(settings.seed);
  PoseNet model(parse_backbone(settings.backbone));
  torch_ops::HomoscedasticWeighting weighting(
      torch_ops::HomoscedasticWeightingOptions{settings.s_x_init, settings.s_q_init, settings.norm});
  const auto checkpoints = run_dir / "checkpoints";
  const auto latest = checkpoints / "latest.pt";
  const std::string settings_json = settings.to_json().dump();

  std::int64_t start_iteration = 0;
  std::size_t start_stage = 0;
  if (resume) {
    if (!std::filesystem::exists(latest)) {
      throw std::runtime_error(latest.string() + ": no checkpoint to resume from");
    }
    const CheckpointState st = load_checkpoint(latest, *model, nullptr, true);
    start_iteration = st.iteration;
    start_stage = static_cast<std::size_t>(st.stage);
    if (start_iteration >= stage_iterations * static_cast<std::int64_t>(start_stage + 1)) ++start_stage;
    note("resuming " + run_dir.string() + " at iteration " + std::to_string(start_iteration));
  } else {
    std::filesystem::create_directories(checkpoints);
    if (!settings.pretrained.empty()) {
      std::size_t ignored = 0;
      const auto n = load_pretrained_backbone(*model, settings.pretrained, &ignored);
      note("loaded " + std::to_string(n) + " backbone tensors from " + settings.pretrained + " (" +
           std::to_string(ignored) + " other entries ignored)");
    }
    if (!settings.init.empty()) {
      const auto file = resolve_checkpoint(settings.init);
      const auto init_settings = TrainSettings::from_json(nlohmann::json::parse(checkpoint_settings(file)));
      if (init_settings.backbone != settings.backbone) {
        throw std::runtime_error("--init " + file.string() + " is a " + init_settings.backbone + " network, not " +
                                 settings.backbone);
      }
      const CheckpointState st = load_checkpoint(file, *model, nullptr, false);
      torch::NoGradGuard no_grad;
      weighting->s_x.fill_(st.s_x);
      weighting->s_q.fill_(st.s_q);
      note("initialised from " + file.string() + " (iteration " + std::to_string(st.iteration) + ")");
    }
    detail::write_json_file(run_dir / "settings.json", settings.to_json());
  }
  model->place(device);
  detail::JsonlLog log(run_dir / "log.jsonl", resume ? start_iteration : -1);

  TrainResult result;
  if (hooks.started) hooks.started(start_iteration, total_iterations);
  const auto run_start = Clock::now();
  std::int64_t done_here = 0;
  for (std::size_t si = start_stage; si < stages.size(); ++si) {
    const LossKind loss = stages[si];
    const std::int64_t stage_begin = stage_iterations * static_cast<std::int64_t>(si);
    const std::int64_t stage_end = stage_begin + stage_iterations;
    std::vector<torch::Tensor> params = model->parameters();
    if (loss == LossKind::kSigma) {
      params.push_back(weighting->s_x);
      params.push_back(weighting->s_q);
    }
    torch::optim::Adam optimizer(params, torch::optim::AdamOptions(settings.lr));
    std::int64_t it = stage_begin;
    if (resume && si == start_stage && start_iteration > stage_begin) {
      const CheckpointState st = load_checkpoint(latest, *model, &optimizer, true);
      model->place(device);  // loading replaced the parameters' data, layout included
      torch::NoGradGuard no_grad;
      weighting->s_x.fill_(st.s_x);
      weighting->s_q.fill_(st.s_q);
      it = st.iteration;
    }
    auto save = [&](const std::filesystem::path& file, std::int64_t iteration) {
      save_checkpoint(file, *model, &optimizer,
                      {iteration, static_cast<std::int64_t>(si), settings_json, weighting->s_x.item<double>(),
                       weighting->s_q.item<double>()});
    };
    StageResult stage;
    stage.loss = loss_name(loss);
    stage.status = "finished";
    std::vector<nlohmann::json> stage_log = log.entries_of_stage(stage.loss, stage_begin);
    const bool from_init = si > 0 || !settings.init.empty() || !settings.pretrained.empty();
    const auto stage_start = Clock::now();
    const std::int64_t stage_first = it;
    Window window;
    model->train();
    for (; it < stage_end; ++it) {
      const Batch b = loader.get(it);
      const PoseOutput out = model->forward(b.images.to(device));
      StepLosses l = stage_loss(loss, settings, out, b, weighting);
      if (hooks.poison_iteration == it + 1) l.value = std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(l.value)) {
        stage.status = "diverged";
        stage.message = "the " + stage.loss + " loss became " + std::to_string(l.value) + " at iteration " +
                        std::to_string(it + 1) + "; the last good checkpoint is " + latest.string();
        note(stage.message);
        break;
      }
      optimizer.zero_grad();
      l.loss.backward();
      optimizer.step();
      window.add(l);
      ++done_here;
      const std::int64_t finished = it + 1;
      if (finished % settings.log_every == 0 || finished == stage_end) {
        const double secs = std::chrono::duration<double>(Clock::now() - window.start).count();
        const double n = static_cast<double>(window.steps);
        nlohmann::json e = {{"iteration", finished},
                            {"loss", window.loss / n},
                            {"loss_x", window.loss_x / n},
                            {"loss_q", window.loss_q / n},
                            {"lr", settings.lr},
                            {"images_per_s", secs > 0 ? n * b.images.size(0) / secs : 0.0}};
        if (loss == LossKind::kReprojection) {
          e["loss_reprojection"] = window.loss_reprojection / n;
          e["points_used"] = window.points_used / n;
        }
        if (loss == LossKind::kSigma) {
          e["s_x"] = weighting->s_x.item<double>();
          e["s_q"] = weighting->s_q.item<double>();
        }
        if (settings.two_step) e["stage"] = stage.loss;
        log.append(e);
        stage_log.push_back(e);
        if (hooks.progress) {
          TrainProgress p;
          p.stage = stage.loss;
          p.iteration = finished;
          p.total = total_iterations;
          p.loss = e["loss"].get<double>();
          p.has_s = loss == LossKind::kSigma;
          p.s_x = weighting->s_x.item<double>();
          p.s_q = weighting->s_q.item<double>();
          p.images_per_s = e["images_per_s"].get<double>();
          const double rate = p.images_per_s / b.images.size(0);  // iterations per second
          p.eta_s = rate > 0 ? (total_iterations - finished) / rate : 0.0;
          hooks.progress(p);
        }
        window = Window{};
      }
      if (finished % settings.checkpoint_every == 0 || finished == stage_end) save(latest, finished);
      if (hooks.stop_after > 0 && done_here >= hooks.stop_after) {
        result.status = "stopped";
        return result;
      }
    }
    stage.iterations = it - stage_begin;
    stage.seconds = std::chrono::duration<double>(Clock::now() - stage_start).count();
    const std::int64_t ran = it - stage_first;
    stage.seconds_per_epoch = ran > 0 ? stage.seconds / (static_cast<double>(ran) / per_epoch) : 0.0;
    if (!stage_log.empty()) stage.final = stage_log.back();
    if (stage.status == "finished") {
      stage.message = convergence_problem(stage_log, from_init, loss == LossKind::kReprojection);
      if (!stage.message.empty()) {
        stage.status = "not_converged";
        note("the " + stage.loss + " stage did not converge: " + stage.message);
      }
      if (settings.two_step && si + 1 < stages.size()) {
        std::filesystem::copy_file(latest, checkpoints / ("stage" + std::to_string(si + 1) + "-" + stage.loss + ".pt"),
                                   std::filesystem::copy_options::overwrite_existing);
      }
    }
    result.stages.push_back(stage);
    result.status = stage.status;
    if (stage.status == "diverged") break;
  }
  result.seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
  if (result.status != "diverged") {
    result.final_checkpoint = checkpoints / "final.pt";
    std::filesystem::copy_file(latest, result.final_checkpoint, std::filesystem::copy_options::overwrite_existing);
  }
  nlohmann::json stages_json = nlohmann::json::array();
  for (const auto& s : result.stages) {
    stages_json.push_back({{"loss", s.loss}, {"status", s.status}, {"message", s.message},
                           {"iterations", s.iterations}, {"seconds", s.seconds},
                           {"seconds_per_epoch", s.seconds_per_epoch}, {"final", s.final}});
  }
  nlohmann::json summary = {{"geomloss_run", 1},
                            {"settings", settings.to_json()},
                            {"status", result.status},
                            {"final", result.stages.empty() ? nlohmann::json::object() : result.stages.back().final},
                            {"seconds", result.seconds},
                            {"batches_per_epoch", per_epoch},
                            {"train_images", loader.samples().size()},
                            {"stages", stages_json},
                            {"final_checkpoint", result.final_checkpoint.string()}};
  detail::write_json_file(run_dir / "summary.json", summary);
  return result;
}

}  // namespace geomloss::trainers
