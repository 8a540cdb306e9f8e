// Data-parallel training on one machine: the same `geomloss train` run as 1 process x 2
// threads against 2 ranks x 1 thread (`geomloss launch --nproc 2 --threads-per-proc 1`), in
// one bench run, interleaved per network, with the same global batch, data, seed and loader
// threads in all (2 workers for the one process, 1 per rank).
//
//   BM_Train/<backbone>/1x2    geomloss train --threads 2 --workers 2
//   BM_Train/<backbone>/2x1    geomloss launch --nproc 2 --threads-per-proc 1 train --workers 1
//
// Each case is one training run of the compact network (batch 64) or GoogLeNet (batch 16) at
// 224; images_per_s is the mean of its log.jsonl lines after the first epoch (the resized-image
// cache then warm), and the time column one step at that rate. The 2-rank cases add
// allreduce_ms (the gradient all-reduce per step, summed over its buckets, on rank 0) and
// allreduce_MB (the gradient bytes each step hands to it). At the end: 2x1 / 1x2 per
// network. Images: bench/street_images.h. --quick: a short smoke run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_support.h"
#include "geomloss/util/subprocess.h"
#include "street_images.h"

namespace {

namespace fs = std::filesystem;

struct Plan {
  int compact_steps = 32;    // 4 steps per epoch at batch 64: 8 epochs, 7 of them timed
  int googlenet_steps = 32;  // 16 steps per epoch at batch 16: 2 epochs, 1 timed
};
Plan plan;

struct Case {
  std::string backbone;
  int batch = 0;
  int steps = 0;
  bool two_ranks = false;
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
  const fs::path run = fs::temp_directory_path() / ("geomloss_distributed_bench_" + c.backbone + (c.two_ranks ? "_2x1" : "_1x2"));
  const int per_epoch = geomloss::bench::kStreetTrainImages / c.batch;
  const int log_every = c.batch == 64 ? 4 : 8;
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
    if (c.two_ranks) {
      state.counters["allreduce_ms"] = allreduce_ms;
      state.counters["allreduce_MB"] = allreduce_bytes / 1e6;
    }
  }
  fs::remove_all(run);
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      plan = {8, 24};
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      break;
    }
  }
  std::printf("distributed_train_bench: load average %.2f at start\n", geomloss::bench::load_average());
  geomloss::bench::street_images("distributed_train_bench");  // render before any timing
  // Interleaved per network, so a change of the machine's load hits both sides of a ratio.
  for (const auto& [backbone, batch, steps] : {std::tuple<const char*, int, int>{"compact", 64, plan.compact_steps},
                                               {"googlenet", 16, plan.googlenet_steps}}) {
    for (bool two : {false, true}) {
      benchmark::RegisterBenchmark(("BM_Train/" + std::string(backbone) + (two ? "/2x1" : "/1x2")).c_str(), BM_Train,
                                   Case{backbone, batch, steps, two})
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
  for (const char* name : {"compact", "googlenet"}) {
    const std::string base = std::string("BM_Train/") + name;
    const double one = reporter.counter(base + "/1x2", "images_per_s");
    const double two = reporter.counter(base + "/2x1", "images_per_s");
    if (one <= 0 || two <= 0) continue;
    std::printf("  %-10s 1 x 2 %8.2f   2 x 1 %8.2f   2x1 / 1x2 %5.2fx   all-reduce %.1f ms per step (%.2f MB)\n", name,
                one, two, two / one, reporter.counter(base + "/2x1", "allreduce_ms"),
                reporter.counter(base + "/2x1", "allreduce_MB"));
  }
  return 0;
}
