// Inference with a trained run, for `geomloss eval`: the centre crop of each image of a split
// (the training --resize and --crop), one forward pass, the pose in the dataset's centred
// label frame.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/datasets/dataset.h"
#include "geomloss/trainers/posenet.h"
#include "geomloss/trainers/training.h"

namespace geomloss::trainers {

struct LoadedRun {
  TrainSettings settings;          // as stored in the checkpoint
  std::filesystem::path checkpoint;
  PoseNet model{nullptr};          // in eval mode, on the requested device
  double s_x = 0, s_q = 0;
};

// RUN_DIR (its checkpoints/final.pt, else latest.pt) or a checkpoint file.
LoadedRun load_run(const std::filesystem::path& run_or_checkpoint, const std::string& device = "cpu");

struct Prediction {
  std::string name;
  sfm::image_t image_id = 0;
  Eigen::Vector3d centre;  // label frame (add metadata.frame_offset for the model's frame)
  Eigen::Vector4d q;       // unit, w >= 0
  // Forward pass of its batch (device transfer included, image decoding excluded) divided by
  // the batch size.
  double inference_ms = 0;
};

struct PredictOptions {
  std::string split = "test";
  int batch = 1;        // 1: per-image latency, what the paper's 5 ms compares
  int workers = 2;
  std::function<void(std::size_t done, std::size_t total)> progress;
};

std::vector<Prediction> predict(LoadedRun& run, const datasets::Dataset& dataset, const PredictOptions& options = {});

// A photo without a label (`geomloss predict`): its file and the name it is reported under.
struct PhotoFile {
  std::string name;
  std::filesystem::path path;
};

// The same forward passes on photos that belong to no dataset, each decoded as stored at
// whatever size it has (options.split is not used). Prediction::image_id is the photo's 1-based
// position in `photos`.
std::vector<Prediction> predict_photos(LoadedRun& run, const std::vector<PhotoFile>& photos,
                                       const PredictOptions& options = {});

}  // namespace geomloss::trainers
