// A training step's loss: each rank's share of the batch's loss terms, and their sum over the
// ranks of a data-parallel run (one all-reduce), so that ranks splitting a batch compute the
// one-process loss. Private to the trainers (training.cpp).
#pragma once

#include <vector>

#include <torch/types.h>

#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/posenet.h"
#include "geomloss/trainers/reprojection_at_poses.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {

// One rank's share of a step's loss. The loss of the whole batch is the sum of the ranks'
// numerators over the sum of their counts (beta and sigma: the images; reprojection: the
// images that still use at least one point, a number that depends on the data), so ranks
// that split a batch compute the single-process loss; with one process the sums are these.
struct LocalLoss {
  torch::Tensor numerator;               // with graph
  double count = 0;
  // weighted-reprojection: L_g's numerator and count beside the sigma terms above (each is a
  // mean over its own count; the trainer weighs L_g by e^-s_g and adds s_g).
  torch::Tensor numerator_g;
  double count_g = 0;
  torch::Tensor loss_x_sum, loss_q_sum;  // 0-dim, over this rank's images
  double images = 0, points_used = 0, points_total = 0;
};

// The stage's loss terms on one batch, from the libgeomloss ops (CPU kernels: the network's
// outputs come to the CPU, and autograd carries the gradient back to the device).
// `rule`: the loader's (reprojection_points_of the settings), decided once per run.
LocalLoss local_loss(LossKind loss, const TrainSettings& s, const ReprojectionPoints& rule, const PoseOutput& out,
                     const Batch& b, torch_ops::HomoscedasticWeighting& weighting);

struct StepLosses {
  torch::Tensor loss;  // with graph: this rank's numerator over the global count
  // weighted-reprojection: this rank's share of L_g (its numerator over the global count), with
  // graph; the trainer adds share e^-s_g + s_g / ranks to `loss` (add_learned_reprojection).
  torch::Tensor loss_g_share;
  double value = 0, loss_x = 0, loss_q = 0, loss_reprojection = 0, points_used = 0;
  std::vector<int> nonfinite_ranks;  // data-parallel: the ranks whose loss was not finite
};

// The step's loss of one process (`poisoned`: TrainHooks::poison_iteration).
StepLosses single_process_loss(LossKind loss, const LocalLoss& l, bool poisoned);
// The step's loss over all ranks: one all-reduce of the terms (and of which ranks saw a
// non-finite loss, so that every rank stops at the same step).
StepLosses data_parallel_loss(LossKind loss, const LocalLoss& l, bool poisoned, Communicator& comm);
// weighted-reprojection: L_g e^-s_g + s_g added to the step's sigma terms. Each of `ranks`
// processes adds s_g / ranks, so the ranks' losses sum to the one-process loss.
void add_learned_reprojection(StepLosses& l, const torch::Tensor& s_g, int ranks);

}  // namespace geomloss::trainers
