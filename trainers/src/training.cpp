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
#include "geomloss/datasets/splits.h"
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
#include "convergence.h"
#include "run_files.h"
#include "run_settings.h"
#include "step_loss.h"

namespace geomloss::trainers {
namespace {

using Clock = std::chrono::steady_clock;

torch::Device pick_device(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (!torch::cuda::is_available()) {
    throw std::runtime_error("--device " + name + ": this LibTorch has no CUDA device (Debian's libtorch-dev is "
                             "CPU-only; build geomloss against a CUDA LibTorch to train on a GPU)");
  }
  return torch::Device(name);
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
    result.threads = torch::get_num_threads();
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
    datasets::require_split_photos(dataset, "train");  // before any work, naming images_dir and --images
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
