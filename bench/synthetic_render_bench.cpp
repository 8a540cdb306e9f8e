// Images rendered per second by the synthetic scene generator (street preset), at the
// default 160 x 120 and at 640 x 480, with all nuisances on and with none; items = images.
// BM_SynthStreetDataset: the whole `geomloss synth --preset street` job for 1,000 images at
// 160 x 120 (build the scene, render, visibility, PNGs, model) into a temporary folder.
//   synthetic_render_bench [--benchmark_filter=...]
// The scene is built once (painting its textures takes a few seconds); frames cycle through
// the training and test sequences. Threads default to the machine's cores; the /threads:1
// variants use one.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/visibility.h"

namespace gs = geomloss::synthetic;

namespace {

const gs::SyntheticDataset& street() {
  static const std::unique_ptr<gs::SyntheticDataset> ds = [] {
    gs::PresetOptions o;
    o.frames_per_sequence = 16;
    return std::make_unique<gs::SyntheticDataset>(gs::make_street(o));
  }();
  return *ds;
}

std::vector<gs::Frame> all_frames(const gs::SyntheticDataset& ds) {
  std::vector<gs::Frame> frames;
  for (const auto& s : ds.sequences) frames.insert(frames.end(), s.frames.begin(), s.frames.end());
  return frames;
}

// Arguments: width, height, nuisances on (1) / off (0), render threads (0 = all cores).
void BM_RenderStreet(benchmark::State& state) {
  const auto& ds = street();
  const auto frames = all_frames(ds);
  const auto cam = gs::Camera::with_hfov(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 60);
  gs::RenderOptions opt;
  if (state.range(2) == 0) opt.nuisances = gs::Nuisances::none();
  opt.threads = static_cast<int>(state.range(3));
  std::size_t k = 0;
  for (auto _ : state) {
    auto r = gs::render(ds.scene, cam, frames[k++ % frames.size()], opt);
    benchmark::DoNotOptimize(r.image.rgb.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_RenderStreet)
    ->ArgNames({"w", "h", "nuisances", "threads"})
    ->Args({160, 120, 1, 0})
    ->Args({160, 120, 0, 0})
    ->Args({160, 120, 1, 1})
    ->Args({640, 480, 1, 0})
    ->Args({640, 480, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The per-image visibility of the scene points (after a render).
void BM_VisibleStreet(benchmark::State& state) {
  const auto& ds = street();
  const auto frames = all_frames(ds);
  const auto cam = gs::Camera::with_hfov(160, 120, 60);
  std::vector<gs::Render> renders;
  for (std::size_t k = 0; k < 8; ++k) renders.push_back(gs::render(ds.scene, cam, frames[k * 7 % frames.size()]));
  std::size_t k = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % renders.size();
    auto obs = gs::visible_points(ds.scene, ds.points, cam, frames[i * 7 % frames.size()], renders[i]);
    benchmark::DoNotOptimize(obs.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_VisibleStreet)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole street dataset as `geomloss synth --preset street --train 800 --test 200` writes
// it (default size 160 x 120, every nuisance on, all cores): scene build, 1,000 renders with
// their visibility and PNGs, the COLMAP model and the lists. One iteration; items = images.
void BM_SynthStreetDataset(benchmark::State& state) {
  std::random_device rd;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("geomloss_synth_bench_" + std::to_string(rd()));
  std::size_t images = 0;
  for (auto _ : state) {
    std::filesystem::remove_all(dir);
    gs::PresetOptions po;
    po.train_frames = 800;
    po.test_frames = 200;
    const gs::SyntheticDataset ds = gs::make_street(po);
    const auto written = gs::write_synthetic_dataset(dir, ds);
    images += written.images;
    state.counters["render_s"] = written.render_seconds;
    state.counters["observations"] = static_cast<double>(written.metadata.counts.observations);
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(static_cast<std::int64_t>(images));
}
BENCHMARK(BM_SynthStreetDataset)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
