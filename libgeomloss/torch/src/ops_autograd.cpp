// Autograd kernels of the geomloss:: operators (TORCH_LIBRARY_IMPL(geomloss, Autograd, m)).
//
// When a gradient is needed, forward calls the internal CPU operator _<op>_jacobian, which
// evaluates the core functor once with ceres::Jet seeded per sample: that gives the value
// and the sample's derivatives [B, N] together, and the Jacobian is all that is saved for
// backward (minimal save_for_backward; measured faster than a value pass in forward plus a
// Jet pass in backward, see bench/reprojection_op_bench.cpp). Backward is then
// grad_output[b] * jacobian[b, :].
//
// Gradients flow to the predictions (x_pred, q_pred), to s_x and s_q, and to both quaternions
// of quaternion_angle_error. Labels, points, offsets, intrinsics and image sizes are
// constants: their gradients are undefined (None in Python), even when they require grad.
// Double backward (create_graph=True) is refused with a clear error, since the saved
// Jacobian is not itself differentiable.
#include <tuple>

#include <ATen/ATen.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/library.h>

#include "op_signatures.h"

namespace geomloss::torch_ops {
namespace {

using at::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;
namespace sig = signatures;
using sig::Str;

bool needs_grad(const Tensor& t) {
  return at::GradMode::is_enabled() && t.defined() && t.requires_grad();
}

void check_cpu(const char* op, const char* name, const Tensor& t) {
  TORCH_CHECK(t.defined(), op, ": ", name, " is undefined");
  TORCH_CHECK(t.device().is_cpu(), op, ": ", name, " must be a CPU tensor, got device ",
              t.device());
}

void no_double_backward(const char* op) {
  TORCH_CHECK(!at::GradMode::is_enabled(), op,
              ": double backward (create_graph=True) is not supported; the gradient is a "
              "Jacobian evaluated with ceres::Jet in forward and is not itself differentiable");
}

// grad[b] * jacobian[b, first .. first + n), or undefined when that input needs no gradient.
Tensor rows_times(bool needed, const Tensor& grad, const Tensor& jacobian, std::int64_t first,
                  std::int64_t n) {
  if (!needed) return Tensor();
  return grad.unsqueeze(1) * jacobian.narrow(1, first, n);
}

// grad . jacobian[:, column], shaped like a 0-dim or [1] scalar parameter.
Tensor dot_column(bool needed, const Tensor& grad, const Tensor& jacobian, std::int64_t column,
                  std::int64_t dim) {
  if (!needed) return Tensor();
  Tensor g = (grad * jacobian.select(1, column)).sum();
  return dim == 0 ? g : g.reshape({1});
}

#define GEOMLOSS_HANDLE(fn, Signature, name)                                  \
  const c10::TypedOperatorHandle<sig::Signature>& fn() {                      \
    static const auto h = sig::handle<sig::Signature>("geomloss::" name);     \
    return h;                                                                 \
  }
GEOMLOSS_HANDLE(position_op, PositionLoss, "position_loss")
GEOMLOSS_HANDLE(orientation_op, OrientationLoss, "orientation_loss")
GEOMLOSS_HANDLE(beta_op, BetaLoss, "beta_loss")
GEOMLOSS_HANDLE(homoscedastic_op, HomoscedasticLoss, "homoscedastic_loss")
GEOMLOSS_HANDLE(angle_op, QuaternionAngleError, "quaternion_angle_error")
GEOMLOSS_HANDLE(reprojection_op, ReprojectionLoss, "reprojection_loss")
GEOMLOSS_HANDLE(position_jac_op, PositionLossJacobian, "_position_loss_jacobian")
GEOMLOSS_HANDLE(orientation_jac_op, OrientationLossJacobian, "_orientation_loss_jacobian")
GEOMLOSS_HANDLE(beta_jac_op, BetaLossJacobian, "_beta_loss_jacobian")
GEOMLOSS_HANDLE(homoscedastic_jac_op, HomoscedasticLossJacobian, "_homoscedastic_loss_jacobian")
GEOMLOSS_HANDLE(angle_jac_op, QuaternionAngleErrorJacobian, "_quaternion_angle_error_jacobian")
GEOMLOSS_HANDLE(reprojection_jac_op, ReprojectionLossJacobian, "_reprojection_loss_jacobian")
#undef GEOMLOSS_HANDLE

// ---- autograd::Function per operator ------------------------------------------------------

struct PositionLossFunction : public torch::autograd::Function<PositionLossFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x_pred, const Tensor& x_label,
                        Str norm) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [loss, jacobian] = position_jac_op().call(x_pred, x_label, norm);
    ctx->save_for_backward({jacobian});
    return loss;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("position_loss");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    return {rows_times(ctx->needs_input_grad(0), grads[0], jacobian, 0, 3), Tensor(), Tensor()};
  }
};

struct OrientationLossFunction : public torch::autograd::Function<OrientationLossFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& q_pred, const Tensor& q_label,
                        Str norm) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [loss, jacobian] = orientation_jac_op().call(q_pred, q_label, norm);
    ctx->save_for_backward({jacobian});
    return loss;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("orientation_loss");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    return {rows_times(ctx->needs_input_grad(0), grads[0], jacobian, 0, 4), Tensor(), Tensor()};
  }
};

struct BetaLossFunction : public torch::autograd::Function<BetaLossFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x_pred, const Tensor& q_pred,
                        const Tensor& x_label, const Tensor& q_label, double beta, Str norm) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [loss, jacobian] = beta_jac_op().call(x_pred, q_pred, x_label, q_label, beta, norm);
    ctx->save_for_backward({jacobian});
    return loss;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("beta_loss");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    return {rows_times(ctx->needs_input_grad(0), grads[0], jacobian, 0, 3),
            rows_times(ctx->needs_input_grad(1), grads[0], jacobian, 3, 4),
            Tensor(),
            Tensor(),
            Tensor(),
            Tensor()};
  }
};

struct HomoscedasticLossFunction : public torch::autograd::Function<HomoscedasticLossFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& x_pred, const Tensor& q_pred,
                        const Tensor& x_label, const Tensor& q_label, const Tensor& s_x,
                        const Tensor& s_q, Str norm) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [loss, jacobian] =
        homoscedastic_jac_op().call(x_pred, q_pred, x_label, q_label, s_x, s_q, norm);
    ctx->save_for_backward({jacobian});
    ctx->saved_data["s_x_dim"] = s_x.dim();
    ctx->saved_data["s_q_dim"] = s_q.dim();
    return loss;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("homoscedastic_loss");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    const Tensor& g = grads[0];
    return {rows_times(ctx->needs_input_grad(0), g, jacobian, 0, 3),
            rows_times(ctx->needs_input_grad(1), g, jacobian, 3, 4),
            Tensor(),
            Tensor(),
            dot_column(ctx->needs_input_grad(4), g, jacobian, 7,
                       ctx->saved_data["s_x_dim"].toInt()),
            dot_column(ctx->needs_input_grad(5), g, jacobian, 8,
                       ctx->saved_data["s_q_dim"].toInt()),
            Tensor()};
  }
};

struct AngleErrorFunction : public torch::autograd::Function<AngleErrorFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& q1, const Tensor& q2) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [angle, jacobian] = angle_jac_op().call(q1, q2);
    ctx->save_for_backward({jacobian});
    return angle;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("quaternion_angle_error");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    return {rows_times(ctx->needs_input_grad(0), grads[0], jacobian, 0, 4),
            rows_times(ctx->needs_input_grad(1), grads[0], jacobian, 4, 4)};
  }
};

struct ReprojectionLossFunction : public torch::autograd::Function<ReprojectionLossFunction> {
  static variable_list forward(AutogradContext* ctx, const Tensor& x_pred, const Tensor& q_pred,
                               const Tensor& x_label, const Tensor& q_label,
                               const Tensor& points, const Tensor& offsets,
                               const Tensor& intrinsics, const Tensor& image_bounds, Str norm,
                               double margin) {
    at::AutoDispatchBelowADInplaceOrView guard;
    auto [loss, count, jacobian] = reprojection_jac_op().call(
        x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds, norm, margin);
    ctx->save_for_backward({jacobian});
    ctx->mark_non_differentiable({count});
    return {loss, count};
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    no_double_backward("reprojection_loss");
    const Tensor jacobian = ctx->get_saved_variables()[0];
    variable_list out(10);
    out[0] = rows_times(ctx->needs_input_grad(0), grads[0], jacobian, 0, 3);
    out[1] = rows_times(ctx->needs_input_grad(1), grads[0], jacobian, 3, 4);
    return out;
  }
};

// ---- Autograd kernels ---------------------------------------------------------------------
// Without a needed gradient they call the CPU kernel directly (values only, T = float/double).

Tensor position_loss_autograd(const Tensor& x_pred, const Tensor& x_label, Str norm) {
  check_cpu("position_loss", "x_pred", x_pred);
  check_cpu("position_loss", "x_label", x_label);
  if (needs_grad(x_pred)) return PositionLossFunction::apply(x_pred, x_label, norm);
  at::AutoDispatchBelowADInplaceOrView guard;
  return position_op().call(x_pred, x_label, norm);
}

Tensor orientation_loss_autograd(const Tensor& q_pred, const Tensor& q_label, Str norm) {
  check_cpu("orientation_loss", "q_pred", q_pred);
  check_cpu("orientation_loss", "q_label", q_label);
  if (needs_grad(q_pred)) return OrientationLossFunction::apply(q_pred, q_label, norm);
  at::AutoDispatchBelowADInplaceOrView guard;
  return orientation_op().call(q_pred, q_label, norm);
}

void check_pose_cpu(const char* op, const Tensor& x_pred, const Tensor& q_pred,
                    const Tensor& x_label, const Tensor& q_label) {
  check_cpu(op, "x_pred", x_pred);
  check_cpu(op, "q_pred", q_pred);
  check_cpu(op, "x_label", x_label);
  check_cpu(op, "q_label", q_label);
}

Tensor beta_loss_autograd(const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label,
                          const Tensor& q_label, double beta, Str norm) {
  check_pose_cpu("beta_loss", x_pred, q_pred, x_label, q_label);
  if (needs_grad(x_pred) || needs_grad(q_pred)) {
    return BetaLossFunction::apply(x_pred, q_pred, x_label, q_label, beta, norm);
  }
  at::AutoDispatchBelowADInplaceOrView guard;
  return beta_op().call(x_pred, q_pred, x_label, q_label, beta, norm);
}

Tensor homoscedastic_loss_autograd(const Tensor& x_pred, const Tensor& q_pred,
                                   const Tensor& x_label, const Tensor& q_label,
                                   const Tensor& s_x, const Tensor& s_q, Str norm) {
  check_pose_cpu("homoscedastic_loss", x_pred, q_pred, x_label, q_label);
  check_cpu("homoscedastic_loss", "s_x", s_x);
  check_cpu("homoscedastic_loss", "s_q", s_q);
  if (needs_grad(x_pred) || needs_grad(q_pred) || needs_grad(s_x) || needs_grad(s_q)) {
    return HomoscedasticLossFunction::apply(x_pred, q_pred, x_label, q_label, s_x, s_q, norm);
  }
  at::AutoDispatchBelowADInplaceOrView guard;
  return homoscedastic_op().call(x_pred, q_pred, x_label, q_label, s_x, s_q, norm);
}

Tensor quaternion_angle_error_autograd(const Tensor& q1, const Tensor& q2) {
  check_cpu("quaternion_angle_error", "q1", q1);
  check_cpu("quaternion_angle_error", "q2", q2);
  if (needs_grad(q1) || needs_grad(q2)) return AngleErrorFunction::apply(q1, q2);
  at::AutoDispatchBelowADInplaceOrView guard;
  return angle_op().call(q1, q2);
}

std::tuple<Tensor, Tensor> reprojection_loss_autograd(
    const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label, const Tensor& q_label,
    const Tensor& points, const Tensor& offsets, const Tensor& intrinsics,
    const Tensor& image_bounds, Str norm, double margin) {
  const char* op = "reprojection_loss";
  check_pose_cpu(op, x_pred, q_pred, x_label, q_label);
  check_cpu(op, "points", points);
  check_cpu(op, "offsets", offsets);
  check_cpu(op, "intrinsics", intrinsics);
  check_cpu(op, "image_bounds", image_bounds);
  if (needs_grad(x_pred) || needs_grad(q_pred)) {
    variable_list out = ReprojectionLossFunction::apply(
        x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds, norm, margin);
    return {out[0], out[1]};
  }
  at::AutoDispatchBelowADInplaceOrView guard;
  return reprojection_op().call(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                                image_bounds, norm, margin);
}

static_assert(std::is_same_v<decltype(position_loss_autograd), sig::PositionLoss>);
static_assert(std::is_same_v<decltype(orientation_loss_autograd), sig::OrientationLoss>);
static_assert(std::is_same_v<decltype(beta_loss_autograd), sig::BetaLoss>);
static_assert(std::is_same_v<decltype(homoscedastic_loss_autograd), sig::HomoscedasticLoss>);
static_assert(
    std::is_same_v<decltype(quaternion_angle_error_autograd), sig::QuaternionAngleError>);
static_assert(std::is_same_v<decltype(reprojection_loss_autograd), sig::ReprojectionLoss>);

}  // namespace
}  // namespace geomloss::torch_ops

TORCH_LIBRARY_IMPL(geomloss, Autograd, m) {
  using namespace geomloss::torch_ops;
  m.impl("position_loss", &position_loss_autograd);
  m.impl("orientation_loss", &orientation_loss_autograd);
  m.impl("beta_loss", &beta_loss_autograd);
  m.impl("homoscedastic_loss", &homoscedastic_loss_autograd);
  m.impl("quaternion_angle_error", &quaternion_angle_error_autograd);
  m.impl("reprojection_loss", &reprojection_loss_autograd);
}
