// Shared fixtures of the trainer tests: a small synthetic street dataset on disk.
#pragma once

#include <filesystem>

#include "geomloss/testing/scenes.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"

namespace geomloss::trainers::testing {

using geomloss::testing::TempDir;

// A street scene of `train` + `test` clean (no nuisance) renders of width x height.
inline void write_small_street(const std::filesystem::path& dir, int train = 64, int test = 16, int width = 96,
                               int height = 72, int seed = 3) {
  namespace gs = geomloss::synthetic;
  gs::PresetOptions po;
  po.seed = static_cast<std::uint64_t>(seed);
  po.train_frames = train;
  po.test_frames = test;
  po.num_points = 6000;
  po.texel_scale = 0.5;
  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(width, height, 60);
  wo.render.nuisances = gs::Nuisances::none();
  gs::write_synthetic_dataset(dir, gs::make_street(po), wo);
}

}  // namespace geomloss::trainers::testing
