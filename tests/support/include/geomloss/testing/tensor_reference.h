// A second implementation of every geomloss operator, written with plain LibTorch tensor
// operations and differentiated by autograd. It shares no maths with the core functors
// (only Norm::parse, to read the norm string), so the tests compare the two for values and
// gradients, and bench/reprojection_op_bench.cpp measures the ops against it.
// Same arguments, shapes and conventions as geomloss/torch/ops.h; no input checks.
#pragma once

#include <string>
#include <tuple>

#include <ATen/core/Tensor.h>

namespace geomloss::torch_reference {

// The norm over the last dimension of r ([..., n] -> [...]), as geomloss::Norm.
at::Tensor norm_last_dim(const at::Tensor& r, const std::string& norm);

// [B, 3, 3] row-major world-to-camera rotations of the normalised quaternions q [B, 4].
at::Tensor rotation_matrices(const at::Tensor& q);

// q / |q| on the w >= 0 hemisphere (when w == 0, the first non-zero of x, y, z positive).
at::Tensor canonical_unit_quaternions(const at::Tensor& q);

at::Tensor position_loss(const at::Tensor& x_pred, const at::Tensor& x_label,
                         const std::string& norm = "l1");
at::Tensor orientation_loss(const at::Tensor& q_pred, const at::Tensor& q_label,
                            const std::string& norm = "l1");
at::Tensor beta_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                     const at::Tensor& x_label, const at::Tensor& q_label, double beta = 500.0,
                     const std::string& norm = "l1");
at::Tensor homoscedastic_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                              const at::Tensor& x_label, const at::Tensor& q_label,
                              const at::Tensor& s_x, const at::Tensor& s_q,
                              const std::string& norm = "l1");
at::Tensor quaternion_angle_error(const at::Tensor& q1, const at::Tensor& q2);

// (loss [B], count [B] int64), as geomloss::torch_ops::reprojection_loss.
std::tuple<at::Tensor, at::Tensor> reprojection_loss(
    const at::Tensor& x_pred, const at::Tensor& q_pred, const at::Tensor& x_label,
    const at::Tensor& q_label, const at::Tensor& points, const at::Tensor& offsets,
    const at::Tensor& intrinsics, const at::Tensor& image_bounds,
    const std::string& norm = "l1", double margin = 0.0, double min_depth = 1e-6);

}  // namespace geomloss::torch_reference
