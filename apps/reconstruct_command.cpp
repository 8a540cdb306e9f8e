// `geomloss reconstruct --images DIR --out DIR`: a folder of photos to a dataset through COLMAP
// (datasets/reconstruct.h), the first command for your own photos (docs/reproducing.md, "Your
// own photos").
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.h"
#include "dataset_summary.h"
#include "geomloss/datasets/reconstruct.h"
#include "split_scale_options.h"

namespace geomloss::apps {
namespace {

struct ReconstructCliOptions {
  datasets::ReconstructOptions r;
  std::string images, out;
  SplitScaleOptions split_scale;
  bool camera_per_image = false;
  bool quiet = false;
};

void run_reconstruct(ReconstructCliOptions& o) {
  o.r.images = o.images;
  o.r.out = o.out;
  o.r.single_camera = !o.camera_per_image;
  o.split_scale.apply(o.r.import);
  datasets::ReconstructHooks hooks;
  if (!o.quiet) {
    hooks.stage = [](const std::string& stage, int index, int count) {
      std::cerr << fmt::format("reconstruct: [{}/{}] colmap {}\n", index, count, stage);
    };
  }
  const datasets::ReconstructResult r = datasets::reconstruct(o.r, hooks);
  std::cout << fmt::format("geomloss reconstruct: COLMAP registered {} of {} photos in its largest of {} model(s) ({})\n",
                           r.registered, r.photos, r.models, r.model.string());
  std::string times;
  for (const auto& [stage, seconds] : r.stage_seconds) times += fmt::format("{}{} {:.1f} s", times.empty() ? "" : ", ", stage, seconds);
  std::cout << "  COLMAP: " << times << "; logs in " << (o.r.out / "colmap" / "logs").string() << "\n";
  for (const std::string& note : r.notes) std::cout << "  note: " << note << "\n";
  print_dataset_summary("reconstruct", o.out, r.imported, r.metadata, 20);
  if (r.registered < r.photos) {
    std::cout << fmt::format("  note: {} photos are in no dataset (not registered, or in a smaller model)\n",
                             r.photos - r.registered);
  }
}

}  // namespace

void add_reconstruct_command(CLI::App& app) {
  auto o = std::make_shared<ReconstructCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reconstruct",
      "Photos to a dataset through COLMAP: features, matching, mapping, the largest model undistorted and imported "
      "(docs/reproducing.md, \"Your own photos\")");
  cmd->add_option("--images", o->images, "Folder of photos (sub-folders too; named by their path under it)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", o->out, "Dataset directory to write (COLMAP's database, models and logs in its colmap/)")
      ->required();
  cmd->add_option("--matcher", o->r.matcher, "exhaustive (every pair), or sequential (video frames: each with its neighbours)")
      ->check(CLI::IsMember({"exhaustive", "sequential"}))
      ->capture_default_str();
  cmd->add_option("--max-image-size", o->r.max_image_size,
                  "Longest side SIFT sees (pixels; 0: COLMAP's 3200): smaller is faster on large photos")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-features", o->r.max_features,
                  "SIFT features per photo at most (0: COLMAP's 8192; COLMAP keeps the largest scales, whole "
                  "octaves, so a few more can stay): matching time grows with it")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--camera-per-image", o->camera_per_image,
                "Intrinsics of their own for every photo (default: one camera for all, as from one phone)");
  add_split_scale_options(cmd, o->split_scale);
  cmd->add_option("--colmap", o->r.colmap, "The COLMAP program")->capture_default_str();
  cmd->add_option("--threads", o->r.threads, "COLMAP's threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--overwrite", o->r.overwrite, "Replace a dataset or COLMAP folder already in --out");
  cmd->add_flag("--quiet", o->quiet, "No stage lines on stderr");
  cmd->callback([o] { run_reconstruct(*o); });
}

}  // namespace geomloss::apps
