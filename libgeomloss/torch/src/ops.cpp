// C++ wrappers over the dispatcher (include/geomloss/torch/ops.h) and the
// HomoscedasticWeighting module.
#include "geomloss/torch/ops.h"

#include <torch/types.h>

#include "geomloss/torch/homoscedastic_weighting.h"
#include "op_signatures.h"

namespace geomloss::torch_ops {

namespace sig = signatures;

at::Tensor position_loss(const at::Tensor& x_pred, const at::Tensor& x_label,
                         const std::string& norm) {
  static const auto op = sig::handle<sig::PositionLoss>("geomloss::position_loss");
  return op.call(x_pred, x_label, norm);
}

at::Tensor orientation_loss(const at::Tensor& q_pred, const at::Tensor& q_label,
                            const std::string& norm) {
  static const auto op = sig::handle<sig::OrientationLoss>("geomloss::orientation_loss");
  return op.call(q_pred, q_label, norm);
}

at::Tensor beta_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                     const at::Tensor& x_label, const at::Tensor& q_label, double beta,
                     const std::string& norm) {
  static const auto op = sig::handle<sig::BetaLoss>("geomloss::beta_loss");
  return op.call(x_pred, q_pred, x_label, q_label, beta, norm);
}

at::Tensor homoscedastic_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                              const at::Tensor& x_label, const at::Tensor& q_label,
                              const at::Tensor& s_x, const at::Tensor& s_q,
                              const std::string& norm) {
  static const auto op = sig::handle<sig::HomoscedasticLoss>("geomloss::homoscedastic_loss");
  return op.call(x_pred, q_pred, x_label, q_label, s_x, s_q, norm);
}

at::Tensor quaternion_angle_error(const at::Tensor& q1, const at::Tensor& q2) {
  static const auto op =
      sig::handle<sig::QuaternionAngleError>("geomloss::quaternion_angle_error");
  return op.call(q1, q2);
}

std::tuple<at::Tensor, at::Tensor> reprojection_loss(
    const at::Tensor& x_pred, const at::Tensor& q_pred, const at::Tensor& x_label,
    const at::Tensor& q_label, const at::Tensor& points, const at::Tensor& offsets,
    const at::Tensor& intrinsics, const at::Tensor& image_bounds, const std::string& norm,
    double margin) {
  static const auto op = sig::handle<sig::ReprojectionLoss>("geomloss::reprojection_loss");
  return op.call(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds,
                 norm, margin);
}

HomoscedasticWeightingImpl::HomoscedasticWeightingImpl(HomoscedasticWeightingOptions options)
    : options_(std::move(options)) {
  s_x = register_parameter("s_x", torch::full({}, options_.s_x));
  s_q = register_parameter("s_q", torch::full({}, options_.s_q));
}

torch::Tensor HomoscedasticWeightingImpl::per_sample(const torch::Tensor& x_pred,
                                                     const torch::Tensor& q_pred,
                                                     const torch::Tensor& x_label,
                                                     const torch::Tensor& q_label) {
  return homoscedastic_loss(x_pred, q_pred, x_label, q_label, s_x.to(x_pred.scalar_type()),
                            s_q.to(x_pred.scalar_type()), options_.norm);
}

torch::Tensor HomoscedasticWeightingImpl::forward(const torch::Tensor& x_pred,
                                                  const torch::Tensor& q_pred,
                                                  const torch::Tensor& x_label,
                                                  const torch::Tensor& q_label) {
  return per_sample(x_pred, q_pred, x_label, q_label).mean();
}

}  // namespace geomloss::torch_ops
