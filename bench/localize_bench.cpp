// The structure-based baseline's time per query (localizer/), on a rendered street
// at 640 x 480 (the first two training walks, 60 training and 20 test images, every nuisance
// on: the scene of localizer_synthetic_street_test), map built once before timing.
//
//   BM_LocalizeQuery   one test image per iteration, cycling over the 20: decode, SIFT,
//                      prioritised matching, RANSAC, guided matching, refinement
//
// Counters: the mean of each stage over the iterations (features_ms, matching_ms, ransac_ms,
// refinement_ms, total_ms) and the fraction localised. Single-threaded, as `geomloss localize`
// runs queries. GEOMLOSS_BENCH_DIR=DIR keeps the rendered dataset there (reused when present).
//
// The paper (Kendall & Cipolla 2017, section 4.4) quotes ~5 ms per image for PoseNet and over
// 100 ms for SIFT-based localisation.
//
//   BM_PoseNetInference/<backbone>   PoseNet on the same test images, one per iteration and
//                      one thread like the baseline: decode, resize to 256, centre crop 224,
//                      forward (random weights: the time does not depend on them)
//
// After the run the ratio baseline total_ms / PoseNet ms per image is printed per backbone.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include <unistd.h>

#include "geomloss/localizer/localizer.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"
#ifdef GEOMLOSS_HAVE_TRAINERS
#include <torch/utils.h>

#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/image_preparation.h"
#include "geomloss/trainers/posenet.h"
#endif

namespace {

namespace fs = std::filesystem;
namespace gl = geomloss::localizer;
namespace gs = geomloss::synthetic;
namespace sfm = geomloss::sfm;
namespace datasets = geomloss::datasets;

struct Setup {
  datasets::Dataset dataset;
  std::unique_ptr<gl::Localizer> localizer;
  fs::path remove_dir;  // a temporary dataset removed at exit
  ~Setup() {
    std::error_code ec;
    if (!remove_dir.empty()) fs::remove_all(remove_dir, ec);
  }
};

void build(Setup& out) {
  {
    fs::path dir;
    if (const char* keep = std::getenv("GEOMLOSS_BENCH_DIR")) {
      dir = keep;
    } else {
      dir = fs::temp_directory_path() / ("geomloss_localize_bench_" + std::to_string(::getpid()));
      out.remove_dir = dir;
    }
    if (!fs::exists(dir / "metadata.json")) {
      gs::PresetOptions po;
      po.train_sequences = 2;
      po.test_sequences = 1;
      po.train_frames = 60;
      po.test_frames = 20;
      po.num_points = 2000;
      gs::DatasetWriterOptions wo;
      wo.camera = gs::Camera::with_hfov(640, 480, 60);
      wo.overwrite = true;
      std::fprintf(stderr, "localize_bench: rendering the street into %s\n", dir.string().c_str());
      gs::write_synthetic_dataset(dir, gs::make_street(po), wo);
    }
    out.dataset = datasets::read_dataset(dir);
    const fs::path images = out.dataset.images_path();
    const auto t0 = std::chrono::steady_clock::now();
    gl::Map map = gl::map_by_triangulation(out.dataset.scene, out.dataset.train,
                                           [images](const sfm::Image& im) { return images / im.name; });
    const std::size_t points = map.points.size();
    out.localizer = std::make_unique<gl::Localizer>(gl::index_map(std::move(map)));
    std::fprintf(stderr, "localize_bench: map of %zu points, %d words in %.1f s\n", points,
                 out.localizer->index().vocabulary.size(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
}

Setup& setup() {
  static Setup s;
  if (!s.localizer) build(s);
  return s;
}

void BM_LocalizeQuery(benchmark::State& state) {
  Setup& s = setup();
  const sfm::Camera& camera = s.dataset.scene.cameras.begin()->second;
  gl::StageTimes sum;
  double localized = 0;
  std::size_t k = 0, n = 0;
  for (auto _ : state) {
    const sfm::Image& image = s.dataset.scene.images.at(s.dataset.test[k++ % s.dataset.test.size()]);
    const gl::Localization r = s.localizer->localize_file(s.dataset.images_path() / image.name, camera);
    benchmark::DoNotOptimize(r.centre);
    sum.features_ms += r.times.features_ms;
    sum.matching_ms += r.times.matching_ms;
    sum.ransac_ms += r.times.ransac_ms;
    sum.refinement_ms += r.times.refinement_ms;
    sum.total_ms += r.times.total_ms;
    localized += r.localized ? 1 : 0;
    ++n;
  }
  const double inv = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  state.counters["features_ms"] = sum.features_ms * inv;
  state.counters["matching_ms"] = sum.matching_ms * inv;
  state.counters["ransac_ms"] = sum.ransac_ms * inv;
  state.counters["refinement_ms"] = sum.refinement_ms * inv;
  state.counters["total_ms"] = sum.total_ms * inv;
  state.counters["localized"] = localized * inv;
}
BENCHMARK(BM_LocalizeQuery)->Unit(benchmark::kMillisecond)->Iterations(40);

// Mean milliseconds per image of the last run of each benchmark, for the ratio line.
std::map<std::string, double> g_ms_per_image;

#ifdef GEOMLOSS_HAVE_TRAINERS
void BM_PoseNetInference(benchmark::State& state, const std::string& backbone) {
  Setup& s = setup();
  torch::set_num_threads(1);
  torch::NoGradGuard no_grad;
  geomloss::trainers::PoseNet net(geomloss::trainers::parse_backbone(backbone));
  net->place(torch::kCPU);  // as geomloss eval: channels-last on the CPU
  net->eval();
  std::size_t k = 0, n = 0;
  double total_ms = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const sfm::Image& image = s.dataset.scene.images.at(s.dataset.test[k++ % s.dataset.test.size()]);
    const auto rgb = geomloss::trainers::resize_shortest_side(
        geomloss::trainers::read_rgb(s.dataset.images_path() / image.name), 256);
    const auto input = geomloss::trainers::crop_to_tensor(rgb, (rgb.width - 224) / 2, (rgb.height - 224) / 2, 224, 224);
    const auto pose = net->forward(input.unsqueeze(0));
    benchmark::DoNotOptimize(pose.x.data_ptr<float>());
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    ++n;
  }
  state.counters["ms_per_image"] = n > 0 ? total_ms / n : 0.0;
  g_ms_per_image["posenet " + backbone] = n > 0 ? total_ms / n : 0.0;
}
BENCHMARK_CAPTURE(BM_PoseNetInference, compact, std::string("compact"))->Unit(benchmark::kMillisecond)->Iterations(40);
BENCHMARK_CAPTURE(BM_PoseNetInference, googlenet, std::string("googlenet"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
#endif

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  // The baseline's own mean is taken from a dedicated pass, so the ratio does not depend on
  // which benchmarks the filter selected.
  benchmark::RunSpecifiedBenchmarks();
  Setup& s = setup();
  const sfm::Camera& camera = s.dataset.scene.cameras.begin()->second;
  double baseline_ms = 0;
  for (sfm::image_t id : s.dataset.test) {
    baseline_ms += s.localizer->localize_file(s.dataset.images_path() / s.dataset.scene.images.at(id).name, camera)
                       .times.total_ms;
  }
  baseline_ms /= static_cast<double>(s.dataset.test.size());
  std::printf("baseline (SIFT + P3P): %.1f ms per query over the %zu test images\n", baseline_ms,
              s.dataset.test.size());
  for (const auto& [name, ms] : g_ms_per_image) {
    std::printf("%s: %.2f ms per image; baseline / PoseNet = %.1fx (the paper: ~5 ms vs > 100 ms, > 20x)\n",
                name.c_str(), ms, baseline_ms / ms);
  }
  benchmark::Shutdown();
  return 0;
}
