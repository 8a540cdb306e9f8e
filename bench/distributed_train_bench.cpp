// Data-parallel training on one machine: the same `geomloss train` run as 1 process x 2
// threads against 2 ranks x 1 thread (`geomloss launch --nproc 2 --threads-per-proc 1`), in
// one bench run, interleaved per case, with the same global batch, data, seed and loader
// threads in all (2 workers for the one process, 1 per rank).
//
//   BM_Train/<case>/1x2    geomloss train --threads 2 --workers 2
//   BM_Train/<case>/2x1    geomloss launch --nproc 2 --threads-per-proc 1 train --workers 1
//
// Cases: the compact network at batch 64, and GoogLeNet at batch 16 and 32, all at 224.
// GoogLeNet twice because LibTorch 1.13 runs a 1x1 convolution of fewer than 16 images on one
// thread with its native kernel instead of oneDNN's (ConvParams::use_mkldnn in ATen's
// Convolution.cpp), several times slower per image: a rank of batch 16 / 2 meets that, a
// rank of 32 / 2 does not.
// images_per_s is the mean of a run's log.jsonl lines after its first epoch (the resized-image
// cache then warm), and the time column one step at that rate. The 2-rank cases add
// allreduce_ms (the gradient all-reduce per step, summed over its buckets, on rank 0) and
// allreduce_MB (the gradient bytes each step hands to it); load_avg is the 1-minute load
// average when the case ends. At the end: 2x1 / 1x2 per case.
// Images: bench/street_images.h. --quick: a short smoke run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_support.h"
#include "geomloss/util/subprocess.h"
#include "street_images.h"

namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name;  // compact_b64, ...
  std::string backbone;
  int batch = 0;
  int steps = 0;       // of the whole run, the first epoch untimed
  int quick_steps = 0;  // --quick
  bool two_ranks = false;
};

// 256 images: 4 steps per epoch at batch 64, 16 at batch 16, 8 at batch 32.
const Case kCases[] = {
    {"compact_b64", "compact", 64, 24, 8},
    {"googlenet_b16", "googlenet", 16, 24, 20},
    {"googlenet_b32", "googlenet", 32, 16, 12},
};

// The log lines of a run after its first epoch.
std::vector<nlohmann::json> steady_lines(const fs::path& run, int first_epoch_steps) {
  std::vector<nlohmann::json> out;
  std::ifstream in(run / "log.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    auto j = nlohmann::json::parse(line);
    if (j["iteration"].get<int>() > first_epoch_steps) out.push_back(std::move(j));
  }
  return out;
}

void BM_Train(benchmark::State& state, Case c) {
  const fs::path data = geomloss::bench::street_images("distributed_train_bench");
  const fs::path run = fs::temp_directory_path() / ("geomloss_distributed_bench_" + c.name + (c.two_ranks ? "_2x1" : "_1x2"));
  const int per_epoch = geomloss::bench::kStreetTrainImages / c.batch;
  const int log_every = std::max(1, per_epoch / 2);
  for (auto _ : state) {
    fs::remove_all(run);
    std::vector<std::string> argv = {GEOMLOSS_BINARY};
    if (c.two_ranks) argv.insert(argv.end(), {"launch", "--nproc", "2", "--threads-per-proc", "1"});
    argv.insert(argv.end(), {"train", "--data", data.string(), "--out", run.string(), "--loss", "beta", "--backbone",
                             c.backbone, "--batch", std::to_string(c.batch), "--iterations", std::to_string(c.steps),
                             "--log-every", std::to_string(log_every), "--checkpoint-every", "100000", "--quiet",
                             "--workers", c.two_ranks ? "1" : "2"});
    if (!c.two_ranks) argv.insert(argv.end(), {"--threads", "2"});
    geomloss::util::ProcessOptions po;
    po.output = run.string() + ".txt";
    const auto r = geomloss::util::run_process(argv, po);
    if (!r.exited() || r.exit_code != 0) {
      state.SkipWithError(("the run failed, see " + po.output.string()).c_str());
      return;
    }
    const auto lines = steady_lines(run, per_epoch);
    if (lines.empty()) {
      state.SkipWithError("no log line after the first epoch");
      return;
    }
    double images_per_s = 0, allreduce_ms = 0, allreduce_bytes = 0;
    for (const auto& l : lines) {
      images_per_s += l["images_per_s"].get<double>() / lines.size();
      if (c.two_ranks) {
        allreduce_ms += l["allreduce_ms"].get<double>() / lines.size();
        allreduce_bytes = l["allreduce_bytes"].get<double>();
      }
    }
    state.SetIterationTime(c.batch / images_per_s);
    state.counters["images_per_s"] = images_per_s;
    // The run's own processes make about 2; more means something else ran beside it.
    state.counters["load_avg"] = geomloss::bench::load_average();
    if (c.two_ranks) {
      state.counters["allreduce_ms"] = allreduce_ms;
      state.counters["allreduce_MB"] = allreduce_bytes / 1e6;
    }
  }
  fs::remove_all(run);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  std::printf("distributed_train_bench: load average %.2f at start\n", geomloss::bench::load_average());
  geomloss::bench::street_images("distributed_train_bench");  // render before any timing
  // Interleaved per case, so a change of the machine's load hits both sides of a ratio.
  for (Case c : kCases) {
    if (quick) c.steps = c.quick_steps;
    for (bool two : {false, true}) {
      c.two_ranks = two;
      benchmark::RegisterBenchmark(("BM_Train/" + c.name + (two ? "/2x1" : "/1x2")).c_str(), BM_Train, c)
          ->Iterations(1)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  geomloss::bench::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\nload average %.2f at the end\n", geomloss::bench::load_average());
  std::printf("training images per second, 224 x 224 crops, the same run as 1 process x 2 threads and 2 ranks x 1 thread:\n");
  for (const Case& c : kCases) {
    const std::string base = "BM_Train/" + c.name;
    const double one = reporter.counter(base + "/1x2", "images_per_s");
    const double two = reporter.counter(base + "/2x1", "images_per_s");
    if (one <= 0 || two <= 0) continue;
    std::printf("  %-14s 1 x 2 %8.2f   2 x 1 %8.2f   2x1 / 1x2 %5.2fx   all-reduce %.1f ms per step (%.2f MB)\n",
                c.name.c_str(), one, two, two / one, reporter.counter(base + "/2x1", "allreduce_ms"),
                reporter.counter(base + "/2x1", "allreduce_MB"));
  }
  return 0;
}
