// `geomloss synth --preset street|room --out DIR`: renders a synthetic world
// (synthetic/) and writes it as the canonical dataset directory (docs/formats.md,
// "Synthetic datasets"). The presets, the renderer and the writer live in
// geomloss_synthetic; this file maps options onto them and reports progress.
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

namespace gs = geomloss::synthetic;

struct SynthOptions {
  std::string preset;
  std::string out;
  std::uint64_t seed = 1;
  int train = 400;
  int test = 120;
  int width = 160;
  int height = 120;
  double hfov = 0;  // 0: the preset's lens
  bool no_nuisances = false;
  bool no_lighting = false;
  bool no_noise = false;
  bool no_motion_blur = false;
  bool no_occluders = false;
  int points = 0;
  double texel_scale = 1.0;
  int threads = 0;
  bool preview = false;
  int preview_images = 12;
  bool overwrite = false;
  bool quiet = false;
};

void run_synth(const SynthOptions& o) {
  gs::PresetOptions po;
  po.seed = o.seed;
  po.train_frames = o.train;
  po.test_frames = o.test;
  po.num_points = o.points;
  po.texel_scale = o.texel_scale;
  po.threads = o.threads;

  const auto t0 = std::chrono::steady_clock::now();
  if (!o.quiet) std::cerr << fmt::format("synth: building the {} scene (textures, points)\n", o.preset);
  const gs::SyntheticDataset ds = gs::make_preset(o.preset, po);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.quiet) {
    std::cerr << fmt::format("synth: built in {:.1f} s: {} surfaces, {} scene points, {} sequences\n", build_s,
                             ds.scene.surfaces().size(), ds.points.size(), ds.sequences.size());
  }
  const double hfov = o.hfov > 0 ? o.hfov : ds.camera.hfov_deg();

  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(o.width, o.height, hfov);
  wo.render.seed = o.seed;
  wo.render.threads = o.threads;
  gs::Nuisances& n = wo.render.nuisances;
  if (o.no_nuisances) n = gs::Nuisances::none();
  if (o.no_lighting) n.lighting = false;
  if (o.no_noise) n.noise = false;
  if (o.no_motion_blur) n.motion_blur = false;
  if (o.no_occluders) n.occluders = false;
  wo.overwrite = o.overwrite;
  wo.preview_images = o.preview ? o.preview_images : 0;
  wo.source_path = fmt::format("synthetic:{}", o.preset);
  wo.notes["preset"] = o.preset;
  wo.notes["seed"] = std::to_string(o.seed);
  wo.notes["size"] = fmt::format("{}x{}", o.width, o.height);
  wo.notes["generator"] = fmt::format(
      "geomloss synth --preset {} --seed {} --train {} --test {} --width {} --height {} --hfov {:.6g} --points {} "
      "--texel-scale {}",
      o.preset, o.seed, o.train, o.test, o.width, o.height, hfov, o.points, o.texel_scale);

  std::size_t total = 0;
  for (const auto& s : ds.sequences) total += s.frames.size();
  ProgressLine progress("synth", "rendered", "images", "img/s", total, !o.quiet);
  wo.progress = [&progress](std::size_t done, std::size_t) { progress.update(done); };
  const gs::WrittenSyntheticDataset w = gs::write_synthetic_dataset(o.out, ds, wo);
  progress.finish();

  const datasets::DatasetMetadata& m = w.metadata;
  const datasets::DatasetCounts& c = m.counts;
  std::cout << fmt::format("geomloss synth: wrote {} ({}, seed {}, {}x{})\n", o.out, o.preset, o.seed, o.width,
                           o.height);
  std::cout << fmt::format("  cameras {}, images {} (train {}, test {}), points {}, observations {}\n", c.cameras,
                           c.images, c.train, c.test, c.points, c.observations);
  std::cout << fmt::format("  frame offset (mean training centre) {:.9g} {:.9g} {:.9g} ({})\n", m.frame_offset.x(),
                           m.frame_offset.y(), m.frame_offset.z(), m.units);
  std::cout << fmt::format("  scene built in {:.1f} s; {} images rendered in {:.1f} s ({:.1f} img/s)\n", build_s,
                           w.images, w.render_seconds, w.render_seconds > 0 ? w.images / w.render_seconds : 0.0);
  for (const auto& [key, value] : m.notes) std::cout << fmt::format("  {}: {}\n", key, value);
  if (m.skipped.empty()) {
    std::cout << "  skipped: nothing\n";
  } else {
    for (const auto& [reason, count] : m.skipped) std::cout << fmt::format("  skipped: {} x {}\n", count, reason);
  }
  if (!w.preview.empty()) std::cout << fmt::format("  preview: {}\n", w.preview.string());
  if (c.test == 0) std::cout << "  warning: the test split is empty\n";
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Render a synthetic scene into a geomloss dataset directory (docs/formats.md, \"Synthetic datasets\")");
  cmd->add_option("--preset", o->preset, "street (like Cambridge Landmarks) or room (like 7-Scenes)")
      ->required()
      ->check(CLI::IsMember(gs::preset_names()));
  cmd->add_option("--out", o->out, "Dataset directory to write")->required();
  cmd->add_option("--seed", o->seed, "Seed of the scene, the trajectories and the noise")->capture_default_str();
  cmd->add_option("--train", o->train, "Training images, spread over the training sequences")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--test", o->test, "Test images, spread over the test sequences (distinct paths)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--width", o->width, "Image width (pixels)")->check(CLI::Range(8, 16384))->capture_default_str();
  cmd->add_option("--height", o->height, "Image height (pixels)")->check(CLI::Range(8, 16384))->capture_default_str();
  cmd->add_option("--hfov", o->hfov, "Horizontal field of view (degrees; default the preset's lens: street 80, room 60)")
      ->check(CLI::Range(1.0, 170.0));
  cmd->add_flag("--no-nuisances", o->no_nuisances, "Switch every nuisance off (clean renders)");
  cmd->add_flag("--no-lighting", o->no_lighting,
                "No lighting change (gain, gamma, colour cast: per sequence and its drift over time)");
  cmd->add_flag("--no-noise", o->no_noise, "No sensor noise");
  cmd->add_flag("--no-motion-blur", o->no_motion_blur, "No motion blur");
  cmd->add_flag("--no-occluders", o->no_occluders, "No moving occluders (pedestrians, ...)");
  cmd->add_option("--points", o->points, "Scene points to sample (0: the preset's, street 30000, room 5000)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--texel-scale", o->texel_scale, "Texture resolution factor (speed vs detail)")
      ->check(CLI::Range(0.05, 4.0))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0: all cores); the output does not depend on it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--preview", o->preview, "Also write DIR/preview.png, a contact sheet of a few renders");
  cmd->add_option("--preview-images", o->preview_images, "Renders on the preview")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Replace a dataset already in --out");
  cmd->add_flag("--quiet", o->quiet, "No progress on stderr");
  cmd->callback([o] { run_synth(*o); });
}

}  // namespace geomloss::apps
