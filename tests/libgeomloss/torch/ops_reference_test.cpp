// Every geomloss LibTorch op against the same loss written with plain LibTorch tensor ops and
// autograd (geomloss/testing/tensor_reference.h, tests/support): values and autograd gradients agree to 1e-9
// in float64, for every norm; float32 agrees to float precision. Also the
// HomoscedasticWeighting module.
#include <gtest/gtest.h>
#include <torch/autograd.h>
#include <torch/optim/sgd.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <string>
#include <tuple>
#include <vector>

#include "geomloss/torch/homoscedastic_weighting.h"
#include "geomloss/torch/ops.h"
#include "geomloss/testing/tensor_reference.h"
#include "torch_test_support.h"

namespace {

namespace ops = geomloss::torch_ops;
namespace ref = geomloss::torch_reference;
using geomloss_torch_test::AllClose;
using geomloss_torch_test::autograd_gradients;
using geomloss_torch_test::make_poses;
using geomloss_torch_test::make_reprojection_batch;
using geomloss_torch_test::TensorFn;
using Inputs = std::vector<at::Tensor>;

constexpr double kTolerance = 1e-9;

// Values and gradients (w.r.t. inputs[wrt]) of op and reference agree.
void expect_same(const TensorFn& op, const TensorFn& reference, const Inputs& inputs,
                 const std::vector<size_t>& wrt, double tolerance = kTolerance) {
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(AllClose(op(inputs), reference(inputs), tolerance)) << "values";
  torch::AutoGradMode grad(true);
  const auto g_op = autograd_gradients(op, inputs, wrt);
  const auto g_ref = autograd_gradients(reference, inputs, wrt);
  for (size_t k = 0; k < wrt.size(); ++k) {
    EXPECT_TRUE(AllClose(g_op[k], g_ref[k], tolerance)) << "gradient of input " << wrt[k];
  }
}

// Norms are looped inside each test (every gtest case is its own process under ctest).
const std::vector<std::string> kPoseNorms = {"l1", "l2", "l2sq", "huber:0.1", "tukey:0.3"};
const std::vector<std::string> kPixelNorms = {"l1", "l2", "l2sq", "huber:5", "tukey:20"};

TEST(TorchOpsReference, PositionLoss) {
  const auto p = make_poses(32, 31);
  for (const std::string& n : kPoseNorms) {
    SCOPED_TRACE(n);
    expect_same([&](const Inputs& in) { return ops::position_loss(in[0], in[1], n); },
                [&](const Inputs& in) { return ref::position_loss(in[0], in[1], n); },
                {p.x_pred, p.x_label}, {0});
  }
}

TEST(TorchOpsReference, OrientationLoss) {
  const auto p = make_poses(32, 32);
  for (const std::string& n : kPoseNorms) {
    SCOPED_TRACE(n);
    expect_same([&](const Inputs& in) { return ops::orientation_loss(in[0], in[1], n); },
                [&](const Inputs& in) { return ref::orientation_loss(in[0], in[1], n); },
                {p.q_pred, p.q_label}, {0});
  }
}

TEST(TorchOpsReference, BetaLoss) {
  const auto p = make_poses(32, 33);
  for (const std::string& n : kPoseNorms) {
    SCOPED_TRACE(n);
    expect_same(
        [&](const Inputs& in) { return ops::beta_loss(in[0], in[1], in[2], in[3], 500.0, n); },
        [&](const Inputs& in) { return ref::beta_loss(in[0], in[1], in[2], in[3], 500.0, n); },
        {p.x_pred, p.q_pred, p.x_label, p.q_label}, {0, 1});
  }
}

TEST(TorchOpsReference, HomoscedasticLoss) {
  const auto p = make_poses(32, 34);
  for (const std::string& n : kPoseNorms) {
    SCOPED_TRACE(n);
    expect_same(
        [&](const Inputs& in) {
          return ops::homoscedastic_loss(in[0], in[1], in[2], in[3], in[4], in[5], n);
        },
        [&](const Inputs& in) {
          return ref::homoscedastic_loss(in[0], in[1], in[2], in[3], in[4], in[5], n);
        },
        {p.x_pred, p.q_pred, p.x_label, p.q_label, torch::tensor(0.2, torch::kDouble),
         torch::full({1}, -3.0, torch::kDouble)},
        {0, 1, 4, 5});
  }
}

TEST(TorchOpsReference, QuaternionAngleError) {
  const auto p = make_poses(64, 35, at::kDouble, 0.5);
  expect_same([&](const Inputs& in) { return ops::quaternion_angle_error(in[0], in[1]); },
              [&](const Inputs& in) { return ref::quaternion_angle_error(in[0], in[1]); },
              {p.q_pred, p.q_label}, {0, 1});
}

TEST(TorchOpsReference, ReprojectionLossCountAndGradients) {
  const auto s = make_reprojection_batch({200, 0, 150, 3, 300, 80}, 36);
  for (const std::string& n : kPixelNorms) {
    SCOPED_TRACE(n);
    for (double margin : {0.0, 20.0}) {
      SCOPED_TRACE("margin " + std::to_string(margin));
      const Inputs inputs{s.x_pred,  s.q_pred,  s.x_label,    s.q_label,
                          s.points,  s.offsets, s.intrinsics, s.image_bounds};
      expect_same(
          [&](const Inputs& in) {
            return std::get<0>(ops::reprojection_loss(in[0], in[1], in[2], in[3], in[4], in[5],
                                                      in[6], in[7], n, margin));
          },
          [&](const Inputs& in) {
            return std::get<0>(ref::reprojection_loss(in[0], in[1], in[2], in[3], in[4], in[5],
                                                      in[6], in[7], n, margin));
          },
          inputs, {0, 1});
      const auto [loss, count] = ops::reprojection_loss(
          s.x_pred, s.q_pred, s.x_label, s.q_label, s.points, s.offsets, s.intrinsics,
          s.image_bounds, n, margin);
      const auto [ref_loss, ref_count] = ref::reprojection_loss(
          s.x_pred, s.q_pred, s.x_label, s.q_label, s.points, s.offsets, s.intrinsics,
          s.image_bounds, n, margin);
      EXPECT_EQ(count.scalar_type(), at::kLong);
      EXPECT_TRUE(torch::equal(count, ref_count)) << count << ref_count;
      // The scene really exercises the exclusion tests: some points are dropped, most kept.
      const auto used = count.sum().item<int64_t>();
      EXPECT_GT(used, s.points.size(0) / 2);
      EXPECT_LT(used, s.points.size(0));
    }
  }
}

// float32 (training): the op runs in float and Jet<float>, and agrees with the float64
// reference to float precision.
TEST(TorchOpsReference, Float32ReprojectionAgreesWithFloat64Reference) {
  const auto s32 = make_reprojection_batch({300, 200, 100}, 37, at::kFloat);
  const auto s64 = make_reprojection_batch({300, 200, 100}, 37, at::kDouble);
  const TensorFn op = [](const Inputs& in) {
    return std::get<0>(ops::reprojection_loss(in[0], in[1], in[2], in[3], in[4], in[5], in[6],
                                              in[7], "l1", 0.0));
  };
  const TensorFn reference = [](const Inputs& in) {
    return std::get<0>(ref::reprojection_loss(in[0], in[1], in[2], in[3], in[4], in[5], in[6],
                                              in[7], "l1", 0.0));
  };
  const Inputs in32{s32.x_pred, s32.q_pred, s32.x_label, s32.q_label,
                    s32.points, s32.offsets, s32.intrinsics, s32.image_bounds};
  const Inputs in64{s64.x_pred, s64.q_pred, s64.x_label, s64.q_label,
                    s64.points, s64.offsets, s64.intrinsics, s64.image_bounds};
  const at::Tensor value32 = op(in32);
  EXPECT_EQ(value32.scalar_type(), at::kFloat);
  EXPECT_TRUE(AllClose(value32, reference(in64), 1e-4));
  const auto g32 = autograd_gradients(op, in32, {0, 1});
  const auto g64 = autograd_gradients(reference, in64, {0, 1});
  EXPECT_EQ(g32[0].scalar_type(), at::kFloat);
  EXPECT_TRUE(AllClose(g32[0], g64[0], 1e-3));
  EXPECT_TRUE(AllClose(g32[1], g64[1], 1e-3));
  // With a gradient needed the value comes from the Jet<float> pass; it is the float pass'.
  const at::Tensor x = s32.x_pred.clone().set_requires_grad(true);
  EXPECT_TRUE(torch::equal(op({x, s32.q_pred, s32.x_label, s32.q_label, s32.points,
                               s32.offsets, s32.intrinsics, s32.image_bounds})
                               .detach(),
                           value32));
}

TEST(TorchOpsReference, Float32PoseLosses) {
  const auto p32 = make_poses(16, 38, at::kFloat);
  const auto p64 = make_poses(16, 38, at::kDouble);
  EXPECT_TRUE(AllClose(ops::beta_loss(p32.x_pred, p32.q_pred, p32.x_label, p32.q_label),
                       ref::beta_loss(p64.x_pred, p64.q_pred, p64.x_label, p64.q_label), 1e-4));
  EXPECT_TRUE(AllClose(ops::quaternion_angle_error(p32.q_pred, p32.q_label),
                       ref::quaternion_angle_error(p64.q_pred, p64.q_label), 1e-3));
}

// The kernels split images (and samples) over at::parallel_for; the result must not depend
// on the split.
TEST(TorchOpsReference, ResultsDoNotDependOnThreadCount) {
  const auto s = make_reprojection_batch(std::vector<int64_t>(37, 50), 60, at::kFloat);
  const auto p = make_poses(3000, 61, at::kFloat);
  auto run = [&] {
    const at::Tensor x = s.x_pred.clone().set_requires_grad(true);
    auto [loss, count] = ops::reprojection_loss(x, s.q_pred, s.x_label, s.q_label, s.points,
                                                s.offsets, s.intrinsics, s.image_bounds);
    const at::Tensor grad = torch::autograd::grad({loss.sum()}, {x})[0];
    const at::Tensor beta = ops::beta_loss(p.x_pred, p.q_pred, p.x_label, p.q_label);
    return std::vector<at::Tensor>{loss.detach(), count, grad, beta};
  };
  const int threads = at::get_num_threads();
  at::set_num_threads(1);
  const auto serial = run();
  at::set_num_threads(2);
  const auto parallel = run();
  at::set_num_threads(threads);
  for (size_t i = 0; i < serial.size(); ++i) EXPECT_TRUE(torch::equal(serial[i], parallel[i])) << i;
}

TEST(TorchOpsReference, HomoscedasticWeightingModule) {
  ops::HomoscedasticWeighting weighting;
  const auto params = weighting->named_parameters();
  ASSERT_EQ(params.size(), 2u);
  EXPECT_DOUBLE_EQ(params["s_x"].item<double>(), 0.0);
  EXPECT_DOUBLE_EQ(params["s_q"].item<double>(), -3.0);

  const auto p = make_poses(16, 39);  // float64 inputs, float32 parameters
  const at::Tensor loss = weighting->forward(p.x_pred, p.q_pred, p.x_label, p.q_label);
  EXPECT_EQ(loss.dim(), 0);
  const at::Tensor expected =
      ref::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, p.q_label,
                              torch::tensor(0.0, torch::kDouble),
                              torch::tensor(-3.0, torch::kDouble))
          .mean();
  EXPECT_TRUE(AllClose(loss, expected, 1e-9));
  loss.backward();
  ASSERT_TRUE(weighting->s_x.grad().defined());
  ASSERT_TRUE(weighting->s_q.grad().defined());
  // d/ds (L e^-s + s) = 1 - L e^-s, averaged over the batch.
  const at::Tensor lx = ref::position_loss(p.x_pred, p.x_label).mean();
  const at::Tensor lq = ref::orientation_loss(p.q_pred, p.q_label).mean();
  EXPECT_NEAR(weighting->s_x.grad().item<double>(), 1 - lx.item<double>(), 1e-6);
  EXPECT_NEAR(weighting->s_q.grad().item<double>(), 1 - lq.item<double>() * std::exp(3.0), 1e-4);

  // An optimiser step moves the parameters.
  torch::optim::SGD sgd(weighting->parameters(), 0.1);
  sgd.step();
  EXPECT_NE(weighting->s_x.item<double>(), 0.0);

  ops::HomoscedasticWeighting custom(ops::HomoscedasticWeightingOptions{1.0, -2.0, "l2"});
  EXPECT_DOUBLE_EQ(custom->s_x.item<double>(), 1.0);
  const at::Tensor per_sample = custom->per_sample(p.x_pred, p.q_pred, p.x_label, p.q_label);
  EXPECT_TRUE(AllClose(per_sample,
                       ref::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, p.q_label,
                                               torch::tensor(1.0, torch::kDouble),
                                               torch::tensor(-2.0, torch::kDouble), "l2"),
                       1e-9));
}

}  // namespace
