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
#include "geomloss/datasets/dataset.h"
#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/image_preparation.h"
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

std::string status_name(RunStatus status) {
  switch (status) {
    case RunStatus::kFinished: return "finished";
    case RunStatus::kNotConverged: return "not_converged";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kStopped: return "stopped";
  }
  return "unknown";
}

RunStatus parse_status(const std::string& name) {
  for (RunStatus s : {RunStatus::kFinished, RunStatus::kNotConverged, RunStatus::kDiverged, RunStatus::kStopped}) {
    if (status_name(s) == name) return s;
  }
  throw std::invalid_argument("unknown run status '" + name +
                              "' (expected finished, not_converged, diverged or stopped)");
}

nlohmann::json TrainSettings::to_json() const {
  return {{"data", data.string()},
          {"out", out.string()},
          {"loss", loss_name(loss)},
          {"beta", beta},
          {"norm", norm},
          {"init", init.empty() ? nlohmann::json(nullptr) : nlohmann::json(init)},
          {"two_step", two_step},
          {"finetune_iterations", finetune_iterations},
          {"backbone", backbone},
          {"pretrained", pretrained.empty() ? nlohmann::json(nullptr) : nlohmann::json(pretrained)},
          {"batch", batch},
          {"lr", lr},
          {"s_lr", s_lr},
          {"iterations", iterations},
          {"epochs", epochs},
          {"until_converged", until_converged},
          {"patience", patience},
          {"min_improvement", min_improvement},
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
          {"cache_mib", cache_mib},
          {"dataset_fingerprint", dataset_fingerprint}};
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
  s.finetune_iterations = j.value("finetune_iterations", s.finetune_iterations);
  s.backbone = j.value("backbone", s.backbone);
  s.pretrained = str("pretrained");
  s.batch = j.value("batch", s.batch);
  s.lr = j.value("lr", s.lr);
  s.s_lr = j.value("s_lr", s.s_lr);
  s.iterations = j.value("iterations", s.iterations);
  s.epochs = j.value("epochs", s.epochs);
  s.until_converged = j.value("until_converged", s.until_converged);
  s.patience = j.value("patience", s.patience);
  s.min_improvement = j.value("min_improvement", s.min_improvement);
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
  s.dataset_fingerprint = str("dataset_fingerprint");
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

std::optional<RunStatus> read_run_status(const std::filesystem::path& run_dir) {
  std::ifstream in(run_dir / "summary.json");
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("status") || !j["status"].is_string()) return std::nullopt;
  try {
    return parse_status(j["status"].get<std::string>());
  } catch (const std::invalid_argument&) {
    return std::nullopt;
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
  if (s.finetune_iterations < 0) fail("--finetune-iterations must not be negative");
  if (s.finetune_iterations > 0 && !s.two_step) {
    fail("--finetune-iterations is the length of --two-step's reprojection stage: use it with --two-step");
  }
  if (!(s.s_lr >= 0)) fail("--s-lr must not be negative (0: the same rate as --lr)");
  if (s.patience <= 0) fail("--patience must be positive");
  if (!(s.min_improvement >= 0 && s.min_improvement < 1)) fail("--min-improvement must be in [0, 1)");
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
          x, q, b.x, b.q, b.points, b.offsets, b.intrinsics, b.image_bounds, s.norm, s.margin);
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
// are enough log lines to tell (6), its logged loss fell (from scratch: by 10 %). From scratch,
// a reprojection stage must also bring the position residual down by 10 %: its loss can fall
// while the pose does not (turning toward the points' centroid lowers the pixel error first),
// and a pose is what it is trained for.
std::string convergence_problem(const std::vector<nlohmann::json>& log, bool from_init, bool reprojection) {
  if (log.empty()) return "";
  const std::size_t w = std::max<std::size_t>(1, log.size() / 10);
  const auto mean = [&](std::size_t begin, const char* key) {
    double m = 0;
    for (std::size_t i = begin; i < begin + w; ++i) m += log[i].value(key, 0.0) / static_cast<double>(w);
    return m;
  };
  const std::size_t tail = log.size() - w;
  const double first = mean(0, "loss"), last = mean(tail, "loss");
  std::ostringstream why;
  if (reprojection) {
    const double used = mean(tail, "points_used");
    if (used < 0.05) {
      why << "the predicted poses see only " << 100 * used << " % of the images' points at the end";
      return why.str();
    }
  }
  if (log.size() < 6) return "";
  const double needed = from_init ? first : 0.9 * first;
  if (!(last < needed)) {
    why << "the loss did not fall (mean of the first logged tenth " << first << ", of the last " << last << ")";
    return why.str();
  }
  if (reprojection && !from_init && log.front().contains("loss_x")) {
    const double x_first = mean(0, "loss_x"), x_last = mean(tail, "loss_x");
    if (!(x_last < 0.9 * x_first)) {
      why << "the loss fell but the position residual did not (mean L_x of the first logged tenth " << x_first
          << ", of the last " << x_last << ")";
    }
  }
  return why.str();
}

// The settings a run trains with: the given ones for a new run; for a resume, the stored
// ones with the new budget, threads, workers and device.
TrainSettings effective_settings(const TrainSettings& given, bool resume) {
  const auto& run_dir = given.out;
  if (!resume) {
    if (std::filesystem::exists(run_dir / "settings.json")) {
      throw std::runtime_error(run_dir.string() + " already holds a run (settings.json): pass --resume to "
                               "continue it, or choose another --out");
    }
    return given;
  }
  TrainSettings stored = read_run_settings(run_dir);
  if (given.iterations > 0 || given.epochs > 0) {
    stored.iterations = given.iterations;
    stored.epochs = given.epochs;
  }
  stored.threads = given.threads;
  stored.workers = given.workers;
  stored.device = given.device;
  stored.out = run_dir;
  stored.allow_other_dataset = given.allow_other_dataset;
  return stored;
}

// The plateau test of --until-converged: an exponential mean of the logged losses (weight
// kNewest for the newest line) and the last iteration that improved its best value by the
// relative min_improvement.
class PlateauTest {
 public:
  static constexpr double kNewest = 0.2;
  explicit PlateauTest(double min_improvement) : min_improvement_(min_improvement) {}

  void add(std::int64_t iteration, double loss) {
    smoothed_ = started_ ? kNewest * loss + (1 - kNewest) * smoothed_ : loss;
    if (!started_ || smoothed_ < best_ * (1 - min_improvement_) - 1e-300) {
      best_ = smoothed_;
      last_improvement_ = iteration;
    }
    started_ = true;
  }
  // True once `patience` iterations have passed since the last improvement.
  bool plateaued(std::int64_t iteration, std::int64_t patience) const {
    return started_ && iteration - last_improvement_ >= patience;
  }
  double smoothed() const { return smoothed_; }
  std::int64_t last_improvement() const { return last_improvement_; }

 private:
  double min_improvement_;
  bool started_ = false;
  double smoothed_ = 0, best_ = 0;
  std::int64_t last_improvement_ = 0;
};

// Refuses a network trained on other data than `fingerprint` unless the user allows it.
void check_same_dataset(const TrainSettings& settings, const std::string& network_fingerprint,
                        const std::string& fingerprint, const std::string& what) {
  if (network_fingerprint.empty() || network_fingerprint == fingerprint || settings.allow_other_dataset) return;
  throw std::runtime_error(what + " was trained on a dataset with fingerprint " + network_fingerprint + ", but " +
                           settings.data.string() + " has fingerprint " + fingerprint +
                           " (other images, labels or split); pass --allow-other-dataset to use it anyway");
}

// One run of train(): everything set up before the first step, then the stages.
class TrainingRun {
 public:
  TrainingRun(TrainSettings settings, bool resume, const TrainHooks& hooks)
      : settings_(std::move(settings)), resume_(resume), hooks_(hooks), run_dir_(settings_.out),
        checkpoints_(run_dir_ / "checkpoints"), latest_(checkpoints_ / "latest.pt") {
    validate(settings_);
    retain_freed_memory();
    torch::set_num_threads(settings_.threads > 0 ? settings_.threads
                                                 : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    device_ = pick_device(settings_.device);
    stages_ = settings_.two_step ? std::vector<LossKind>{LossKind::kSigma, LossKind::kReprojection}
                                 : std::vector<LossKind>{settings_.loss};
    make_loader();
    torch::manual_seed(settings_.seed);
    model_ = PoseNet(parse_backbone(settings_.backbone));
    weighting_ = torch_ops::HomoscedasticWeighting(
        torch_ops::HomoscedasticWeightingOptions{settings_.s_x_init, settings_.s_q_init, settings_.norm});
    settings_json_ = settings_.to_json().dump();
    if (resume_) {
      locate_resume_point();
    } else {
      std::filesystem::create_directories(checkpoints_);
      initialise_weights();
      detail::write_json_file(run_dir_ / "settings.json", settings_.to_json());
    }
    model_->place(device_);
    log_ = std::make_unique<detail::JsonlLog>(run_dir_ / "log.jsonl", resume_ ? start_iteration_ : -1);
  }

  TrainResult run() {
    TrainResult result;
    if (hooks_.started) hooks_.started(start_iteration_, total_iterations_);
    const auto run_start = Clock::now();
    for (std::size_t si = start_stage_; si < stages_.size(); ++si) {
      bool stopped = false;
      const StageResult stage = run_stage(si, &stopped);
      if (stopped) {
        result.status = RunStatus::kStopped;
        return result;
      }
      result.stages.push_back(stage);
      result.status = stage.status;
      if (stage.status == RunStatus::kDiverged) break;
    }
    result.seconds = std::chrono::duration<double>(Clock::now() - run_start).count();
    if (result.status != RunStatus::kDiverged) {
      result.final_checkpoint = checkpoints_ / "final.pt";
      std::filesystem::copy_file(latest_, result.final_checkpoint, std::filesystem::copy_options::overwrite_existing);
    }
    write_summary(result);
    return result;
  }

 private:
  void note(const std::string& m) const {
    if (hooks_.message) hooks_.message(m);
  }

  void make_loader() {
    const datasets::Dataset dataset = datasets::read_dataset(settings_.data);
    fingerprint_ = datasets::dataset_fingerprint(dataset);
    if (resume_) check_same_dataset(settings_, settings_.dataset_fingerprint, fingerprint_, "the run " + run_dir_.string());
    settings_.dataset_fingerprint = fingerprint_;
    SampleOptions sample_options;
    sample_options.with_points = std::find(stages_.begin(), stages_.end(), LossKind::kReprojection) != stages_.end();
    sample_options.max_points_per_image = settings_.points_per_image;
    sample_options.seed = settings_.seed;
    auto samples = make_samples(dataset, "train", sample_options);
    if (static_cast<std::size_t>(settings_.batch) > samples.size()) {
      note("batch " + std::to_string(settings_.batch) + " is more than the " + std::to_string(samples.size()) +
           " training images: using batch " + std::to_string(samples.size()));
      settings_.batch = static_cast<int>(samples.size());
    }
    LoaderOptions lo;
    lo.batch = settings_.batch;
    lo.resize = settings_.resize;
    lo.crop = settings_.crop;
    lo.random_crop = true;
    lo.shuffle = true;
    lo.seed = settings_.seed;
    lo.workers = settings_.workers;
    lo.cache_mib = settings_.cache_mib;
    lo.identity_intrinsics = settings_.identity_intrinsics;
    loader_ = std::make_unique<BatchLoader>(std::move(samples), lo);
    per_epoch_ = loader_->batches_per_epoch();
    const std::int64_t first = settings_.iterations > 0
                                   ? settings_.iterations
                                   : std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(settings_.epochs * per_epoch_)));
    stage_begin_ = {0, first};
    if (stages_.size() > 1) stage_begin_.push_back(first + (settings_.finetune_iterations > 0 ? settings_.finetune_iterations : first));
    total_iterations_ = stage_begin_.back();
  }

  // Where a resumed run continues: the latest checkpoint's iteration and stage.
  void locate_resume_point() {
    if (!std::filesystem::exists(latest_)) throw std::runtime_error(latest_.string() + ": no checkpoint to resume from");
    const CheckpointState st = load_checkpoint(latest_, *model_, nullptr, true);
    start_iteration_ = st.iteration;
    start_stage_ = static_cast<std::size_t>(st.stage);
    if (start_iteration_ >= stage_begin_[start_stage_ + 1]) ++start_stage_;
    note("resuming " + run_dir_.string() + " at iteration " + std::to_string(start_iteration_));
  }

  // A new run's starting weights: --pretrained backbone weights, then --init's network.
  void initialise_weights() {
    if (!settings_.pretrained.empty()) {
      std::size_t ignored = 0;
      const auto n = load_pretrained_backbone(*model_, settings_.pretrained, &ignored);
      note("loaded " + std::to_string(n) + " backbone tensors from " + settings_.pretrained + " (" +
           std::to_string(ignored) + " other entries ignored)");
    }
    if (settings_.init.empty()) return;
    const auto file = resolve_checkpoint(settings_.init);
    const auto init_settings = TrainSettings::from_json(nlohmann::json::parse(checkpoint_settings(file)));
    check_same_dataset(settings_, init_settings.dataset_fingerprint, fingerprint_, "--init " + file.string());
    if (init_settings.backbone != settings_.backbone) {
      throw std::runtime_error("--init " + file.string() + " is a " + init_settings.backbone + " network, not " +
                               settings_.backbone);
    }
    const CheckpointState st = load_checkpoint(file, *model_, nullptr, false);
    torch::NoGradGuard no_grad;
    weighting_->s_x.fill_(st.s_x);
    weighting_->s_q.fill_(st.s_q);
    note("initialised from " + file.string() + " (iteration " + std::to_string(st.iteration) + ")");
  }

  // The log line of the steps since the last one.
  nlohmann::json log_entry(LossKind loss, std::int64_t finished, const Window& window, std::int64_t batch_size) const {
    const double secs = std::chrono::duration<double>(Clock::now() - window.start).count();
    const double n = static_cast<double>(window.steps);
    nlohmann::json e = {{"iteration", finished},
                        {"loss", window.loss / n},
                        {"loss_x", window.loss_x / n},
                        {"loss_q", window.loss_q / n},
                        {"lr", settings_.lr},
                        {"images_per_s", secs > 0 ? n * batch_size / secs : 0.0}};
    if (loss == LossKind::kReprojection) {
      e["loss_reprojection"] = window.loss_reprojection / n;
      e["points_used"] = window.points_used / n;
    }
    if (loss == LossKind::kSigma) {
      e["s_x"] = weighting_->s_x.item<double>();
      e["s_q"] = weighting_->s_q.item<double>();
    }
    if (settings_.two_step) e["stage"] = loss_name(loss);
    return e;
  }

  void report_progress(LossKind loss, std::int64_t finished, const nlohmann::json& e, std::int64_t batch_size) const {
    if (!hooks_.progress) return;
    TrainProgress p;
    p.stage = loss_name(loss);
    p.iteration = finished;
    p.total = total_iterations_;
    p.loss = e["loss"].get<double>();
    p.has_s = loss == LossKind::kSigma;
    p.s_x = weighting_->s_x.item<double>();
    p.s_q = weighting_->s_q.item<double>();
    p.images_per_s = e["images_per_s"].get<double>();
    const double rate = p.images_per_s / batch_size;  // iterations per second
    p.eta_s = rate > 0 ? (total_iterations_ - finished) / rate : 0.0;
    hooks_.progress(p);
  }

  // Stage si from its first (or resumed) iteration to its last. *stopped: hooks_.stop_after
  // ended the process's share of steps (the result is then not recorded).
  StageResult run_stage(std::size_t si, bool* stopped) {
    const LossKind loss = stages_[si];
    const std::int64_t stage_begin = stage_begin_[si];
    const std::int64_t stage_end = stage_begin_[si + 1];
    torch::optim::Adam optimizer = make_optimizer(loss);
    std::int64_t it = stage_begin;
    if (resume_ && si == start_stage_ && start_iteration_ > stage_begin) {
      const CheckpointState st = load_checkpoint(latest_, *model_, &optimizer, true);
      model_->place(device_);  // loading replaced the parameters' data, layout included
      torch::NoGradGuard no_grad;
      weighting_->s_x.fill_(st.s_x);
      weighting_->s_q.fill_(st.s_q);
      it = st.iteration;
    }
    auto save = [&](const std::filesystem::path& file, std::int64_t iteration) {
      save_checkpoint(file, *model_, &optimizer,
                      {iteration, static_cast<std::int64_t>(si), settings_json_, weighting_->s_x.item<double>(),
                       weighting_->s_q.item<double>()});
    };
    StageResult stage;
    stage.loss = loss_name(loss);
    std::vector<nlohmann::json> stage_log = log_->entries_of_stage(stage.loss, stage_begin);
    const bool from_init = si > 0 || !settings_.init.empty() || !settings_.pretrained.empty();
    const auto stage_start = Clock::now();
    const std::int64_t stage_first = it;
    PlateauTest plateau(settings_.min_improvement);
    for (const nlohmann::json& e : stage_log) plateau.add(e["iteration"].get<std::int64_t>(), e["loss"].get<double>());
    bool converged_early = false;
    Window window;
    model_->train();
    for (; it < stage_end; ++it) {
      const Batch b = loader_->get(it);
      const PoseOutput out = model_->forward(b.images.to(device_));
      StepLosses l = stage_loss(loss, settings_, out, b, weighting_);
      if (hooks_.poison_iteration == it + 1) l.value = std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(l.value)) {
        stage.status = RunStatus::kDiverged;
        stage.message = "the " + stage.loss + " loss became " + std::to_string(l.value) + " at iteration " +
                        std::to_string(it + 1) + "; the last good checkpoint is " + latest_.string();
        note(stage.message);
        break;
      }
      optimizer.zero_grad();
      l.loss.backward();
      optimizer.step();
      window.add(l);
      ++done_here_;
      const std::int64_t finished = it + 1;
      if (finished % settings_.log_every == 0 || finished == stage_end) {
        const nlohmann::json e = log_entry(loss, finished, window, b.images.size(0));
        log_->append(e);
        stage_log.push_back(e);
        report_progress(loss, finished, e, b.images.size(0));
        window = Window{};
        plateau.add(finished, e["loss"].get<double>());
        converged_early = settings_.until_converged && finished < stage_end && plateau.plateaued(finished, settings_.patience);
      }
      if (converged_early) {
        // Recorded as the stage's end, so a resume goes on with the next stage.
        save(latest_, stage_end);
        stage.message = "converged: the smoothed loss (" + std::to_string(plateau.smoothed()) +
                        ") has not fallen by " + std::to_string(100 * settings_.min_improvement) + " % since iteration " +
                        std::to_string(plateau.last_improvement()) + " (patience " + std::to_string(settings_.patience) + ")";
        note("the " + stage.loss + " stage " + stage.message + "; stopped at iteration " + std::to_string(finished));
        ++it;
        break;
      }
      if (finished % settings_.checkpoint_every == 0 || finished == stage_end) save(latest_, finished);
      if (hooks_.stop_after > 0 && done_here_ >= hooks_.stop_after) {
        *stopped = true;
        return stage;
      }
    }
    stage.iterations = it - stage_begin;
    stage.seconds = std::chrono::duration<double>(Clock::now() - stage_start).count();
    const std::int64_t ran = it - stage_first;
    stage.seconds_per_epoch = ran > 0 ? stage.seconds / (static_cast<double>(ran) / per_epoch_) : 0.0;
    if (!stage_log.empty()) stage.final = stage_log.back();
    if (settings_.until_converged && stage.status == RunStatus::kFinished && !converged_early) {
      stage.message = "reached the cap of " + std::to_string(stage_end - stage_begin) +
                      " iterations before the smoothed loss plateaued";
      note("the " + stage.loss + " stage " + stage.message);
    }
    if (stage.status == RunStatus::kFinished) {
      const std::string problem = convergence_problem(stage_log, from_init, loss == LossKind::kReprojection);
      if (!problem.empty()) {
        stage.message = problem;
        stage.status = RunStatus::kNotConverged;
        note("the " + stage.loss + " stage did not converge: " + stage.message);
      }
      if (settings_.two_step && si + 1 < stages_.size()) {
        std::filesystem::copy_file(latest_, checkpoints_ / ("stage" + std::to_string(si + 1) + "-" + stage.loss + ".pt"),
                                   std::filesystem::copy_options::overwrite_existing);
      }
    }
    return stage;
  }

  // Adam over the network (and s_x, s_q in a sigma stage). With a separate --s-lr the log
  // variances are a second parameter group at that rate; otherwise one group, as the paper.
  torch::optim::Adam make_optimizer(LossKind loss) {
    std::vector<torch::Tensor> params = model_->parameters();
    const bool with_s = loss == LossKind::kSigma;
    const bool separate = with_s && settings_.s_lr > 0 && settings_.s_lr != settings_.lr;
    if (with_s && !separate) {
      params.push_back(weighting_->s_x);
      params.push_back(weighting_->s_q);
    }
    torch::optim::Adam optimizer(params, torch::optim::AdamOptions(settings_.lr));
    if (separate) {
      optimizer.add_param_group(torch::optim::OptimizerParamGroup(
          {weighting_->s_x, weighting_->s_q}, std::make_unique<torch::optim::AdamOptions>(settings_.s_lr)));
    }
    return optimizer;
  }

  void write_summary(const TrainResult& result) const {
    nlohmann::json stages_json = nlohmann::json::array();
    for (const auto& s : result.stages) {
      stages_json.push_back({{"loss", s.loss}, {"status", status_name(s.status)}, {"message", s.message},
                             {"iterations", s.iterations}, {"seconds", s.seconds},
                             {"seconds_per_epoch", s.seconds_per_epoch}, {"final", s.final}});
    }
    nlohmann::json summary = {{"geomloss_run", 1},
                              {"settings", settings_.to_json()},
                              {"status", status_name(result.status)},
                              {"final", result.stages.empty() ? nlohmann::json::object() : result.stages.back().final},
                              {"seconds", result.seconds},
                              {"batches_per_epoch", per_epoch_},
                              {"train_images", loader_->samples().size()},
                              {"stages", stages_json},
                              {"final_checkpoint", result.final_checkpoint.string()}};
    detail::write_json_file(run_dir_ / "summary.json", summary);
  }

  TrainSettings settings_;
  const bool resume_;
  const TrainHooks& hooks_;
  const std::filesystem::path run_dir_, checkpoints_, latest_;
  torch::Device device_ = torch::kCPU;
  std::vector<LossKind> stages_;
  std::unique_ptr<BatchLoader> loader_;
  std::int64_t per_epoch_ = 0, total_iterations_ = 0;
  std::vector<std::int64_t> stage_begin_;  // stage si runs [stage_begin_[si], stage_begin_[si + 1])
  std::string fingerprint_;                // of the dataset this run trains on
  PoseNet model_{nullptr};
  torch_ops::HomoscedasticWeighting weighting_{nullptr};
  std::string settings_json_;
  std::int64_t start_iteration_ = 0;
  std::size_t start_stage_ = 0;
  std::unique_ptr<detail::JsonlLog> log_;
  std::int64_t done_here_ = 0;  // steps this process ran (hooks_.stop_after)
};

}  // namespace

TrainResult train(TrainSettings settings, bool resume, const TrainHooks& hooks) {
  return TrainingRun(effective_settings(settings, resume), resume, hooks).run();
}

}  // namespace geomloss::trainers
