// Edge cases of the geomloss LibTorch ops, one test each: quaternion sign invariance, images
// without a usable point (0 with count 0 and a zero gradient, never NaN), and the input
// checks (NaN/Inf, shapes, offsets, dtypes), whose messages name the argument.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/autograd.h>
#include <torch/types.h>

#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "geomloss/quaternion.h"
#include "geomloss/torch/ops.h"
#include "torch_test_support.h"

namespace {

namespace ops = geomloss::torch_ops;
using geomloss_torch_test::AllClose;
using geomloss_torch_test::make_poses;
using geomloss_torch_test::make_reprojection_batch;
using geomloss_torch_test::ReprojectionBatch;
using ::testing::HasSubstr;

// fn throws a c10::Error whose message contains every one of `parts`.
void expect_error(const std::function<void()>& fn, const std::vector<std::string>& parts) {
  try {
    fn();
    ADD_FAILURE() << "no error; expected one containing '" << parts.front() << "'";
  } catch (const c10::Error& e) {
    for (const auto& part : parts) EXPECT_THAT(e.what_without_backtrace(), HasSubstr(part));
  }
}

std::tuple<at::Tensor, at::Tensor> reproject(const ReprojectionBatch& s,
                                             const std::string& norm = "l1",
                                             double margin = 0.0) {
  return ops::reprojection_loss(s.x_pred, s.q_pred, s.x_label, s.q_label, s.points, s.offsets,
                                s.intrinsics, s.image_bounds, norm, margin);
}

// Loss and gradients (x_pred, q_pred) of sum(loss).
struct LossAndGradients {
  at::Tensor loss, count, grad_x, grad_q;
};

LossAndGradients reproject_with_gradients(ReprojectionBatch s, const std::string& norm = "l1") {
  s.x_pred = s.x_pred.detach().clone().set_requires_grad(true);
  s.q_pred = s.q_pred.detach().clone().set_requires_grad(true);
  auto [loss, count] = reproject(s, norm);
  const auto g = torch::autograd::grad({loss.sum()}, {s.x_pred, s.q_pred});
  return {loss.detach(), count, g[0], g[1]};
}

// ---- q and -q -----------------------------------------------------------------------------

TEST(TorchOpsEdgeCases, QuaternionSignInvariance) {
  const auto s = make_reprojection_batch({80, 50, 120}, 41);
  const LossAndGradients base = reproject_with_gradients(s);
  for (int flip = 1; flip < 4; ++flip) {
    SCOPED_TRACE("flip " + std::to_string(flip));
    ReprojectionBatch f = s;
    if (flip & 1) f.q_pred = -s.q_pred;
    if (flip & 2) f.q_label = -s.q_label;
    const LossAndGradients r = reproject_with_gradients(f);
    EXPECT_TRUE(AllClose(r.loss, base.loss, 1e-12));
    EXPECT_TRUE(torch::equal(r.count, base.count));
    EXPECT_TRUE(AllClose(r.grad_x, base.grad_x, 1e-10));
    // L(-q) = L(q), so the gradient at -q is minus the gradient at q.
    EXPECT_TRUE(AllClose(r.grad_q, (flip & 1) ? -base.grad_q : base.grad_q, 1e-10));
  }

  const auto p = make_poses(16, 42);
  EXPECT_TRUE(AllClose(ops::orientation_loss(p.q_pred, -p.q_label),
                       ops::orientation_loss(p.q_pred, p.q_label), 1e-12));
  EXPECT_TRUE(AllClose(ops::beta_loss(p.x_pred, p.q_pred, p.x_label, -p.q_label),
                       ops::beta_loss(p.x_pred, p.q_pred, p.x_label, p.q_label), 1e-12));
  const auto s_x = torch::tensor(0.0, torch::kDouble), s_q = torch::tensor(-3.0, torch::kDouble);
  EXPECT_TRUE(AllClose(ops::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, -p.q_label, s_x, s_q),
                       ops::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, p.q_label, s_x, s_q),
                       1e-12));
  const at::Tensor angle = ops::quaternion_angle_error(p.q_pred, p.q_label);
  EXPECT_TRUE(AllClose(ops::quaternion_angle_error(-p.q_pred, p.q_label), angle, 1e-12));
  EXPECT_TRUE(AllClose(ops::quaternion_angle_error(p.q_pred, -p.q_label), angle, 1e-12));
  EXPECT_TRUE(AllClose(ops::quaternion_angle_error(p.q_label, -3.0 * p.q_label),
                       torch::zeros({16}, torch::kDouble), 1e-6));
  // A 90 degree rotation about z, and labels on the w = 0 boundary.
  const auto identity = torch::tensor({{1.0, 0.0, 0.0, 0.0}}, torch::kDouble);
  const auto quarter = torch::tensor({{std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)}}, torch::kDouble);
  EXPECT_NEAR(ops::quaternion_angle_error(identity, quarter).item<double>(), 90.0, 1e-12);
  const auto w0 = torch::tensor({{0.0, 0.6, -0.8, 0.0}}, torch::kDouble);
  const auto q = torch::tensor({{0.1, 0.5, -0.7, 0.2}}, torch::kDouble);
  EXPECT_TRUE(AllClose(ops::orientation_loss(q, -w0), ops::orientation_loss(q, w0), 1e-12));
}

// ---- images without a usable point --------------------------------------------------------

TEST(TorchOpsEdgeCases, ImageWithoutUsablePointGivesZeroLossCountAndGradient) {
  // Images: 0 normal, 1 no points at all, 2 only points behind the cameras, 3 only points
  // far outside the image, 4 normal.
  ReprojectionBatch s = make_reprojection_batch({60, 0, 12, 9, 40}, 43);
  auto points = s.points.clone();
  const auto offsets = s.offsets;
  for (int64_t b : {2, 3}) {
    const at::Tensor c = s.x_label[b].contiguous(), qv = s.q_label[b].contiguous();
    const double* centre = c.data_ptr<double>();
    const double* q = qv.data_ptr<double>();
    const double q_inverse[4] = {q[0], -q[1], -q[2], -q[3]};
    for (int64_t i = offsets[b].item<int64_t>(); i < offsets[b + 1].item<int64_t>(); ++i) {
      const double z = 2.0 + static_cast<double>(i % 5);
      // Behind: depth -z. Outside: 50 focal lengths off the axis, about 10^4 pixels away.
      const double p_cam[3] = {b == 3 ? 50.0 * z : 0.1, 0.2, b == 2 ? -z : z};
      double g[3];
      geomloss::quaternion_rotate_point(q_inverse, p_cam, g);
      for (int k = 0; k < 3; ++k) points[i][k] = g[k] + centre[k];
    }
  }
  s.points = points;
  const LossAndGradients r = reproject_with_gradients(s);
  const auto count = r.count;
  EXPECT_GT(count[0].item<int64_t>(), 0);
  EXPECT_GT(count[4].item<int64_t>(), 0);
  for (int64_t b : {1, 2, 3}) {
    SCOPED_TRACE("image " + std::to_string(b));
    EXPECT_EQ(count[b].item<int64_t>(), 0);
    EXPECT_EQ(r.loss[b].item<double>(), 0.0);
    EXPECT_TRUE(torch::equal(r.grad_x[b], torch::zeros({3}, torch::kDouble)));
    EXPECT_TRUE(torch::equal(r.grad_q[b], torch::zeros({4}, torch::kDouble)));
  }
  EXPECT_TRUE(torch::isfinite(r.loss).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(r.grad_x).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(r.grad_q).all().item<bool>());
  EXPECT_GT(r.grad_x[0].abs().sum().item<double>(), 0.0);

  // Also every norm, the no-grad path, and a batch without any point.
  for (const char* norm : {"l2", "l2sq", "huber:5", "tukey:20"}) {
    const LossAndGradients n = reproject_with_gradients(s, norm);
    EXPECT_TRUE(torch::isfinite(n.grad_q).all().item<bool>()) << norm;
    EXPECT_EQ(n.loss[2].item<double>(), 0.0) << norm;
  }
  const auto [plain_loss, plain_count] = reproject(s);
  EXPECT_TRUE(torch::equal(plain_loss, r.loss));
  const ReprojectionBatch empty = make_reprojection_batch({0, 0}, 44);
  const LossAndGradients e = reproject_with_gradients(empty);
  EXPECT_TRUE(torch::equal(e.loss, torch::zeros({2}, torch::kDouble)));
  EXPECT_TRUE(torch::equal(e.count, torch::zeros({2}, torch::kLong)));
  EXPECT_TRUE(torch::equal(e.grad_q, torch::zeros({2, 4}, torch::kDouble)));
}

// ---- NaN / Inf ----------------------------------------------------------------------------

TEST(TorchOpsEdgeCases, NanOrInfInputMessageNamesTheArgument) {
  const ReprojectionBatch s = make_reprojection_batch({5, 7}, 45);
  const std::vector<std::pair<std::string, at::Tensor ReprojectionBatch::*>> fields = {
      {"x_pred", &ReprojectionBatch::x_pred},         {"q_pred", &ReprojectionBatch::q_pred},
      {"x_label", &ReprojectionBatch::x_label},       {"q_label", &ReprojectionBatch::q_label},
      {"points", &ReprojectionBatch::points},         {"intrinsics", &ReprojectionBatch::intrinsics}};
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    for (const auto& [name, field] : fields) {
      SCOPED_TRACE(name + " = " + std::to_string(bad));
      ReprojectionBatch b = s;
      b.*field = (s.*field).clone();
      (b.*field).view({-1})[1] = bad;
      expect_error([&] { reproject(b); },
                   {"reprojection_loss: " + name + " contains NaN or Inf"});
      // Also when a gradient is needed (the Autograd kernel path).
      b.x_pred = b.x_pred.clone().set_requires_grad(true);
      expect_error([&] { reproject(b); },
                   {"reprojection_loss: " + name + " contains NaN or Inf"});
    }
  }
  // Image bounds may be infinite (an untested side), never NaN, never reversed.
  ReprojectionBatch b = s;
  b.image_bounds = s.image_bounds.clone();
  b.image_bounds.view({-1})[1] = std::nan("");
  expect_error([&] { reproject(b); }, {"reprojection_loss: image_bounds contains NaN"});
  b.image_bounds = s.image_bounds.clone();
  b.image_bounds[1][0] = 500;  // u_min above u_max
  expect_error([&] { reproject(b); }, {"reprojection_loss: image_bounds[1] = (500, ", "must have u_min <= u_max"});
  b.image_bounds = s.image_bounds.clone();
  b.image_bounds.index_put_({torch::indexing::Slice(), 0}, -HUGE_VAL);
  b.image_bounds.index_put_({torch::indexing::Slice(), 1}, HUGE_VAL);
  EXPECT_NO_THROW(reproject(b));
  const auto p = make_poses(3, 46);
  const auto nan_row = [](at::Tensor t) {
    t = t.clone();
    t[2][1] = std::nan("");
    return t;
  };
  expect_error([&] { ops::position_loss(p.x_pred, nan_row(p.x_label)); },
               {"position_loss: x_label contains NaN or Inf"});
  expect_error([&] { ops::orientation_loss(nan_row(p.q_pred), p.q_label); },
               {"orientation_loss: q_pred contains NaN or Inf"});
  expect_error([&] { ops::beta_loss(p.x_pred, p.q_pred, p.x_label, nan_row(p.q_label)); },
               {"beta_loss: q_label contains NaN or Inf"});
  expect_error(
      [&] {
        ops::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, p.q_label,
                                torch::tensor(HUGE_VAL, torch::kDouble),
                                torch::tensor(0.0, torch::kDouble));
      },
      {"homoscedastic_loss: s_x contains NaN or Inf"});
  expect_error([&] { ops::quaternion_angle_error(p.q_pred, nan_row(p.q_label)); },
               {"quaternion_angle_error: q2 contains NaN or Inf"});
  expect_error([&] { reproject(s, "l1", std::nan("")); },
               {"reprojection_loss: margin must be finite"});
  expect_error([&] { ops::beta_loss(p.x_pred, p.q_pred, p.x_label, p.q_label, HUGE_VAL); },
               {"beta_loss: beta must be finite"});
}

// ---- shapes -------------------------------------------------------------------------------

TEST(TorchOpsEdgeCases, MismatchedShapesMessageNamesTheArgument) {
  const ReprojectionBatch s = make_reprojection_batch({5, 7, 3}, 47);
  auto with = [&](at::Tensor ReprojectionBatch::*field, at::Tensor value) {
    ReprojectionBatch b = s;
    b.*field = value;
    return b;
  };
  expect_error([&] { reproject(with(&ReprojectionBatch::q_pred, s.q_pred.narrow(1, 0, 3))); },
               {"reprojection_loss: q_pred must have shape [B, 4] = [3, 4]", "got [3, 3]"});
  expect_error([&] { reproject(with(&ReprojectionBatch::x_label, s.x_label.narrow(0, 0, 2))); },
               {"reprojection_loss: x_label must have shape [B, 3] = [3, 3]", "got [2, 3]"});
  expect_error([&] { reproject(with(&ReprojectionBatch::x_pred, s.x_pred.reshape({-1}))); },
               {"reprojection_loss: x_pred must have shape [B, 3]", "got [9]"});
  expect_error([&] { reproject(with(&ReprojectionBatch::points, s.points.narrow(1, 0, 2))); },
               {"reprojection_loss: points must have shape [P, 3]"});
  expect_error(
      [&] { reproject(with(&ReprojectionBatch::intrinsics, s.intrinsics.narrow(1, 0, 3))); },
      {"reprojection_loss: intrinsics must have shape [B, 4]"});
  expect_error(
      [&] { reproject(with(&ReprojectionBatch::image_bounds, s.image_bounds.narrow(0, 0, 1))); },
      {"reprojection_loss: image_bounds must have shape [B, 4]"});
  expect_error([&] { reproject(with(&ReprojectionBatch::offsets, s.offsets.narrow(0, 0, 3))); },
               {"reprojection_loss: offsets must have shape [B + 1] = [4]", "got [3]"});

  const auto p = make_poses(4, 48);
  expect_error([&] { ops::position_loss(p.x_pred, p.x_label.narrow(0, 0, 3)); },
               {"position_loss: x_label must have shape [B, 3] = [4, 3]"});
  expect_error([&] { ops::orientation_loss(p.q_pred, p.x_label); },
               {"orientation_loss: q_label must have shape [B, 4]"});
  expect_error([&] { ops::quaternion_angle_error(p.q_pred.narrow(0, 0, 2), p.q_label); },
               {"quaternion_angle_error: q2 must have shape [B, 4] = [2, 4]"});
  expect_error(
      [&] {
        ops::homoscedastic_loss(p.x_pred, p.q_pred, p.x_label, p.q_label,
                                torch::zeros({2}, torch::kDouble),
                                torch::zeros({}, torch::kDouble));
      },
      {"homoscedastic_loss: s_x must be a 0-dim or [1] tensor, got shape [2]"});
}

// ---- offsets ------------------------------------------------------------------------------

TEST(TorchOpsEdgeCases, OffsetsNotEndingAtNumberOfPoints) {
  ReprojectionBatch s = make_reprojection_batch({5, 7}, 49);
  s.offsets = torch::tensor({int64_t{0}, int64_t{5}, int64_t{11}}, torch::kLong);
  expect_error([&] { reproject(s); },
               {"reprojection_loss: offsets must end at P = 12 (the number of points)",
                "offsets[B] = 11"});
  s.offsets = torch::tensor({int64_t{0}, int64_t{5}, int64_t{13}}, torch::kLong);
  expect_error([&] { reproject(s); }, {"reprojection_loss: offsets must end at P = 12"});
}

TEST(TorchOpsEdgeCases, OffsetsMustStartAtZeroAndNotDecrease) {
  ReprojectionBatch s = make_reprojection_batch({5, 7, 2}, 50);
  s.offsets = torch::tensor({int64_t{1}, int64_t{5}, int64_t{12}, int64_t{14}}, torch::kLong);
  expect_error([&] { reproject(s); }, {"reprojection_loss: offsets[0] must be 0, got 1"});
  s.offsets = torch::tensor({int64_t{0}, int64_t{9}, int64_t{7}, int64_t{14}}, torch::kLong);
  expect_error([&] { reproject(s); },
               {"reprojection_loss: offsets must be non-decreasing", "offsets[1] = 9"});
  s.offsets = torch::tensor({0, 5, 12, 14}, torch::kInt);
  expect_error([&] { reproject(s); }, {"reprojection_loss: offsets must be int64, got Int"});
}

// ---- other checks -------------------------------------------------------------------------

TEST(TorchOpsEdgeCases, DtypeMismatchNamesTheArgument) {
  ReprojectionBatch s = make_reprojection_batch({5, 7}, 51);
  ReprojectionBatch b = s;
  b.points = s.points.to(torch::kFloat);
  expect_error([&] { reproject(b); },
               {"reprojection_loss: points has dtype Float but x_pred has Double"});
  b = s;
  b.x_pred = s.x_pred.to(torch::kHalf);
  expect_error([&] { reproject(b); },
               {"reprojection_loss: x_pred must be float32 or float64, got Half"});
  // Integer image bounds are accepted.
  b = s;
  b.image_bounds = s.image_bounds.to(torch::kLong);
  EXPECT_TRUE(torch::equal(std::get<0>(reproject(b)), std::get<0>(reproject(s))));
}

TEST(TorchOpsEdgeCases, ZeroQuaternionNormAndFocalLengthAreRejected) {
  ReprojectionBatch s = make_reprojection_batch({5, 7}, 52);
  ReprojectionBatch b = s;
  b.q_pred = s.q_pred.clone();
  b.q_pred[1].zero_();
  expect_error([&] { reproject(b); }, {"reprojection_loss: q_pred[1] has zero"});
  b = s;
  b.intrinsics = s.intrinsics.clone();
  b.intrinsics[0][1] = 0.0;
  expect_error([&] { reproject(b); },
               {"reprojection_loss: intrinsics[0] must have positive focal lengths"});
  expect_error([&] { reproject(s, "l3"); }, {"reprojection_loss: unknown norm 'l3'"});
  expect_error([&] { reproject(s, "huber:-1"); }, {"reprojection_loss: huber delta"});
  const auto p = make_poses(2, 53);
  expect_error([&] { ops::quaternion_angle_error(p.q_pred, torch::zeros({2, 4}, torch::kDouble)); },
               {"quaternion_angle_error: q2[0] has zero"});
}

TEST(TorchOpsEdgeCases, NonContiguousInputsAreAccepted) {
  const ReprojectionBatch s = make_reprojection_batch({30, 20}, 54);
  ReprojectionBatch b = s;
  b.points = s.points.t().contiguous().t();  // same values, column-major
  b.q_pred = s.q_pred.t().contiguous().t();
  ASSERT_FALSE(b.points.is_contiguous());
  const LossAndGradients r = reproject_with_gradients(b);
  const LossAndGradients e = reproject_with_gradients(s);
  EXPECT_TRUE(torch::equal(r.loss, e.loss));
  EXPECT_TRUE(torch::equal(r.grad_q, e.grad_q));
}

TEST(TorchOpsEdgeCases, DoubleBackwardIsRefused) {
  const auto p = make_poses(3, 55);
  const auto x = p.x_pred.clone().set_requires_grad(true);
  const auto loss = ops::position_loss(x, p.x_label, "l2sq").sum();
  expect_error([&] { torch::autograd::grad({loss}, {x}, {}, true, /*create_graph=*/true); },
               {"position_loss: double backward (create_graph=True) is not supported"});
}

}  // namespace
