// C++ entry points of the geomloss LibTorch operators. Each calls the registered operator
// geomloss::<name> through the dispatcher, so C++ and Python (torch.ops.geomloss.<name>
// after torch.ops.load_library("libgeomloss_torch.so")) run the same kernels.
//
// Conventions (docs/losses.md): a pose is (x, q), x the camera centre in world coordinates,
// q a Hamilton quaternion (w, x, y, z) rotating world into camera coordinates; a world point
// g is seen at pixel K R(q) (g - x). Norms: "l1" (default), "l2", "l2sq", "huber[:delta]",
// "tukey[:c]" (geomloss::Norm::parse).
//
// Inputs: CPU tensors, all floating inputs of one dtype (float32 for training, float64 for
// gradcheck); non-contiguous inputs are copied. NaN/Inf, a zero quaternion, a wrong shape or
// dtype fails with a c10::Error whose message names the operator and the argument.
//
// Outputs are per sample ([B]); a trainer takes the mean.
//
// Gradients (autograd): they flow to x_pred, q_pred, s_x, s_q, and to both q1 and q2 of
// quaternion_angle_error. Labels, points, offsets, intrinsics and image sizes are treated as
// constants: they never receive a gradient (None / undefined), even if they require grad.
// Derivatives come from the same core functors evaluated with ceres::Jet (one Jet pass in
// forward when a gradient is needed, saving only the [B, N] Jacobian). Double backward is not
// supported.
#pragma once

#include <string>
#include <tuple>

#include <ATen/core/Tensor.h>

namespace geomloss::torch_ops {

// || x_label - x_pred ||_g per sample. x_pred, x_label [B, 3] -> [B].
at::Tensor position_loss(const at::Tensor& x_pred, const at::Tensor& x_label,
                         const std::string& norm = "l1");

// || q_label - q_pred / |q_pred| ||_g per sample; the label is normalised and put on the
// w >= 0 hemisphere (q_label and -q_label give the same loss). q_pred, q_label [B, 4] -> [B].
at::Tensor orientation_loss(const at::Tensor& q_pred, const at::Tensor& q_label,
                            const std::string& norm = "l1");

// L_x + beta L_q (paper eq. (2)). -> [B].
at::Tensor beta_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                     const at::Tensor& x_label, const at::Tensor& q_label, double beta = 500.0,
                     const std::string& norm = "l1");

// L_x exp(-s_x) + s_x + L_q exp(-s_q) + s_q (paper eq. (4), the log-variance form of eq. (3));
// s_x, s_q are 0-dim or [1] tensors of the batch's dtype and receive gradients. -> [B].
at::Tensor homoscedastic_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                              const at::Tensor& x_label, const at::Tensor& q_label,
                              const at::Tensor& s_x, const at::Tensor& s_q,
                              const std::string& norm = "l1");

// Geodesic angle between the rotations of q1 and q2 in degrees, in [0, 180]; q and -q are the
// same rotation; neither needs to be unit. q1, q2 [B, 4] -> [B].
at::Tensor quaternion_angle_error(const at::Tensor& q1, const at::Tensor& q2);

// Reprojection loss over a packed batch of B images (paper section 3.3.4, eq. (7)):
//   x_pred, x_label [B, 3]; q_pred, q_label [B, 4];
//   points [P, 3] world points, image b's are points[offsets[b] .. offsets[b+1]);
//   offsets [B + 1] int64, offsets[0] = 0, non-decreasing, offsets[B] = P;
//   intrinsics [B, 4] (fx, fy, cx, cy), fx, fy > 0: the image's pixel intrinsics, or
//   (1, 1, 0, 0) for the paper's K = I;
//   image_bounds [B, 4] (u_min, u_max, v_min, v_max) in the coordinates of those intrinsics,
//   any real or integer dtype: (0, w, 0, h) for a w x h image in pixels; with K = I the same
//   image in normalised coordinates, (-cx/fx, (w - cx)/fx, -cy/fy, (h - cy)/fy)
//   (geomloss::ImageBounds::normalised); +-inf leaves a side untested; no NaN.
// Returns (loss [B], count [B] int64): loss[b] is the mean over image b's used points of the
// norm of pi(x_pred, q_pred, g) - pi(x_label, q_label, g) (L1: |du| + |dv|); count[b] the
// number used. A point is used when it lies in front of both cameras and its predicted
// projection is within [u_min - margin, u_max + margin] x [v_min - margin, v_max + margin]
// (margin in the same units). An image with no used point gives loss 0 and count 0 (and a
// zero gradient). q and -q give the same loss.
std::tuple<at::Tensor, at::Tensor> reprojection_loss(
    const at::Tensor& x_pred, const at::Tensor& q_pred, const at::Tensor& x_label,
    const at::Tensor& q_label, const at::Tensor& points, const at::Tensor& offsets,
    const at::Tensor& intrinsics, const at::Tensor& image_bounds,
    const std::string& norm = "l1", double margin = 0.0);

}  // namespace geomloss::torch_ops
