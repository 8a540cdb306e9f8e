// Every geomloss LibTorch op's autograd gradient (a ceres::Jet evaluation of the core
// functor) against central finite differences of its forward, in float64, for every norm.
#include <gtest/gtest.h>
#include <torch/autograd.h>
#include <torch/types.h>

#include <string>
#include <tuple>
#include <vector>

#include "geomloss/torch/ops.h"
#include "torch_test_support.h"

namespace {

namespace ops = geomloss::torch_ops;
using geomloss_torch_test::expect_gradients_match_central_differences;
using geomloss_torch_test::make_poses;
using geomloss_torch_test::make_reprojection_batch;
using Inputs = std::vector<at::Tensor>;

// Pose residuals are O(0.1): huber's delta and tukey's c are chosen so both branches occur.
// (The norms are looped inside each test: every gtest case is its own process under ctest,
// and loading LibTorch costs about a second.)
const std::vector<std::string> kPoseNorms = {"l1", "l2", "l2sq", "huber:0.1", "tukey:0.3"};
// Reprojection residuals are O(10) pixels.
const std::vector<std::string> kPixelNorms = {"l1", "l2", "l2sq", "huber:5", "tukey:20"};

TEST(TorchOpsGradient, PositionLoss) {
  const auto p = make_poses(6, 11);
  for (const std::string& norm : kPoseNorms) {
    SCOPED_TRACE(norm);
    expect_gradients_match_central_differences(
        [&](const Inputs& in) { return ops::position_loss(in[0], in[1], norm); },
        {p.x_pred, p.x_label}, {0});
  }
}

TEST(TorchOpsGradient, OrientationLoss) {
  const auto p = make_poses(6, 12);
  for (const std::string& norm : kPoseNorms) {
    SCOPED_TRACE(norm);
    expect_gradients_match_central_differences(
        [&](const Inputs& in) { return ops::orientation_loss(in[0], in[1], norm); },
        {p.q_pred, p.q_label}, {0});
  }
}

TEST(TorchOpsGradient, BetaLoss) {
  const auto p = make_poses(6, 13);
  for (const std::string& norm : kPoseNorms) {
    SCOPED_TRACE(norm);
    expect_gradients_match_central_differences(
        [&](const Inputs& in) { return ops::beta_loss(in[0], in[1], in[2], in[3], 250.0, norm); },
        {p.x_pred, p.q_pred, p.x_label, p.q_label}, {0, 1}, 1e-6, 1e-6);
  }
}

TEST(TorchOpsGradient, HomoscedasticLossZeroDimScales) {
  const auto p = make_poses(6, 14);
  for (const std::string& norm : kPoseNorms) {
    SCOPED_TRACE(norm);
    expect_gradients_match_central_differences(
        [&](const Inputs& in) {
          return ops::homoscedastic_loss(in[0], in[1], in[2], in[3], in[4], in[5], norm);
        },
        {p.x_pred, p.q_pred, p.x_label, p.q_label, torch::tensor(0.3, torch::kDouble),
         torch::tensor(-2.5, torch::kDouble)},
        {0, 1, 4, 5});
  }
}

TEST(TorchOpsGradient, HomoscedasticLossOneElementScales) {
  const auto p = make_poses(5, 15);
  for (const std::string& norm : kPoseNorms) {
    SCOPED_TRACE(norm);
    expect_gradients_match_central_differences(
        [&](const Inputs& in) {
          return ops::homoscedastic_loss(in[0], in[1], in[2], in[3], in[4], in[5], norm);
        },
        {p.x_pred, p.q_pred, p.x_label, p.q_label, torch::full({1}, -0.7, torch::kDouble),
         torch::full({1}, -3.0, torch::kDouble)},
        {0, 1, 4, 5});
  }
}

TEST(TorchOpsGradient, QuaternionAngleErrorBothArguments) {
  const auto p = make_poses(8, 16, at::kDouble, 0.3);
  expect_gradients_match_central_differences(
      [&](const Inputs& in) { return ops::quaternion_angle_error(in[0], in[1]); },
      {p.q_pred, p.q_label}, {0, 1});
}

TEST(TorchOpsGradient, ReprojectionLoss) {
  const auto s = make_reprojection_batch({40, 25, 60, 1}, 21);
  for (const std::string& norm : kPixelNorms) {
    SCOPED_TRACE(norm);
    for (double margin : {0.0, 15.0}) {
      SCOPED_TRACE("margin " + std::to_string(margin));
      expect_gradients_match_central_differences(
          [&](const Inputs& in) {
            return std::get<0>(ops::reprojection_loss(in[0], in[1], in[2], in[3], in[4], in[5],
                                                      in[6], in[7], norm, margin));
          },
          {s.x_pred, s.q_pred, s.x_label, s.q_label, s.points, s.offsets, s.intrinsics,
           s.image_bounds},
          {0, 1});
    }
  }
}

// Labels and the scene are constants: autograd reports no gradient for them even when they
// require one.
TEST(TorchOpsGradient, LabelsAndSceneReceiveNoGradient) {
  auto s = make_reprojection_batch({10, 12}, 22);
  std::vector<at::Tensor> constants = {s.x_label, s.q_label, s.points, s.intrinsics};
  for (auto& t : constants) t.set_requires_grad(true);
  s.x_pred.set_requires_grad(true);
  auto [loss, count] = ops::reprojection_loss(s.x_pred, s.q_pred, constants[0], constants[1],
                                              constants[2], s.offsets, constants[3],
                                              s.image_bounds);
  std::vector<at::Tensor> wrt = constants;
  wrt.push_back(s.x_pred);
  const auto grads = torch::autograd::grad({loss.sum()}, wrt, {}, false, false,
                                           /*allow_unused=*/true);
  for (size_t i = 0; i < constants.size(); ++i) EXPECT_FALSE(grads[i].defined()) << i;
  EXPECT_TRUE(grads.back().defined());
  EXPECT_FALSE(count.requires_grad());

  auto p = make_poses(4, 23);
  p.x_pred.set_requires_grad(true);
  p.x_label.set_requires_grad(true);
  const auto g = torch::autograd::grad({ops::position_loss(p.x_pred, p.x_label).sum()},
                                       {p.x_pred, p.x_label}, {}, false, false, true);
  EXPECT_TRUE(g[0].defined());
  EXPECT_FALSE(g[1].defined());
}

}  // namespace
