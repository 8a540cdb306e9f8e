// Shared helpers of the LibTorch op tests: a random but realistic packed reprojection batch,
// a random pose batch, the autograd-versus-central-difference check and tensor comparison.
// Test-only; nothing here is part of the library.
#pragma once

#include <gtest/gtest.h>
#include <torch/autograd.h>
#include <torch/types.h>
#include <torch/utils.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "geomloss/quaternion.h"

namespace geomloss_torch_test {

inline at::Tensor from_values(const std::vector<double>& values, std::vector<int64_t> shape,
                              at::ScalarType dtype = at::kDouble) {
  return torch::tensor(values, torch::kDouble).reshape(shape).to(dtype);
}

// A batch of B poses: labels random (either hemisphere), predictions near them, with the
// predicted quaternion scaled by a random factor (the ops normalise it).
struct PoseBatch {
  at::Tensor x_pred, q_pred, x_label, q_label;
};

inline PoseBatch make_poses(int64_t batch, std::uint64_t seed, at::ScalarType dtype = at::kDouble,
                            double noise = 0.1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-5.0, 5.0), scale(0.5, 2.0);
  std::vector<double> xp, qp, xl, ql;
  for (int64_t b = 0; b < batch; ++b) {
    double q[4], n2 = 0;
    for (double& v : q) {
      v = normal(rng);
      n2 += v * v;
    }
    const double s = scale(rng);
    for (int i = 0; i < 3; ++i) {
      const double c = uniform(rng);
      xl.push_back(c);
      xp.push_back(c + noise * normal(rng));
    }
    for (double v : q) {
      ql.push_back(v / std::sqrt(n2));
      qp.push_back(s * (v / std::sqrt(n2) + 0.3 * noise * normal(rng)));
    }
  }
  return {from_values(xp, {batch, 3}, dtype), from_values(qp, {batch, 4}, dtype),
          from_values(xl, {batch, 3}, dtype), from_values(ql, {batch, 4}, dtype)};
}

// A packed batch for reprojection_loss. Each image's points are drawn in its label camera:
// pixels over [-40, width + 40] (so some fall outside the image), depths 1..20, and about
// 10 % behind the camera; the predicted pose is the label perturbed.
struct ReprojectionBatch {
  at::Tensor x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds;
};

inline ReprojectionBatch make_reprojection_batch(const std::vector<int64_t>& counts,
                                                 std::uint64_t seed,
                                                 at::ScalarType dtype = at::kDouble,
                                                 double noise = 0.05) {
  const int64_t batch = static_cast<int64_t>(counts.size());
  PoseBatch poses = make_poses(batch, seed, at::kDouble, noise);
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const at::Tensor xl = poses.x_label.contiguous(), ql = poses.q_label.contiguous();
  std::vector<double> points, intrinsics, bounds;
  std::vector<int64_t> offsets{0};
  for (int64_t b = 0; b < batch; ++b) {
    const double fx = 180 + 40 * unit(rng), fy = 180 + 40 * unit(rng);
    const double width = b % 2 ? 240 : 224, height = b % 2 ? 200 : 224;
    const double cx = width / 2 + 5 * (unit(rng) - 0.5), cy = height / 2 + 5 * (unit(rng) - 0.5);
    intrinsics.insert(intrinsics.end(), {fx, fy, cx, cy});
    bounds.insert(bounds.end(), {0, width, 0, height});
    const double* c = xl.data_ptr<double>() + 3 * b;
    const double* q = ql.data_ptr<double>() + 4 * b;
    const double q_inverse[4] = {q[0], -q[1], -q[2], -q[3]};
    for (int64_t i = 0; i < counts[b]; ++i) {
      const double u = -40 + (width + 80) * unit(rng), v = -40 + (height + 80) * unit(rng);
      const double z = unit(rng) < 0.1 ? -0.5 - 4 * unit(rng) : 1 + 19 * unit(rng);
      const double p_cam[3] = {(u - cx) / fx * z, (v - cy) / fy * z, z};
      double g[3];
      geomloss::quaternion_rotate_point(q_inverse, p_cam, g);
      for (int k = 0; k < 3; ++k) points.push_back(g[k] + c[k]);
    }
    offsets.push_back(offsets.back() + counts[b]);
  }
  const int64_t num_points = offsets.back();
  return {poses.x_pred.to(dtype),
          poses.q_pred.to(dtype),
          poses.x_label.to(dtype),
          poses.q_label.to(dtype),
          num_points ? from_values(points, {num_points, 3}, dtype) : torch::zeros({0, 3}, dtype),
          torch::tensor(offsets, torch::kLong),
          from_values(intrinsics, {batch, 4}, dtype),
          from_values(bounds, {batch, 4}, dtype)};
}

// |actual - expected| <= tolerance * max(1, |expected|) elementwise, reported with the worst
// element.
inline ::testing::AssertionResult AllClose(const at::Tensor& actual, const at::Tensor& expected,
                                           double tolerance) {
  if (!actual.defined() || !expected.defined()) {
    return ::testing::AssertionFailure() << "undefined tensor";
  }
  if (actual.sizes() != expected.sizes()) {
    return ::testing::AssertionFailure() << "shape " << actual.sizes() << " vs "
                                         << expected.sizes();
  }
  const at::Tensor a = actual.detach().to(at::kDouble).reshape({-1});
  const at::Tensor e = expected.detach().to(at::kDouble).reshape({-1});
  const at::Tensor excess = (a - e).abs() - tolerance * e.abs().clamp_min(1.0);
  if (a.numel() == 0 || excess.max().item<double>() <= 0) return ::testing::AssertionSuccess();
  const int64_t i = excess.argmax().item<int64_t>();
  return ::testing::AssertionFailure() << "element " << i << ": " << a[i].item<double>()
                                       << " vs expected " << e[i].item<double>() << " (tolerance "
                                       << tolerance << " relative)";
}

using TensorFn = std::function<at::Tensor(const std::vector<at::Tensor>&)>;

// Autograd gradients of sum_b w_b f(inputs)_b (fixed weights w) with respect to inputs[i],
// i in wrt. Returns them in the order of wrt.
inline std::vector<at::Tensor> autograd_gradients(const TensorFn& f, std::vector<at::Tensor> inputs,
                                                  const std::vector<size_t>& wrt) {
  std::vector<at::Tensor> vars;
  for (size_t i : wrt) {
    inputs[i] = inputs[i].detach().clone().set_requires_grad(true);
    vars.push_back(inputs[i]);
  }
  const at::Tensor out = f(inputs);
  const at::Tensor w = torch::linspace(0.5, 1.5, out.numel(), out.options()).reshape(out.sizes());
  return torch::autograd::grad({(out * w).sum()}, vars);
}

// Compares autograd_gradients with central differences of the same weighted sum, with step h,
// element by element (the forward of each difference runs without autograd).
inline void expect_gradients_match_central_differences(const TensorFn& f,
                                                       const std::vector<at::Tensor>& inputs,
                                                       const std::vector<size_t>& wrt,
                                                       double h = 1e-6, double tolerance = 1e-6) {
  const std::vector<at::Tensor> analytic = autograd_gradients(f, inputs, wrt);
  torch::NoGradGuard no_grad;
  auto weighted = [&](const std::vector<at::Tensor>& in) {
    const at::Tensor out = f(in);
    const at::Tensor w =
        torch::linspace(0.5, 1.5, out.numel(), out.options()).reshape(out.sizes());
    return (out * w).sum().item<double>();
  };
  for (size_t k = 0; k < wrt.size(); ++k) {
    const at::Tensor base = inputs[wrt[k]].detach().contiguous();
    at::Tensor numeric = torch::zeros_like(base, torch::kDouble);
    for (int64_t e = 0; e < base.numel(); ++e) {
      std::vector<at::Tensor> in = inputs;
      at::Tensor plus = base.clone(), minus = base.clone();
      plus.view({-1})[e] += h;
      minus.view({-1})[e] -= h;
      in[wrt[k]] = plus;
      const double fp = weighted(in);
      in[wrt[k]] = minus;
      const double fm = weighted(in);
      numeric.view({-1})[e] = (fp - fm) / (2 * h);
    }
    ASSERT_TRUE(analytic[k].defined()) << "input " << wrt[k] << " got no gradient";
    EXPECT_TRUE(AllClose(analytic[k], numeric, tolerance)) << "input " << wrt[k];
  }
}

}  // namespace geomloss_torch_test
