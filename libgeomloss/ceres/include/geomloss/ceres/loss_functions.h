// Robust losses for the Ceres adapter. Ceres minimises 0.5 * sum_i rho_i(|r_i|^2) over
// residual blocks r_i; a null LossFunction means rho(s) = s (plain least squares).
#pragma once

#include <memory>
#include <string>

#include <ceres/loss_function.h>

#include "geomloss/norms.h"

namespace geomloss::ceres_adapter {

// The names make_loss_function accepts, for messages and --help text.
inline constexpr const char* kLossFunctionNames = "none, huber, soft_l1, cauchy, arctan, tukey";

// A Ceres robust loss by name, scaled by `scale` (Ceres' parameter a, in the residual's
// units: pixels for the pose costs; residuals with |r| well below a are treated as plain
// squares):
//   "none"    -> nullptr (plain squares; scale ignored)
//   "huber"   -> ceres::HuberLoss(a)      "soft_l1" -> ceres::SoftLOneLoss(a)
//   "cauchy"  -> ceres::CauchyLoss(a)     "arctan"  -> ceres::ArctanLoss(a)
//   "tukey"   -> ceres::TukeyLoss(a)
// Throws std::invalid_argument on an unknown name (the message lists the valid ones) or,
// for a loss other than "none", a scale that is not finite and > 0. Pass the result to
// AddResidualBlock with .release(); one loss may be shared by many residual blocks.
std::unique_ptr<ceres::LossFunction> make_loss_function(const std::string& name, double scale);

// The Ceres loss whose cost 0.5 rho(|r|^2) equals the core's ||r||_g for the same r:
//   l2sq -> ScaledLoss(nullptr, 2), huber:delta -> HuberLoss(delta), tukey:c -> TukeyLoss(c).
// l1 and l2 have none (l1 depends on the residual's axes, not on |r|^2 alone; l2 = |r| has
// an infinite rho' at r = 0, where a converged solution sits) and throw
// std::invalid_argument saying so.
std::unique_ptr<ceres::LossFunction> loss_function_for_norm(const Norm& norm);

}  // namespace geomloss::ceres_adapter
