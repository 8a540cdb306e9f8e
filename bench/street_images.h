// The rendered street the training benchmarks share: 256 training images at 320 x 240 (resize
// 256, crop 224 as the paper), written once under /tmp/geomloss_train_step_bench
// (GEOMLOSS_BENCH_DIR=DIR elsewhere) and reused by every later run.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"

namespace geomloss::bench {

inline constexpr int kStreetTrainImages = 256;

// The dataset directory, rendered first when it is not there yet (`who` names the bench in
// the message).
inline std::filesystem::path street_images(const char* who) {
  const char* env = std::getenv("GEOMLOSS_BENCH_DIR");
  const std::filesystem::path dir =
      env ? std::filesystem::path(env) : std::filesystem::temp_directory_path() / "geomloss_train_step_bench";
  if (!std::filesystem::exists(dir / "metadata.json")) {
    synthetic::PresetOptions po;
    po.train_frames = kStreetTrainImages;
    po.test_frames = 8;
    synthetic::DatasetWriterOptions wo;
    wo.camera = synthetic::Camera::with_hfov(320, 240, 60);
    wo.overwrite = true;
    std::fprintf(stderr, "%s: rendering %d street images at 320 x 240 into %s\n", who, kStreetTrainImages,
                 dir.string().c_str());
    synthetic::write_synthetic_dataset(dir, synthetic::make_street(po), wo);
  }
  return dir;
}

}  // namespace geomloss::bench
