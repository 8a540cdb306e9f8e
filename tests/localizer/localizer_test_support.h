// Shared helpers of the localizer tests: a small synthetic street written as a dataset at
// 640 x 480, and where its images are.
#pragma once

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "geomloss/testing/scenes.h"
#include "geomloss/localizer/localizer.h"
#include "geomloss/localizer/map_builders.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"

namespace localizer_test {

namespace fs = std::filesystem;
namespace gl = geomloss::localizer;
namespace gs = geomloss::synthetic;
namespace sfm = geomloss::sfm;
namespace datasets = geomloss::datasets;

using geomloss::testing::TempDir;

struct StreetSize {
  int train_frames = 100;  // over the first two training walks (y = -14.3 and y = -7.7), 1.8 m apart on each
  int test_frames = 20;    // on the first test walk (y = -11)
};

// The street preset at 640 x 480 with every nuisance on, written to `dir`.
inline datasets::Dataset write_small_street(const fs::path& dir, const StreetSize& size = {}) {
  gs::PresetOptions po;
  po.seed = 1;
  po.train_sequences = 2;
  po.test_sequences = 1;
  po.train_frames = size.train_frames;
  po.test_frames = size.test_frames;
  po.num_points = 2000;  // the model's points are not used by the triangulated map
  const gs::SyntheticDataset ds = gs::make_street(po);
  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(640, 480, 60);
  const auto t0 = std::chrono::steady_clock::now();
  gs::write_synthetic_dataset(dir, ds, wo);
  std::cout << "rendered " << size.train_frames + size.test_frames << " street images at 640x480 in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s\n";
  return datasets::read_dataset(dir);
}

inline gl::ImagePathFn dataset_image_path(const datasets::Dataset& dataset) {
  const fs::path root = dataset.images_path();
  return [root](const sfm::Image& image) { return root / image.name; };
}

}  // namespace localizer_test
