// The loops behind the LibTorch ops, over raw, contiguous, already validated buffers. Each
// evaluates the core functors of include/geomloss/ once per sample (or image):
//   - with T = S (float or double) when `jacobian` is null: values only;
//   - with T = ceres::Jet<S, N> when `jacobian` is set: the same functor, seeded per sample,
//     gives the value and the derivatives of that sample's loss with respect to its N
//     differentiable inputs, written as row b of a [B, N] Jacobian.
// Nothing here includes LibTorch, so this file compiles in seconds; the torch kernels
// (ops_cpu.cpp) call these functions on [begin, end) slices from at::parallel_for.
#pragma once

#include <cstdint>

#include "geomloss/norms.h"
#include "geomloss/reprojection.h"

namespace geomloss::torch_ops::kernels {

// Columns of the per-sample Jacobians.
inline constexpr int kPositionParams = 3;       // x_pred
inline constexpr int kOrientationParams = 4;    // q_pred (w, x, y, z)
inline constexpr int kPoseParams = 7;           // x_pred (3), q_pred (4)
inline constexpr int kHomoscedasticParams = 9;  // x_pred (3), q_pred (4), s_x, s_q
inline constexpr int kAngleParams = 8;          // q1 (4), q2 (4)

template <typename S>
void position_loss(const S* x_pred, const S* x_label, const Norm& norm, std::int64_t begin,
                   std::int64_t end, S* loss, S* jacobian);

template <typename S>
void orientation_loss(const S* q_pred, const S* q_label, const Norm& norm, std::int64_t begin,
                      std::int64_t end, S* loss, S* jacobian);

template <typename S>
void beta_loss(const S* x_pred, const S* q_pred, const S* x_label, const S* q_label,
               double beta, const Norm& norm, std::int64_t begin, std::int64_t end, S* loss,
               S* jacobian);

template <typename S>
void homoscedastic_loss(const S* x_pred, const S* q_pred, const S* x_label, const S* q_label,
                        S s_x, S s_q, const Norm& norm, std::int64_t begin, std::int64_t end,
                        S* loss, S* jacobian);

// Degrees; derivatives with respect to both quaternions.
template <typename S>
void quaternion_angle_error(const S* q1, const S* q2, std::int64_t begin, std::int64_t end,
                            S* angle, S* jacobian);

// A packed batch of B images: image b sees points[offsets[b] .. offsets[b+1]).
template <typename S>
struct ReprojectionBatch {
  const S* x_pred = nullptr;           // [B, 3] predicted camera centres
  const S* q_pred = nullptr;           // [B, 4] predicted world-to-camera (w, x, y, z)
  const S* x_label = nullptr;          // [B, 3]
  const S* q_label = nullptr;          // [B, 4]
  const S* points = nullptr;           // [P, 3] world points, concatenated over images
  const std::int64_t* offsets = nullptr;  // [B + 1], offsets[0] = 0, offsets[B] = P
  const S* intrinsics = nullptr;       // [B, 4] fx, fy, cx, cy (pixels, or 1 1 0 0 for K = I)
  const double* image_bounds = nullptr;  // [B, 4] u_min, u_max, v_min, v_max (K's coordinates)
  ReprojectionOptions options;
};

// loss[b] = mean over the used points of image b of ||r||_g, count[b] = number used
// (geomloss::image_reprojection_loss); jacobian (nullable) is [B, 7] over x_pred, q_pred.
template <typename S>
void reprojection_loss(const ReprojectionBatch<S>& batch, std::int64_t begin, std::int64_t end,
                       S* loss, std::int64_t* count, S* jacobian);

}  // namespace geomloss::torch_ops::kernels
