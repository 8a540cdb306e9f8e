// `geomloss pretrain`: backbone weights learned on other scenes, for `train --pretrained`.
// The paper starts from ImageNet weights (section 3.1: pretrained features regularise PoseNet);
// they cannot be downloaded here, so the backbone learns pose regression on other scenes
// instead: one shared backbone, one pose layer and one pair of learned weights s_x, s_q per
// dataset (each scene has its own frame), batches taken from the datasets in turn with the
// learned-weighting loss. Only the backbone is written, in the format of
// scripts/export_torchvision_weights.py (posenet.h load_pretrained_backbone).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace geomloss::trainers {

struct PretrainSettings {
  std::vector<std::filesystem::path> datasets;  // never the scene the weights will be evaluated on
  std::filesystem::path out;                    // the weights file
  std::string backbone = "compact";
  int batch = 32;
  double lr = 1e-3;
  std::int64_t iterations = 1000;  // in all, over the datasets in turn
  int resize = 96, crop = 88;
  std::uint64_t seed = 1;
  int threads = 0, workers = 2;
  std::size_t cache_mib = 2048;
};

struct PretrainResult {
  std::size_t tensors = 0;                 // written
  double seconds = 0;
  std::vector<double> first_losses, last_losses;  // per dataset, means of its first and last tenth of steps
};

// std::invalid_argument for bad settings; what the readers throw for a bad dataset.
PretrainResult pretrain(const PretrainSettings& settings,
                        const std::function<void(std::int64_t done, std::int64_t total, double loss)>& progress = {});

}  // namespace geomloss::trainers
