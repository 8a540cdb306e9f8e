#include "geomloss/trainers/training.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <torch/cuda.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/optim/adam.h>
#include <torch/utils.h>

#include "geomloss/norms.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/checkpoint.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/data_parallel.h"
#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/image_preparation.h"
#include "geomloss/trainers/memory.h"
#include "geomloss/trainers/posenet.h"
#include "geomloss/trainers/reprojection_at_poses.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/util/hashing.h"
#include "run_files.h"

namespace geomloss::trainers {

ReprojectionPoints reprojection_points_of(const TrainSettings& s) {
  ReprojectionPoints p = reprojection_points(s.reprojection_clip, s.reprojection_bounds, s.reprojection_mean);
  p.margin = s.margin;
  return p;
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
  if (!(s.color_jitter >= 0 && s.color_jitter <= 1)) fail("--color-jitter must be in [0, 1]");
  if (!(s.lr_drop >= 0 && s.lr_drop < 1)) fail("--lr-drop must be in [0, 1)");
  if (s.lr_drop > 0 && s.until_converged) {
    fail("--lr-drop needs each stage's length: it cannot be combined with --until-converged");
  }
  if (!(s.s_lr >= 0)) fail("--s-lr must not be negative (0: the same rate as --lr)");
  if (std::isinf(s.s_g_init)) fail("--s-g-init must be finite");
  if (s.patience <= 0) fail("--patience must be positive");
  if (!(s.min_improvement >= 0 && s.min_improvement < 1)) fail("--min-improvement must be in [0, 1)");
  if (s.device != "cpu" && s.device.rfind("cuda", 0) != 0) fail("--device must be cpu or cuda[:N]");
  parse_backbone(s.backbone);
  geomloss::Norm::parse(s.norm);
  reprojection_points_of(s);
}

torch::Device pick_device(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (!torch::cuda::is_available()) {
    throw std::runtime_error("--device " + name + ": this LibTorch has no CUDA device (Debian's libtorch-dev is "
                             "CPU-only; build geomloss against a CUDA LibTorch to train on a GPU)");
  }
  return torch::Device(name);
}

// One rank's share of a step's loss. The loss of the whole batch is the sum of the ranks'
// numerators over the sum of their counts (beta and sigma: the images; reprojection: the
// images that still use at least one point, a number that depends on the data), so ranks
// that split a batch compute the single-process loss; with one process the sums are these.
struct LocalLoss {
  torch::Tensor numerator;               // with graph
  double count = 0;
  // weighted-reprojection: L_g's numerator and count beside the sigma terms above (each is a
  // mean over its own count; the trainer weighs L_g by e^-s_g and adds s_g).
  torch::Tensor numerator_g;
  double count_g = 0;
  torch::Tensor loss_x_sum, loss_q_sum;  // 0-dim, over this rank's images
  double images = 0, points_used = 0, points_total = 0;
};

// The stage's loss terms on one batch, from the libgeomloss ops (CPU kernels: the network's
// outputs come to the CPU, and autograd carries the gradient back to the device).
// `rule`: the loader's (reprojection_points_of the settings), decided once per run.
LocalLoss local_loss(LossKind loss, const TrainSettings& s, const ReprojectionPoints& rule, const PoseOutput& out,
                     const Batch& b, torch_ops::HomoscedasticWeighting& weighting) {
  const auto x = out.x.to(torch::kCPU);
  const auto q = out.q.to(torch::kCPU);
  LocalLoss r;
  r.images = static_cast<double>(x.size(0));
  r.count = r.images;
  switch (loss) {
    case LossKind::kBeta:
      r.numerator = torch_ops::beta_loss(x, q, b.x, b.q, s.beta, s.norm).sum();
      break;
    case LossKind::kSigma:
      r.numerator = weighting->per_sample(x, q, b.x, b.q).sum();
      break;
    case LossKind::kReprojection:
    case LossKind::kWeightedReprojection: {
      auto [per_image, count] = torch_ops::reprojection_loss(
          x, q, b.x, b.q, b.points, b.offsets, b.intrinsics, b.image_bounds, s.norm, s.margin);
      const ReprojectionTerms t = reprojection_terms(per_image, count, b.offsets, rule.over_visible);
      if (loss == LossKind::kReprojection) {
        r.numerator = t.numerator;
        r.count = t.images;
      } else {
        r.numerator = weighting->per_sample(x, q, b.x, b.q).sum();
        r.numerator_g = t.numerator;
        r.count_g = t.images;
      }
      r.points_used = count.sum().item<double>();
      r.points_total = static_cast<double>(b.points.size(0));
      break;
    }
  }
  torch::NoGradGuard no_grad;
  r.loss_x_sum = torch_ops::position_loss(x, b.x, s.norm).sum();
  r.loss_q_sum = torch_ops::orientation_loss(q, b.q, s.norm).sum();
  return r;
}

struct StepLosses {
  torch::Tensor loss;  // with graph: this rank's numerator over the global count
  // weighted-reprojection: this rank's share of L_g (its numerator over the global count), with
  // graph; the trainer adds share e^-s_g + s_g / ranks to `loss` (add_learned_reprojection).
  torch::Tensor loss_g_share;
  double value = 0, loss_x = 0, loss_q = 0, loss_reprojection = 0, points_used = 0;
  std::vector<int> nonfinite_ranks;  // data-parallel: the ranks whose loss was not finite
};

// The step's loss of one process (`poisoned`: TrainHooks::poison_iteration).
StepLosses single_process_loss(LossKind loss, const LocalLoss& l, bool poisoned) {
  StepLosses r;
  r.loss = l.numerator / std::max(1.0, l.count);
  r.value = poisoned ? std::numeric_limits<double>::quiet_NaN() : r.loss.item<double>();
  if (loss == LossKind::kReprojection) r.loss_reprojection = r.value;
  if (l.numerator_g.defined()) {
    r.loss_g_share = l.numerator_g / std::max(1.0, l.count_g);
    r.loss_reprojection = r.loss_g_share.item<double>();
  }
  r.loss_x = (l.loss_x_sum / l.images).item<double>();
  r.loss_q = (l.loss_q_sum / l.images).item<double>();
  r.points_used = l.points_total > 0 ? l.points_used / l.points_total : 0.0;
  return r;
}

// The step's loss over all ranks: one all-reduce of the terms (and of which ranks saw a
// non-finite loss, so that every rank stops at the same step).
StepLosses data_parallel_loss(LossKind loss, const LocalLoss& l, bool poisoned, Communicator& comm) {
  enum { kNumerator, kCount, kNumeratorG, kCountG, kLossX, kLossQ, kImages, kPointsUsed, kPointsTotal, kFlags };
  const int n = comm.world_size();
  torch::Tensor terms = torch::zeros({kFlags + n}, torch::kFloat64);
  {
    auto t = terms.accessor<double, 1>();
    t[kNumerator] = l.numerator.item<double>();
    t[kCount] = l.count;
    t[kNumeratorG] = l.numerator_g.defined() ? l.numerator_g.item<double>() : 0.0;
    t[kCountG] = l.count_g;
    t[kLossX] = l.loss_x_sum.item<double>();
    t[kLossQ] = l.loss_q_sum.item<double>();
    t[kImages] = l.images;
    t[kPointsUsed] = l.points_used;
    t[kPointsTotal] = l.points_total;
    t[kFlags + comm.rank()] = poisoned || !std::isfinite(t[kNumerator]) || !std::isfinite(t[kNumeratorG]) ? 1.0 : 0.0;
  }
  comm.all_reduce_sum(terms);
  auto t = terms.accessor<double, 1>();
  StepLosses r;
  const double count = std::max(1.0, t[kCount]);
  r.loss = l.numerator / count;
  r.value = t[kNumerator] / count;
  for (int k = 0; k < n; ++k) {
    if (t[kFlags + k] != 0) r.nonfinite_ranks.push_back(k);
  }
  if (!r.nonfinite_ranks.empty()) r.value = std::numeric_limits<double>::quiet_NaN();
  if (loss == LossKind::kReprojection) r.loss_reprojection = r.value;
  if (l.numerator_g.defined()) {
    const double count_g = std::max(1.0, t[kCountG]);
    r.loss_g_share = l.numerator_g / count_g;
    r.loss_reprojection = t[kNumeratorG] / count_g;
  }
  r.loss_x = t[kLossX] / t[kImages];
  r.loss_q = t[kLossQ] / t[kImages];
  r.points_used = t[kPointsTotal] > 0 ? t[kPointsUsed] / t[kPointsTotal] : 0.0;
  return r;
}

// weighted-reprojection: L_g e^-s_g + s_g added to the step's sigma terms. Each of `ranks`
// processes adds s_g / ranks, so the ranks' losses sum to the one-process loss.
void add_learned_reprojection(StepLosses& l, const torch::Tensor& s_g, int ranks) {
  const torch::Tensor s = s_g.to(l.loss_g_share.scalar_type());
  l.loss = l.loss + l.loss_g_share * torch::exp(-s) + s / static_cast<double>(ranks);
  const double sv = s_g.item<double>();
  if (std::isfinite(l.value)) l.value += l.loss_reprojection * std::exp(-sv) + sv;
}

// Running means between two log lines.
struct Window {
  std::int64_t steps = 0;
  double loss = 0, loss_x = 0, loss_q = 0, loss_reprojection = 0, points_used = 0;
  double allreduce_s = 0;  // data-parallel: the gradient all-reduces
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

}  // namespace

// Whether a stage trained: a reprojection stage still uses a fair share of the points (a
// network can "lower" the reprojection loss by looking away from the scene), and, when there
// are enough log lines to tell (6), its logged loss fell (from scratch: by 10 %). From scratch,
// a reprojection stage must also bring the position residual down by 10 %: its loss can fall
// while the pose does not (turning toward the points' centroid lowers the pixel error first),
// and a pose is what it is trained for. A reprojection fine-tune (from_init) must not leave the
// position residual higher than it found it: that too is not a finished fine-tune.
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
  if (reprojection && log.front().contains("loss_x")) {
    const double x_first = mean(0, "loss_x"), x_last = mean(tail, "loss_x");
    if (!from_init && !(x_last < 0.9 * x_first)) {
      why << "the loss fell but the position residual did not (mean L_x of the first logged tenth " << x_first
          << ", of the last " << x_last << ")";
    } else if (from_init && x_last > x_first) {
      why << "the fine-tune made the position residual worse (mean L_x of the first logged tenth " << x_first
          << ", of the last " << x_last << ")";
    }
  }
  return why.str();
}

namespace {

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
  // What the option table lets a resume change; the budget only when one is given.
  for (const TrainOption& o : train_option_table()) {
    if (o.resume_may_change && o.name != "iterations" && o.name != "epochs") o.set(stored, o.get(given));
  }
  if (given.iterations > 0 || given.epochs > 0) {
    stored.iterations = given.iterations;
    stored.epochs = given.epochs;
  }
  return stored;
}

// The settings every rank of a data-parallel run trains with. Rank 0 decides them as one
// process would (a resume reads its run directory); the others take rank 0's when resuming
// (their own run directory may not exist on their machine), else keep their own, which
// agree_on_settings then compares with rank 0's.
TrainSettings distributed_settings(const TrainSettings& given, bool resume, Communicator& comm) {
  TrainSettings mine = comm.rank() == 0 ? effective_settings(given, resume) : given;
  const nlohmann::json decided = {{"resume", resume}, {"settings", mine.to_json()}};
  const nlohmann::json rank0 = nlohmann::json::parse(comm.broadcast_bytes(comm.rank() == 0 ? decided.dump() : ""));
  if (comm.rank() == 0 || !resume || !rank0["resume"].get<bool>()) return mine;
  TrainSettings s = TrainSettings::from_json(rank0["settings"]);
  // This rank's own files, threads and device (rank 0's dataset path: the data it resumes on).
  for (const TrainOption& o : train_option_table()) {
    if (o.rank_local && o.name != "data") o.set(s, o.get(given));
  }
  return s;
}

// Throws on every rank when the ranks' settings differ in anything but where their files
// are and how many threads and which device they use, naming each difference.
void agree_on_settings(const TrainSettings& settings, bool resume, Communicator& comm) {
  nlohmann::json mine = settings.to_json();
  for (const TrainOption& o : train_option_table()) {
    if (o.rank_local) mine.erase(o.json_key());
  }
  mine["resume"] = resume;
  const std::vector<std::string> all = comm.all_gather_text(mine.dump());
  const nlohmann::json rank0 = nlohmann::json::parse(all[0]);
  std::ostringstream differences;
  std::size_t n = 0;
  for (int k = 1; k < comm.world_size(); ++k) {
    const nlohmann::json other = nlohmann::json::parse(all[static_cast<std::size_t>(k)]);
    for (const auto& [name, value] : rank0.items()) {
      const nlohmann::json theirs = other.contains(name) ? other[name] : nlohmann::json();
      if (theirs == value) continue;
      differences << (n++ > 0 ? "; " : "") << "rank " << k << " has " << name << " = " << theirs.dump()
                  << ", rank 0 " << value.dump();
    }
  }
  if (n > 0) {
    throw std::runtime_error("the ranks of this data-parallel run disagree: " + differences.str() +
                             " (start every rank with the same options and the same dataset)");
  }
}

// Intra-op threads when --threads is 0: all cores for one process; a rank of a data-parallel
// run takes OMP_NUM_THREADS (torchrun and `geomloss launch` set it) or its share of the cores.
int default_threads(const Communicator* comm) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (comm == nullptr) return cores;
  if (const char* omp = std::getenv("OMP_NUM_THREADS")) {
    const int n = std::atoi(omp);
    if (n > 0) return n;
  }
  return std::max(1, cores / std::max(1, comm->options().local_world_size));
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

// " on rank 1" / " on ranks 0, 1" for a data-parallel message, "" otherwise.
std::string ranks_named(const std::vector<int>& ranks) {
  if (ranks.empty()) return "";
  std::string s = ranks.size() == 1 ? " on rank " : " on ranks ";
  for (std::size_t i = 0; i < ranks.size(); ++i) s += (i > 0 ? ", " : "") + std::to_string(ranks[i]);
  return s;
}

// Batch norm layers in evaluation mode: they normalise with their running statistics and do
// not update them (TrainSettings::freeze_batch_norm).
void freeze_batch_norm(torch::nn::Module& model) {
  for (const auto& m : model.modules(/*include_self=*/false)) {
    if (dynamic_cast<torch::nn::BatchNorm2dImpl*>(m.get()) != nullptr) m->eval();
  }
}

// One run of train(): everything set up before the first step, then the stages.
class TrainingRun {
 public:
  // comm: this process's rank of a data-parallel run, or nullptr for one process.
  TrainingRun(TrainSettings settings, bool resume, const TrainHooks& hooks, Communicator* comm)
      : settings_(std::move(settings)), resume_(resume), hooks_(hooks), comm_(comm),
        lead_(comm == nullptr || comm->rank() == 0), run_dir_(settings_.out), checkpoints_(run_dir_ / "checkpoints"),
        latest_(checkpoints_ / "latest.pt") {
    validate(settings_);
    retain_freed_memory();
    torch::set_num_threads(settings_.threads > 0 ? settings_.threads : default_threads(comm_));
    device_ = pick_device(comm_ != nullptr && settings_.device == "cuda"
                              ? "cuda:" + std::to_string(comm_->options().local_rank)
                              : settings_.device);
    stages_ = settings_.two_step ? std::vector<LossKind>{LossKind::kSigma, LossKind::kReprojection}
                                 : std::vector<LossKind>{settings_.loss};
    make_loader();
    if (comm_) agree_on_settings(settings_, resume_, *comm_);
    torch::manual_seed(settings_.seed);
    model_ = PoseNet(parse_backbone(settings_.backbone));
    weighting_ = torch_ops::HomoscedasticWeighting(
        torch_ops::HomoscedasticWeightingOptions{settings_.s_x_init, settings_.s_q_init, settings_.norm});
    s_g_ = torch::full({}, std::isnan(settings_.s_g_init) ? 0.0 : settings_.s_g_init, torch::kFloat32).requires_grad_(true);
    s_g_set_ = !std::isnan(settings_.s_g_init);
    settings_json_ = settings_.to_json().dump();
    if (resume_) {
      locate_resume_point();
    } else if (lead_) {
      std::filesystem::create_directories(checkpoints_);
      initialise_weights();
      detail::write_json_file(run_dir_ / "settings.json", settings_.to_json());
    }
    if (comm_) {
      // Every rank starts from rank 0's weights (its --pretrained and --init files), and
      // draws its own dropout masks from there on.
      if (!resume_) {
        broadcast_from_rank0(*comm_, state_tensors());
        // Rank 0 alone read --init: whether it found an s_g there decides for every rank.
        s_g_set_ = rank0_decides(s_g_set_);
      }
      if (!lead_) {
        torch::manual_seed(util::splitmix64(settings_.seed ^ util::splitmix64(static_cast<std::uint64_t>(comm_->rank()) +
                                                                               static_cast<std::uint64_t>(start_iteration_))));
      }
    }
    model_->place(device_);
    if (lead_) log_ = std::make_unique<detail::JsonlLog>(run_dir_ / "log.jsonl", resume_ ? start_iteration_ : -1);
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
      if (lead_) {
        std::filesystem::copy_file(latest_, result.final_checkpoint, std::filesystem::copy_options::overwrite_existing);
      }
    }
    if (lead_) write_summary(result);
    return result;
  }

 private:
  // Notes come from rank 0 only: the other ranks would repeat them.
  void note(const std::string& m) const {
    if (hooks_.message && lead_) hooks_.message(m);
  }

  // What rank 0 broadcasts to start every rank alike: the weights, the batch norm statistics
  // and the log variances.
  std::vector<torch::Tensor> state_tensors() const {
    std::vector<torch::Tensor> t = model_->parameters();
    for (const auto& b : model_->buffers()) t.push_back(b);
    t.push_back(weighting_->s_x);
    t.push_back(weighting_->s_q);
    t.push_back(s_g_);
    return t;
  }

  // Rank 0's decision (a stopping rule that reads rank 0's log) on every rank.
  bool rank0_decides(bool decision) const {
    if (!comm_) return decision;
    std::vector<torch::Tensor> flag{torch::tensor({decision ? 1 : 0}, torch::kInt32)};
    comm_->broadcast(flag);
    return flag[0].item<int>() != 0;
  }

  // checkpoints/latest.pt into the model (and the optimiser): from the file, or for a
  // data-parallel run from the bytes rank 0 read and broadcast (locate_resume_point).
  CheckpointState load_latest(torch::optim::Optimizer* optimizer, bool restore_rng) {
    if (comm_) return load_checkpoint_bytes(latest_bytes_, latest_.string(), *model_, optimizer, restore_rng);
    return load_checkpoint(latest_, *model_, optimizer, restore_rng);
  }

  void make_loader() {
    const datasets::Dataset dataset = datasets::read_dataset(settings_.data);
    fingerprint_ = datasets::dataset_fingerprint(dataset);
    if (resume_) check_same_dataset(settings_, settings_.dataset_fingerprint, fingerprint_, "the run " + run_dir_.string());
    settings_.dataset_fingerprint = fingerprint_;
    SampleOptions sample_options;
    sample_options.with_points = std::any_of(stages_.begin(), stages_.end(), uses_points);
    sample_options.max_points_per_image = settings_.points_per_image;
    sample_options.seed = settings_.seed;
    auto samples = make_samples(dataset, "train", sample_options);
    if (static_cast<std::size_t>(settings_.batch) > samples.size()) {
      note("batch " + std::to_string(settings_.batch) + " is more than the " + std::to_string(samples.size()) +
           " training images: using batch " + std::to_string(samples.size()));
      settings_.batch = static_cast<int>(samples.size());
    }
    if (comm_ && settings_.batch < comm_->world_size()) {
      throw std::invalid_argument("--batch " + std::to_string(settings_.batch) + " is the global batch of " +
                                  std::to_string(comm_->world_size()) +
                                  " ranks: it must be at least the number of ranks");
    }
    LoaderOptions lo;
    lo.batch = settings_.batch;
    if (comm_) {
      lo.shard = comm_->rank();
      lo.shards = comm_->world_size();
    }
    lo.resize = settings_.resize;
    lo.crop = settings_.crop;
    lo.random_crop = true;
    lo.shuffle = true;
    lo.color_jitter = settings_.color_jitter;
    lo.seed = settings_.seed;
    lo.workers = settings_.workers;
    lo.cache_mib = settings_.cache_mib;
    lo.identity_intrinsics = settings_.identity_intrinsics;
    lo.reprojection = reprojection_points_of(settings_);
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
    if (lead_ && !std::filesystem::exists(latest_)) {
      throw std::runtime_error(latest_.string() + ": no checkpoint to resume from");
    }
    if (comm_) {
      std::string bytes;
      if (lead_) {
        std::ifstream in(latest_, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (!in) throw std::runtime_error(latest_.string() + ": cannot read");
      }
      latest_bytes_ = comm_->broadcast_bytes(bytes);
    }
    const CheckpointState st = load_latest(nullptr, true);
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
    if (std::isnan(settings_.s_g_init)) restore_s_g(st);  // a given --s-g-init wins over the init run's
    note("initialised from " + file.string() + " (iteration " + std::to_string(st.iteration) + ")");
  }

  // The log line of the steps since the last one.
  nlohmann::json log_entry(LossKind loss, std::int64_t finished, const Window& window, double lr) const {
    const double secs = std::chrono::duration<double>(Clock::now() - window.start).count();
    const double n = static_cast<double>(window.steps);
    const double images_per_s = secs > 0 ? n * settings_.batch / secs : 0.0;  // of the global batch
    nlohmann::json e = {{"iteration", finished},
                        {"loss", window.loss / n},
                        {"loss_x", window.loss_x / n},
                        {"loss_q", window.loss_q / n},
                        {"lr", lr},
                        {"images_per_s", images_per_s}};
    if (comm_) {
      e["world_size"] = comm_->world_size();
      e["images_per_s_per_rank"] = images_per_s / comm_->world_size();
      e["allreduce_ms"] = 1000 * window.allreduce_s / n;
      e["allreduce_bytes"] = allreduce_bytes_;
    }
    if (uses_points(loss)) {
      e["loss_reprojection"] = window.loss_reprojection / n;
      e["points_used"] = window.points_used / n;
    }
    if (learns_weighting(loss)) {
      e["s_x"] = weighting_->s_x.item<double>();
      e["s_q"] = weighting_->s_q.item<double>();
    }
    if (loss == LossKind::kWeightedReprojection) e["s_g"] = s_g_.item<double>();
    if (settings_.two_step) e["stage"] = loss_name(loss);
    return e;
  }

  void report_progress(LossKind loss, std::int64_t finished, const nlohmann::json& e) const {
    if (!hooks_.progress) return;
    TrainProgress p;
    p.stage = loss_name(loss);
    p.iteration = finished;
    p.total = total_iterations_;
    p.loss = e["loss"].get<double>();
    p.has_s = learns_weighting(loss);
    p.s_x = weighting_->s_x.item<double>();
    p.s_q = weighting_->s_q.item<double>();
    p.images_per_s = e["images_per_s"].get<double>();
    const double rate = p.images_per_s / settings_.batch;  // iterations per second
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
      const CheckpointState st = load_latest(&optimizer, true);
      model_->place(device_);  // loading replaced the parameters' data, layout included
      torch::NoGradGuard no_grad;
      weighting_->s_x.fill_(st.s_x);
      weighting_->s_q.fill_(st.s_q);
      restore_s_g(st);
      it = st.iteration;
    }
    // Over every parameter Adam steps (s_x and s_q included in a sigma stage).
    std::unique_ptr<GradientReducer> reducer;
    if (comm_) {
      std::vector<torch::Tensor> stepped;
      for (const auto& group : optimizer.param_groups()) {
        for (const auto& p : group.params()) stepped.push_back(p);
      }
      reducer = std::make_unique<GradientReducer>(*comm_, stepped);
      allreduce_bytes_ = reducer->bytes_per_step();
    }
    auto save = [&](const std::filesystem::path& file, std::int64_t iteration) {
      if (!lead_) return;
      save_checkpoint(file, *model_, &optimizer,
                      {iteration, static_cast<std::int64_t>(si), settings_json_, weighting_->s_x.item<double>(),
                       weighting_->s_q.item<double>(),
                       s_g_set_ ? s_g_.item<double>() : std::numeric_limits<double>::quiet_NaN()});
    };
    StageResult stage;
    stage.loss = loss_name(loss);
    // Rank 0's log only: the other ranks have no run directory to read.
    std::vector<nlohmann::json> stage_log =
        log_ ? log_->entries_of_stage(stage.loss, stage_begin) : std::vector<nlohmann::json>{};
    const bool from_init = si > 0 || !settings_.init.empty() || !settings_.pretrained.empty();
    const auto stage_start = Clock::now();
    const std::int64_t stage_first = it;
    PlateauTest plateau(settings_.min_improvement);
    for (const nlohmann::json& e : stage_log) plateau.add(e["iteration"].get<std::int64_t>(), e["loss"].get<double>());
    bool converged_early = false;
    Window window;
    model_->train();
    if (settings_.freeze_batch_norm) freeze_batch_norm(*model_);
    // --lr-drop: the network's rate from this iteration of the stage on is a tenth of --lr.
    const std::int64_t drop_at =
        stage_end - static_cast<std::int64_t>(std::llround(settings_.lr_drop * static_cast<double>(stage_end - stage_begin)));
    double network_lr = settings_.lr;
    for (; it < stage_end; ++it) {
      network_lr = it >= drop_at ? 0.1 * settings_.lr : settings_.lr;
      static_cast<torch::optim::AdamOptions&>(optimizer.param_groups()[0].options()).lr(network_lr);
      const Batch b = loader_->get(it);
      // As DistributedDataParallel's broadcast_buffers: rank 0's running statistics.
      if (comm_) broadcast_from_rank0(*comm_, model_->buffers());
      const PoseOutput out = model_->forward(b.images.to(device_));
      const LocalLoss local = local_loss(loss, settings_, loader_->options().reprojection, out, b, weighting_);
      const bool poisoned = hooks_.poison_iteration == it + 1;
      StepLosses l = comm_ ? data_parallel_loss(loss, local, poisoned, *comm_) : single_process_loss(loss, local, poisoned);
      if (loss == LossKind::kWeightedReprojection) {
        if (!s_g_set_ && std::isfinite(l.loss_reprojection)) {
          // Where L_g e^-s_g + s_g is smallest for the first batch (the same on every rank: the
          // global L_g); logged so the run says what it started from.
          torch::NoGradGuard no_grad;
          s_g_.fill_(std::log(std::max(l.loss_reprojection, 1e-12)));
          s_g_set_ = true;
          note("s_g starts at " + std::to_string(s_g_.item<double>()) + ", the log of the first batch's L_g");
        }
        add_learned_reprojection(l, s_g_, comm_ ? comm_->world_size() : 1);
      }
      if (!std::isfinite(l.value)) {
        stage.status = RunStatus::kDiverged;
        stage.message = "the " + stage.loss + " loss became " + std::to_string(l.value) + " at iteration " +
                        std::to_string(it + 1) + ranks_named(l.nonfinite_ranks) + "; the last good checkpoint is " +
                        latest_.string();
        note(stage.message);
        break;
      }
      optimizer.zero_grad();
      l.loss.backward();
      if (reducer) {
        reducer->all_reduce();
        window.allreduce_s += reducer->last_seconds();
      }
      optimizer.step();
      window.add(l);
      ++done_here_;
      const std::int64_t finished = it + 1;
      if (finished % settings_.log_every == 0 || finished == stage_end) {
        const nlohmann::json e = log_entry(loss, finished, window, network_lr);
        if (log_) log_->append(e);
        stage_log.push_back(e);
        report_progress(loss, finished, e);
        window = Window{};
        plateau.add(finished, e["loss"].get<double>());
        converged_early = rank0_decides(settings_.until_converged && finished < stage_end &&
                                        plateau.plateaued(finished, settings_.patience));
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
      std::string problem = convergence_problem(stage_log, from_init, uses_points(loss));
      // Only rank 0 has the log lines of a resumed run's earlier steps: its verdict counts.
      if (rank0_decides(!problem.empty()) && problem.empty()) problem = "rank 0 found that the stage did not converge";
      if (!problem.empty()) {
        stage.message = problem;
        stage.status = RunStatus::kNotConverged;
        note("the " + stage.loss + " stage did not converge: " + stage.message);
      }
      if (settings_.two_step && si + 1 < stages_.size() && lead_) {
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
    const bool with_s = learns_weighting(loss);
    const bool separate = with_s && settings_.s_lr > 0 && settings_.s_lr != settings_.lr;
    std::vector<torch::Tensor> log_variances;
    if (with_s) log_variances = {weighting_->s_x, weighting_->s_q};
    if (loss == LossKind::kWeightedReprojection) log_variances.push_back(s_g_);
    if (!separate) params.insert(params.end(), log_variances.begin(), log_variances.end());
    torch::optim::Adam optimizer(params, torch::optim::AdamOptions(settings_.lr));
    if (separate) {
      optimizer.add_param_group(
          torch::optim::OptimizerParamGroup(log_variances, std::make_unique<torch::optim::AdamOptions>(settings_.s_lr)));
    }
    return optimizer;
  }

  // s_g from a checkpoint that has one (a weighted-reprojection run); otherwise it is set as
  // for a new run.
  void restore_s_g(const CheckpointState& st) {
    if (std::isnan(st.s_g)) return;
    torch::NoGradGuard no_grad;
    s_g_.fill_(st.s_g);
    s_g_set_ = true;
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
    if (comm_) summary["world_size"] = comm_->world_size();
    detail::write_json_file(run_dir_ / "summary.json", summary);
  }

  TrainSettings settings_;
  const bool resume_;
  const TrainHooks& hooks_;
  Communicator* const comm_;  // nullptr: one process
  const bool lead_;           // rank 0 (or the only process): writes RUN_DIR
  const std::filesystem::path run_dir_, checkpoints_, latest_;
  torch::Device device_ = torch::kCPU;
  std::vector<LossKind> stages_;
  std::unique_ptr<BatchLoader> loader_;
  std::int64_t per_epoch_ = 0, total_iterations_ = 0;
  std::vector<std::int64_t> stage_begin_;  // stage si runs [stage_begin_[si], stage_begin_[si + 1])
  std::string fingerprint_;                // of the dataset this run trains on
  PoseNet model_{nullptr};
  torch_ops::HomoscedasticWeighting weighting_{nullptr};
  torch::Tensor s_g_;     // weighted-reprojection's log variance of L_g (0-dim, float32)
  bool s_g_set_ = false;  // false until --s-g-init, a checkpoint or the first batch sets it
  std::string settings_json_;
  std::int64_t start_iteration_ = 0;
  std::size_t start_stage_ = 0;
  std::unique_ptr<detail::JsonlLog> log_;
  std::int64_t done_here_ = 0;  // steps this process ran (hooks_.stop_after)
  std::string latest_bytes_;    // data-parallel resume: rank 0's checkpoints/latest.pt
  std::size_t allreduce_bytes_ = 0;
};

}  // namespace

TrainResult train(TrainSettings settings, bool resume, const TrainHooks& hooks, const DistributedOptions& dist) {
  if (!dist.distributed()) return TrainingRun(effective_settings(settings, resume), resume, hooks, nullptr).run();
  const std::unique_ptr<Communicator> comm = Communicator::join(dist);
  try {
    TrainResult result = TrainingRun(distributed_settings(settings, resume, *comm), resume, hooks, comm.get()).run();
    // A rank stopped by TrainHooks::stop_after leaves as a killed one would.
    if (result.status != RunStatus::kStopped) comm->finish();
    return result;
  } catch (const DistributedError& e) {
    // Another rank's failure, already named; rank 0 wrote its checkpoints atomically.
    throw DistributedError(std::string(e.what()) + "; the last checkpoint is " +
                               (settings.out / "checkpoints" / "latest.pt").string() +
                               ": start the ranks again with --resume to continue",
                           e.lost_rank());
  } catch (const std::exception& e) {
    comm->announce_failure(e.what());
    throw;
  }
}

}  // namespace geomloss::trainers
