// The reprojection loss exactly as a run's settings feed it to training (its resize and crop,
// points per image, K, which points count and how they are averaged, its norm), evaluated at
// given poses of a split's images on their centre crops: the same crops for every set of poses,
// so two networks' predictions can be compared by the objective the fine-tune lowers
// (`geomloss eval --reprojection-loss-of RUN`; docs/training.md). A lower value at worse poses
// means the loss, as fed, prefers those poses.
#pragma once

#include <string>
#include <vector>

#include <torch/types.h>

#include "geomloss/datasets/dataset.h"
#include "geomloss/trainers/prediction.h"
#include "geomloss/trainers/training.h"

namespace geomloss::trainers {

struct ReprojectionAtPoses {
  double loss = 0;         // the mean over images, as a training step's loss
  double points_used = 0;  // fraction of the batch points the op used
  std::size_t images = 0;  // images that counted in the mean
};

// `poses` in the label frame (trainers::Prediction, as predict() returns them), one per image
// of `split`, in any order. std::invalid_argument for an image of the split without a pose.
ReprojectionAtPoses reprojection_loss_at_poses(const TrainSettings& settings, const datasets::Dataset& dataset,
                                               const std::string& split, const std::vector<Prediction>& poses);

// One image's share of a step's reprojection loss (the numerator summed over images, and the
// number of images it is divided by), from the op's per-image mean and count and the batch's
// offsets, with the settings' --reprojection-mean: the training loop and
// reprojection_loss_at_poses both use it.
struct ReprojectionTerms {
  torch::Tensor numerator;  // 0-dim, with the graph of per_image
  double images = 0;
};
ReprojectionTerms reprojection_terms(const torch::Tensor& per_image, const torch::Tensor& count,
                                     const torch::Tensor& offsets, bool over_visible);

}  // namespace geomloss::trainers
