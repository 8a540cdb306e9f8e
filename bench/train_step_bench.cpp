// PoseNet training steps per second: the C++ trainer's step against the same network, batch,
// data and optimiser in Python PyTorch (bench/python/train_step.py), in one run, on the same
// images, with the same thread counts (2 intra-op threads, 2 loader workers).
//
//   BM_TrainStepCpp/compact            batch 64: BatchLoader::get, PoseNet forward, the beta
//   BM_TrainStepCpp/googlenet          loss (geomloss::torch_ops::beta_loss, l1, beta 500, and
//                                      the trainer's logged loss_x / loss_q), backward, Adam
//                                      (lr 1e-4) -- the step of trainers/src/training.cpp.
//                                      GoogLeNet at batch 16. The loader's resized-image cache
//                                      is warm (one epoch fetched before timing), as in every
//                                      epoch after the first of `geomloss train`.
//   BM_TrainStepCpp/compact/nocache    the same with cache_mib = 0: every image decoded and
//                                      resized each step, as the Python DataLoader does
//   BM_TrainStepPython/<backbone>      /usr/bin/python3 bench/python/train_step.py as a child
//                                      (DataLoader(num_workers=2), PIL, torchvision transforms);
//                                      its own timing of the steps after warm-up; the
//                                      speed ratio the trainer is held to is against
//                                      this script as a PyTorch user writes it (NCHW)
//   BM_TrainStepPython/<b>/tuned       the same script with what the C++ trainer adds to a
//                                      plain PyTorch loop: channels-last (--channels-last,
//                                      as PoseNetImpl::place) and glibc's heap kept
//                                      (MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_, as
//                                      trainers/memory.h): how much of the ratio is C++ itself
//   BM_LossBeta/<B>                    beta_loss forward + backward on one batch (with the
//                                      trainer's two logged terms)
//   BM_LossReprojection/<B>            reprojection_loss forward + backward, 512 points per
//                                      image (the batch's real visible points and crop K)
//
// Every case reports images_per_s (steps) or ms (losses); a time column of one step. At the end:
// C++ / Python per backbone and the loss ops as a share of the C++ step. Images: a rendered
// street, 256 training images at 320 x 240 (resize 256, crop 224), written once under
// /tmp/geomloss_train_step_bench (GEOMLOSS_BENCH_DIR=DIR elsewhere) and reused.
// --quick: one warm-up and two timed steps per case (a smoke run).
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support.h"
#include "street_images.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/image_preparation.h"
#include "geomloss/trainers/memory.h"
#include "geomloss/trainers/posenet.h"

namespace {

namespace fs = std::filesystem;
namespace gt = geomloss::trainers;
namespace ops = geomloss::torch_ops;
using Clock = std::chrono::steady_clock;

constexpr int kThreads = 2;     // intra-op threads, both sides
constexpr int kWorkers = 2;     // loader threads / DataLoader worker processes
constexpr double kLr = 1e-4;
constexpr double kBeta = 500;
// glibc's environment spelling of trainers/memory.h's retain_freed_memory().
constexpr const char* kRetainedHeapEnv = "MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=18446744073709551615 ";

// Warm-up and timed steps per case (a step of GoogLeNet at 16 takes about as long as one of
// the compact network at 64 on two cores).
struct Plan {
  int warmup = 2;
  int steps = 8;
  int googlenet_warmup = 1;
  int googlenet_steps = 5;
};
Plan plan;

struct Data {
  fs::path dir;
  fs::path labels_csv;  // for the Python side: path,x,y,z,qw,qx,qy,qz (make_samples' labels)
  std::vector<gt::PoseSample> samples;
  std::vector<gt::PoseSample> samples_with_points;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    out.dir = geomloss::bench::street_images("train_step_bench");
    const geomloss::datasets::Dataset dataset = geomloss::datasets::read_dataset(out.dir);
    out.samples = gt::make_samples(dataset, "train");
    gt::SampleOptions with_points;
    with_points.with_points = true;
    with_points.max_points_per_image = 512;
    out.samples_with_points = gt::make_samples(dataset, "train", with_points);
    out.labels_csv = out.dir / "train_step_labels.csv";
    std::ofstream csv(out.labels_csv);
    csv.precision(9);
    for (const auto& s : out.samples) {
      csv << s.path.string() << ',' << s.centre[0] << ',' << s.centre[1] << ',' << s.centre[2] << ','
          << s.q[0] << ',' << s.q[1] << ',' << s.q[2] << ',' << s.q[3] << '\n';
    }
    if (!csv) throw std::runtime_error(out.labels_csv.string() + ": cannot write the labels");
    return out;
  }();
  return d;
}

struct StepConfig {
  gt::Backbone backbone;
  int batch;
  bool cache;
  // The Python twin with what the C++ trainer does beyond a plain PyTorch script: channels-last
  // (--channels-last) and glibc's heap kept (the environment equivalent of memory.h).
  bool python_tuned = false;
};

int warmup_of(gt::Backbone b) { return b == gt::Backbone::kGoogLeNet ? plan.googlenet_warmup : plan.warmup; }
int steps_of(gt::Backbone b) { return b == gt::Backbone::kGoogLeNet ? plan.googlenet_steps : plan.steps; }

// Seconds spent in each part of the steps (waiting for the loader's batch, forward, the loss
// ops with the logged terms, backward, Adam), to see where a step's time goes.
struct Phases {
  double data = 0, forward = 0, loss = 0, backward = 0, adam = 0;
};

// One training step as trainers/src/training.cpp runs it for --loss beta on the CPU.
double train_step(gt::BatchLoader& loader, gt::PoseNet& model, torch::optim::Adam& optimizer,
                  std::int64_t iteration, Phases& phases) {
  auto t = Clock::now();
  auto lap = [&t](double& into) {
    const auto now = Clock::now();
    into += std::chrono::duration<double>(now - t).count();
    t = now;
  };
  const gt::Batch b = loader.get(iteration);
  lap(phases.data);
  const gt::PoseOutput out = model->forward(b.images);
  lap(phases.forward);
  const torch::Tensor loss = ops::beta_loss(out.x, out.q, b.x, b.q, kBeta, "l1").mean();
  const double value = loss.item<double>();
  {
    torch::NoGradGuard no_grad;  // the trainer logs both terms every step
    benchmark::DoNotOptimize(ops::position_loss(out.x, b.x, "l1").mean().item<double>());
    benchmark::DoNotOptimize(ops::orientation_loss(out.q, b.q, "l1").mean().item<double>());
  }
  if (!std::isfinite(value)) throw std::runtime_error("loss became " + std::to_string(value));
  lap(phases.loss);
  optimizer.zero_grad();
  loss.backward();
  lap(phases.backward);
  optimizer.step();
  lap(phases.adam);
  return value;
}

void BM_TrainStepCpp(benchmark::State& state, StepConfig config) {
  const Data& d = data();
  gt::LoaderOptions lo;
  lo.batch = config.batch;
  lo.workers = kWorkers;
  lo.seed = 1;
  lo.cache_mib = config.cache ? 2048 : 0;
  gt::BatchLoader loader(d.samples, lo);
  std::int64_t it = 0;
  if (config.cache) {
    // Steady state after the first epoch: every resized image is in the cache.
    for (; it < loader.batches_per_epoch(); ++it) benchmark::DoNotOptimize(loader.get(it).images.data_ptr());
  }
  torch::manual_seed(1);
  gt::PoseNet model(config.backbone);
  model->place(torch::kCPU);  // as the trainer: channels-last on the CPU
  model->train();
  torch::optim::Adam optimizer(model->parameters(), torch::optim::AdamOptions(kLr));
  Phases warm, p;
  for (int i = 0; i < warmup_of(config.backbone); ++i) train_step(loader, model, optimizer, it++, warm);
  for (auto _ : state) benchmark::DoNotOptimize(train_step(loader, model, optimizer, it++, p));
  const double n = static_cast<double>(state.iterations());
  const double seconds = p.data + p.forward + p.loss + p.backward + p.adam;
  state.counters["images_per_s"] = n * config.batch / seconds;
  state.counters["batch"] = config.batch;
  state.counters["data_ms"] = 1e3 * p.data / n;
  state.counters["forward_ms"] = 1e3 * p.forward / n;
  state.counters["loss_ms"] = 1e3 * p.loss / n;
  state.counters["backward_ms"] = 1e3 * p.backward / n;
  state.counters["adam_ms"] = 1e3 * p.adam / n;
}

long long parameter_count(gt::Backbone backbone) {
  long long n = 0;
  for (const auto& p : gt::PoseNet(backbone)->parameters()) n += p.numel();
  return n;
}

// Runs the Python twin and reports its own step timing (one benchmark iteration whose manual
// time is the child's mean step time, so the time column reads as the C++ cases').
void BM_TrainStepPython(benchmark::State& state, StepConfig config) {
  const Data& d = data();
  const std::string name = gt::backbone_name(config.backbone);
  const std::string command = std::string(config.python_tuned ? kRetainedHeapEnv : "") + GEOMLOSS_PYTHON + " " + GEOMLOSS_TRAIN_STEP_PY +
                              " --labels '" + d.labels_csv.string() + "' --backbone " + name +
                              " --batch " + std::to_string(config.batch) + " --warmup " +
                              std::to_string(warmup_of(config.backbone)) + " --steps " +
                              std::to_string(steps_of(config.backbone)) + " --threads " +
                              std::to_string(kThreads) + " --workers " + std::to_string(kWorkers) +
                              (config.python_tuned ? " --channels-last" : "");
  for (auto _ : state) {
    FILE* child = ::popen(command.c_str(), "r");
    if (!child) {
      state.SkipWithError("cannot start /usr/bin/python3");
      return;
    }
    std::string output;
    char buf[512];
    while (std::fgets(buf, sizeof buf, child)) output += buf;
    const int status = ::pclose(child);
    double ips = 0, step_s = 0;
    long long parameters = 0;
    const auto at = output.find("images_per_s=");
    const auto at_params = output.find("parameters=");
    if (status != 0 || at == std::string::npos || at_params == std::string::npos ||
        std::sscanf(output.c_str() + at, "images_per_s=%lf step_s=%lf", &ips, &step_s) != 2 ||
        std::sscanf(output.c_str() + at_params, "parameters=%lld", &parameters) != 1) {
      state.SkipWithError(("train_step.py failed (status " + std::to_string(status) + "): " + output).c_str());
      return;
    }
    // The twin must be the same network: at least its parameter count.
    if (parameters != parameter_count(config.backbone)) {
      state.SkipWithError(("train_step.py's " + name + " has " + std::to_string(parameters) +
                           " parameters, the C++ PoseNet " + std::to_string(parameter_count(config.backbone)))
                              .c_str());
      return;
    }
    state.SetIterationTime(step_s);
    state.counters["images_per_s"] = ips;
    state.counters["batch"] = config.batch;
    for (const char* phase : {"data_ms", "forward_ms", "loss_ms", "backward_ms", "adam_ms"}) {
      const auto pos = output.find(std::string(phase) + "=");
      double ms = 0;
      if (pos != std::string::npos && std::sscanf(output.c_str() + pos + std::strlen(phase) + 1, "%lf", &ms) == 1) {
        state.counters[phase] = ms;
      }
    }
  }
}

struct LossInputs {
  torch::Tensor x_pred, q_pred;  // leaves with gradients, a few cm and ~1 degree off the labels
  gt::Batch batch;
};

LossInputs loss_inputs(int batch) {
  gt::LoaderOptions lo;
  lo.batch = batch;
  lo.workers = 1;
  lo.cache_mib = 0;
  gt::BatchLoader loader(data().samples_with_points, lo);
  LossInputs in;
  in.batch = loader.get(0);
  torch::manual_seed(7);
  torch::NoGradGuard no_grad;
  in.x_pred = (in.batch.x + 0.05 * torch::randn_like(in.batch.x)).set_requires_grad(true);
  in.q_pred = (in.batch.q + 0.01 * torch::randn_like(in.batch.q)).set_requires_grad(true);
  return in;
}

void BM_LossBeta(benchmark::State& state) {
  const LossInputs in = loss_inputs(static_cast<int>(state.range(0)));
  const gt::Batch& b = in.batch;
  for (auto _ : state) {
    const auto loss = ops::beta_loss(in.x_pred, in.q_pred, b.x, b.q, kBeta, "l1").mean();
    benchmark::DoNotOptimize(loss.item<double>());
    {
      torch::NoGradGuard no_grad;
      benchmark::DoNotOptimize(ops::position_loss(in.x_pred, b.x, "l1").mean().item<double>());
      benchmark::DoNotOptimize(ops::orientation_loss(in.q_pred, b.q, "l1").mean().item<double>());
    }
    auto grads = torch::autograd::grad({loss}, {in.x_pred, in.q_pred});
    benchmark::DoNotOptimize(grads[0].data_ptr());
  }
}

void BM_LossReprojection(benchmark::State& state) {
  const LossInputs in = loss_inputs(static_cast<int>(state.range(0)));
  const gt::Batch& b = in.batch;
  for (auto _ : state) {
    auto [per_image, count] = ops::reprojection_loss(in.x_pred, in.q_pred, b.x, b.q, b.points, b.offsets,
                                                     b.intrinsics, b.image_bounds, "l1", 0.0);
    // As the trainer: the mean over images that use a point, its value and the points used.
    const auto loss = per_image.sum() / (count > 0).sum().clamp_min(1).to(per_image.dtype());
    benchmark::DoNotOptimize(loss.item<double>());
    benchmark::DoNotOptimize(count.sum().item<double>());
    auto grads = torch::autograd::grad({loss}, {in.x_pred, in.q_pred});
    benchmark::DoNotOptimize(grads[0].data_ptr());
  }
  state.counters["points"] = static_cast<double>(b.points.size(0));
}

void register_benchmarks() {
  const StepConfig compact{gt::Backbone::kCompact, 64, true};
  const StepConfig compact_nocache{gt::Backbone::kCompact, 64, false};
  const StepConfig googlenet{gt::Backbone::kGoogLeNet, 16, true};
  const StepConfig compact_tuned{gt::Backbone::kCompact, 64, true, true};
  const StepConfig googlenet_tuned{gt::Backbone::kGoogLeNet, 16, true, true};
  // Interleaved C++ / Python, so a change of the machine's load hits both sides of a ratio.
  benchmark::RegisterBenchmark("BM_TrainStepCpp/compact", BM_TrainStepCpp, compact)
      ->Iterations(plan.steps)->UseRealTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepPython/compact", BM_TrainStepPython, compact)
      ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepPython/compact/tuned", BM_TrainStepPython, compact_tuned)
      ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepCpp/compact/nocache", BM_TrainStepCpp, compact_nocache)
      ->Iterations(plan.steps)->UseRealTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepCpp/googlenet", BM_TrainStepCpp, googlenet)
      ->Iterations(plan.googlenet_steps)->UseRealTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepPython/googlenet", BM_TrainStepPython, googlenet)
      ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_TrainStepPython/googlenet/tuned", BM_TrainStepPython, googlenet_tuned)
      ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
  for (int batch : {64, 16}) {
    benchmark::RegisterBenchmark("BM_LossBeta", BM_LossBeta)->Arg(batch)->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_LossReprojection", BM_LossReprojection)->Arg(batch)->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      plan = {1, 2, 1, 2};
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  gt::retain_freed_memory();  // as `geomloss train` (trainers/memory.h); not in the Python child
  torch::set_num_threads(kThreads);
  std::printf("train_step_bench: torch threads %d, loader workers %d, load average %.2f at start\n",
              torch::get_num_threads(), kWorkers, geomloss::bench::load_average());
  data();  // render / read the images before any timing
  register_benchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  geomloss::bench::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  auto get = [](const std::map<std::string, double>& m, const std::string& k) {
    auto it = m.find(k);
    return it == m.end() ? 0.0 : it->second;
  };
  std::printf("\nload average %.2f at the end\n", geomloss::bench::load_average());
  std::printf("training images per second, 224 x 224 crops, %d threads, %d loader workers:\n", kThreads,
              kWorkers);
  for (const char* name : {"compact", "googlenet"}) {
    const double cpp = reporter.counter(std::string("BM_TrainStepCpp/") + name, "images_per_s");
    const double py = reporter.counter(std::string("BM_TrainStepPython/") + name, "images_per_s");
    const double nocache = reporter.counter(std::string("BM_TrainStepCpp/") + name + "/nocache", "images_per_s");
    if (cpp > 0 || py > 0) {
      std::printf("  %-10s C++ %8.2f   Python %8.2f   C++ / Python %5.2fx", name, cpp, py, py > 0 ? cpp / py : 0.0);
      if (nocache > 0 && py > 0) std::printf("   (C++ without the image cache %.2f, %.2fx)", nocache, nocache / py);
      std::printf("\n");
      const double tuned = reporter.counter(std::string("BM_TrainStepPython/") + name + "/tuned", "images_per_s");
      if (tuned > 0) {
        std::printf("  %-10s Python with channels-last and the kept heap %8.2f   C++ / it %5.2fx\n", "", tuned,
                    cpp / tuned);
      }
    }
  }
  std::printf("loss ops (forward + backward) as a share of the C++ step:\n");
  const struct {
    const char* backbone;
    int batch;
  } shares[] = {{"compact", 64}, {"googlenet", 16}};
  for (const auto& s : shares) {
    const double step = get(reporter.seconds, std::string("BM_TrainStepCpp/") + s.backbone);
    const double beta = get(reporter.seconds, "BM_LossBeta/" + std::to_string(s.batch));
    const double reproj = get(reporter.seconds, "BM_LossReprojection/" + std::to_string(s.batch));
    if (step > 0 && (beta > 0 || reproj > 0)) {
      std::printf("  %-10s batch %2d, step %8.1f ms: beta %.3f ms (%.3f %%), reprojection 512 pts/image %.3f ms (%.3f %%)\n",
                  s.backbone, s.batch, step * 1e3, beta * 1e3, 100 * beta / step, reproj * 1e3,
                  100 * reproj / step);
    }
  }
  return 0;
}
