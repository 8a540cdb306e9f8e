// The C++ signatures of the geomloss:: operators, shared by the CPU kernels (ops_cpu.cpp),
// the Autograd kernels (ops_autograd.cpp) and the C++ wrappers (ops.cpp). The dispatcher
// refuses a call or a kernel whose C++ signature differs from the one registered first, so
// all three spell them from here. The schemas themselves are in ops_cpu.cpp
// (TORCH_LIBRARY(geomloss, m)).
#pragma once

#include <tuple>

#include <ATen/core/Tensor.h>
#include <ATen/core/dispatch/Dispatcher.h>
#include <c10/util/string_view.h>

namespace geomloss::torch_ops::signatures {

using Tensor = at::Tensor;
using Str = c10::string_view;

// Public operators.
using PositionLoss = Tensor(const Tensor& x_pred, const Tensor& x_label, Str norm);
using OrientationLoss = Tensor(const Tensor& q_pred, const Tensor& q_label, Str norm);
using BetaLoss = Tensor(const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label,
                        const Tensor& q_label, double beta, Str norm);
using HomoscedasticLoss = Tensor(const Tensor& x_pred, const Tensor& q_pred,
                                 const Tensor& x_label, const Tensor& q_label,
                                 const Tensor& s_x, const Tensor& s_q, Str norm);
using QuaternionAngleError = Tensor(const Tensor& q1, const Tensor& q2);
using ReprojectionLoss = std::tuple<Tensor, Tensor>(
    const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label, const Tensor& q_label,
    const Tensor& points, const Tensor& offsets, const Tensor& intrinsics,
    const Tensor& image_bounds, Str norm, double margin);

// Internal operators (CPU only): the value and the per-sample Jacobian [B, N] in one Jet
// pass. The Autograd kernels call them when a gradient is needed.
using PositionLossJacobian = std::tuple<Tensor, Tensor>(const Tensor&, const Tensor&, Str);
using OrientationLossJacobian = std::tuple<Tensor, Tensor>(const Tensor&, const Tensor&, Str);
using BetaLossJacobian = std::tuple<Tensor, Tensor>(const Tensor&, const Tensor&,
                                                    const Tensor&, const Tensor&, double, Str);
using HomoscedasticLossJacobian = std::tuple<Tensor, Tensor>(const Tensor&, const Tensor&,
                                                             const Tensor&, const Tensor&,
                                                             const Tensor&, const Tensor&, Str);
using QuaternionAngleErrorJacobian = std::tuple<Tensor, Tensor>(const Tensor&, const Tensor&);
using ReprojectionLossJacobian = std::tuple<Tensor, Tensor, Tensor>(
    const Tensor&, const Tensor&, const Tensor&, const Tensor&, const Tensor&, const Tensor&,
    const Tensor&, const Tensor&, Str, double);

// The typed handle of geomloss::<name> (looked up once per call site by the callers).
template <typename Signature>
c10::TypedOperatorHandle<Signature> handle(const char* name) {
  return c10::Dispatcher::singleton().findSchemaOrThrow(name, "").typed<Signature>();
}

}  // namespace geomloss::torch_ops::signatures
