// See kernels.h. Every loop calls the core functors; the Jet path only seeds the inputs and
// reads the result, so the derivatives come from the same code as the values.
#include "kernels.h"

#include <ceres/jet.h>

#include "geomloss/pose_losses.h"
#include "geomloss/projection.h"
#include "geomloss/quaternion.h"

namespace geomloss::torch_ops::kernels {
namespace {

// The Jet type of the per-image reprojection gradient: 7 derivatives (centre 3, quaternion 4)
// padded to 8, so that Eigen stores the infinitesimal part in whole SIMD packets (8 floats =
// two SSE packets; 7 would be scalar code). Column 7 is never seeded and stays 0.
// The scalar is the input's: float32 batches run in Jet<float, 8>, which also makes the value
// of the Jet pass bit-identical to the plain float pass.
constexpr int kReprojectionJetSize = 8;

// values[i] + e_{first + i}: input i of a sample becomes derivative direction first + i.
template <typename J, typename S>
void seed(const S* values, int n, int first, J* out) {
  for (int i = 0; i < n; ++i) out[i] = J(values[i], first + i);
}

// Writes a Jet's value and its first n derivatives.
template <typename J, typename S>
void store(const J& result, int n, S* value, S* jacobian_row) {
  *value = static_cast<S>(result.a);
  for (int i = 0; i < n; ++i) jacobian_row[i] = static_cast<S>(result.v[i]);
}

}  // namespace

template <typename S>
void position_loss(const S* x_pred, const S* x_label, const Norm& norm, std::int64_t begin,
                   std::int64_t end, S* loss, S* jacobian) {
  constexpr int N = kPositionParams;
  for (std::int64_t b = begin; b < end; ++b) {
    if (jacobian == nullptr) {
      loss[b] = geomloss::position_loss(x_pred + 3 * b, x_label + 3 * b, norm);
      continue;
    }
    using J = ceres::Jet<S, N>;
    J x[3];
    seed(x_pred + 3 * b, 3, 0, x);
    store(geomloss::position_loss(x, x_label + 3 * b, norm), N, loss + b, jacobian + N * b);
  }
}

template <typename S>
void orientation_loss(const S* q_pred, const S* q_label, const Norm& norm, std::int64_t begin,
                      std::int64_t end, S* loss, S* jacobian) {
  constexpr int N = kOrientationParams;
  for (std::int64_t b = begin; b < end; ++b) {
    if (jacobian == nullptr) {
      loss[b] = geomloss::orientation_loss(q_pred + 4 * b, q_label + 4 * b, norm);
      continue;
    }
    using J = ceres::Jet<S, N>;
    J q[4];
    seed(q_pred + 4 * b, 4, 0, q);
    store(geomloss::orientation_loss(q, q_label + 4 * b, norm), N, loss + b, jacobian + N * b);
  }
}

template <typename S>
void beta_loss(const S* x_pred, const S* q_pred, const S* x_label, const S* q_label,
               double beta, const Norm& norm, std::int64_t begin, std::int64_t end, S* loss,
               S* jacobian) {
  constexpr int N = kPoseParams;
  for (std::int64_t b = begin; b < end; ++b) {
    if (jacobian == nullptr) {
      loss[b] = geomloss::beta_weighted_loss(
          geomloss::position_loss(x_pred + 3 * b, x_label + 3 * b, norm),
          geomloss::orientation_loss(q_pred + 4 * b, q_label + 4 * b, norm), beta);
      continue;
    }
    using J = ceres::Jet<S, N>;
    J x[3], q[4];
    seed(x_pred + 3 * b, 3, 0, x);
    seed(q_pred + 4 * b, 4, 3, q);
    const J result = geomloss::beta_weighted_loss(
        geomloss::position_loss(x, x_label + 3 * b, norm),
        geomloss::orientation_loss(q, q_label + 4 * b, norm), beta);
    store(result, N, loss + b, jacobian + N * b);
  }
}

template <typename S>
void homoscedastic_loss(const S* x_pred, const S* q_pred, const S* x_label, const S* q_label,
                        S s_x, S s_q, const Norm& norm, std::int64_t begin, std::int64_t end,
                        S* loss, S* jacobian) {
  constexpr int N = kHomoscedasticParams;
  for (std::int64_t b = begin; b < end; ++b) {
    if (jacobian == nullptr) {
      loss[b] = geomloss::homoscedastic_loss(
          geomloss::position_loss(x_pred + 3 * b, x_label + 3 * b, norm),
          geomloss::orientation_loss(q_pred + 4 * b, q_label + 4 * b, norm), s_x, s_q);
      continue;
    }
    using J = ceres::Jet<S, N>;
    J x[3], q[4];
    seed(x_pred + 3 * b, 3, 0, x);
    seed(q_pred + 4 * b, 4, 3, q);
    const J sx(s_x, 7), sq(s_q, 8);
    const J result = geomloss::homoscedastic_loss(
        geomloss::position_loss(x, x_label + 3 * b, norm),
        geomloss::orientation_loss(q, q_label + 4 * b, norm), sx, sq);
    store(result, N, loss + b, jacobian + N * b);
  }
}

template <typename S>
void quaternion_angle_error(const S* q1, const S* q2, std::int64_t begin, std::int64_t end,
                            S* angle, S* jacobian) {
  constexpr int N = kAngleParams;
  for (std::int64_t b = begin; b < end; ++b) {
    if (jacobian == nullptr) {
      angle[b] = geomloss::quaternion_angle_deg(q1 + 4 * b, q2 + 4 * b);
      continue;
    }
    using J = ceres::Jet<S, N>;
    J a[4], c[4];
    seed(q1 + 4 * b, 4, 0, a);
    seed(q2 + 4 * b, 4, 4, c);
    store(geomloss::quaternion_angle_deg(a, c), N, angle + b, jacobian + N * b);
  }
}

// flatten: GCC's default inlining budget leaves the core's per-point calls
// (project_point, project_camera_point, Eigen's loops over the Jet's derivatives) out of
// line; inlining everything into this loop makes the Jet pass about 1.6x faster (float) and
// 2.5x faster (double), measured with bench/reprojection_op_bench.
template <typename S>
[[gnu::flatten]] void reprojection_loss(const ReprojectionBatch<S>& batch, std::int64_t begin,
                                        std::int64_t end, S* loss, std::int64_t* count,
                                        S* jacobian) {
  for (std::int64_t b = begin; b < end; ++b) {
    const S* k = batch.intrinsics + 4 * b;
    const PinholeIntrinsics K{k[0], k[1], k[2], k[3]};
    const double* v = batch.image_bounds + 4 * b;
    const ImageBounds bounds(v[0], v[1], v[2], v[3]);
    const std::int64_t first = batch.offsets[b];
    const std::int64_t n = batch.offsets[b + 1] - first;
    const S* points = batch.points + 3 * first;
    // The label camera is a constant: plain scalars, transform computed once per image.
    const WorldToCamera<S> label = world_to_camera(batch.x_label + 3 * b, batch.q_label + 4 * b);
    if (jacobian == nullptr) {
      const WorldToCamera<S> pred = world_to_camera(batch.x_pred + 3 * b, batch.q_pred + 4 * b);
      loss[b] = image_reprojection_loss(pred, label, K, bounds, points, n, batch.options,
                                        count + b);
      continue;
    }
    // The predicted transform is built once per image as a Jet; per point the core then
    // costs Jet-times-constant products (transform_point) plus the projection and the norm.
    using J = ceres::Jet<S, kReprojectionJetSize>;
    J x[3], q[4];
    seed(batch.x_pred + 3 * b, 3, 0, x);
    seed(batch.q_pred + 4 * b, 4, 3, q);
    const WorldToCamera<J> pred = world_to_camera(x, q);
    const J result =
        image_reprojection_loss(pred, label, K, bounds, points, n, batch.options, count + b);
    store(result, kPoseParams, loss + b, jacobian + kPoseParams * b);
  }
}

#define GEOMLOSS_INSTANTIATE_KERNELS(S)                                                        \
  template void position_loss<S>(const S*, const S*, const Norm&, std::int64_t, std::int64_t, \
                                 S*, S*);                                                      \
  template void orientation_loss<S>(const S*, const S*, const Norm&, std::int64_t,            \
                                    std::int64_t, S*, S*);                                     \
  template void beta_loss<S>(const S*, const S*, const S*, const S*, double, const Norm&,     \
                             std::int64_t, std::int64_t, S*, S*);                              \
  template void homoscedastic_loss<S>(const S*, const S*, const S*, const S*, S, S,           \
                                      const Norm&, std::int64_t, std::int64_t, S*, S*);        \
  template void quaternion_angle_error<S>(const S*, const S*, std::int64_t, std::int64_t, S*, \
                                          S*);                                                 \
  template void reprojection_loss<S>(const ReprojectionBatch<S>&, std::int64_t, std::int64_t, \
                                     S*, std::int64_t*, S*);

GEOMLOSS_INSTANTIATE_KERNELS(float)
GEOMLOSS_INSTANTIATE_KERNELS(double)
#undef GEOMLOSS_INSTANTIATE_KERNELS

}  // namespace geomloss::torch_ops::kernels
