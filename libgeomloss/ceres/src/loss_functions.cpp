#include "geomloss/ceres/loss_functions.h"

#include <cmath>
#include <stdexcept>

namespace geomloss::ceres_adapter {

std::unique_ptr<ceres::LossFunction> make_loss_function(const std::string& name, double scale) {
  if (name == "none") return nullptr;
  const bool known = name == "huber" || name == "soft_l1" || name == "cauchy" ||
                     name == "arctan" || name == "tukey";
  if (!known) {
    throw std::invalid_argument("unknown robust loss '" + name + "'; expected one of " +
                                kLossFunctionNames);
  }
  if (!(scale > 0) || !std::isfinite(scale)) {
    throw std::invalid_argument("robust loss '" + name +
                                "': scale must be a finite positive number, got " +
                                std::to_string(scale));
  }
  if (name == "huber") return std::make_unique<ceres::HuberLoss>(scale);
  if (name == "soft_l1") return std::make_unique<ceres::SoftLOneLoss>(scale);
  if (name == "cauchy") return std::make_unique<ceres::CauchyLoss>(scale);
  if (name == "arctan") return std::make_unique<ceres::ArctanLoss>(scale);
  return std::make_unique<ceres::TukeyLoss>(scale);
}

std::unique_ptr<ceres::LossFunction> loss_function_for_norm(const Norm& norm) {
  switch (norm.kind) {
    case NormKind::kSquaredL2:
      // 0.5 * (2 s) = |r|^2.
      return std::make_unique<ceres::ScaledLoss>(nullptr, 2.0, ceres::TAKE_OWNERSHIP);
    case NormKind::kHuber:
      // 0.5 rho = 0.5 |r|^2 inside delta, delta (|r| - 0.5 delta) outside.
      return std::make_unique<ceres::HuberLoss>(norm.parameter);
    case NormKind::kTukey:
      // 0.5 rho = c^2/6 (1 - (1 - |r|^2/c^2)^3) inside c, c^2/6 outside.
      return std::make_unique<ceres::TukeyLoss>(norm.parameter);
    case NormKind::kL1:
      throw std::invalid_argument(
          "norm 'l1' has no Ceres loss: |r_1| + |r_2| depends on the residual's axes, a "
          "Ceres loss sees only |r|^2; use l2sq, huber or tukey");
    case NormKind::kL2:
      throw std::invalid_argument(
          "norm 'l2' has no Ceres loss: |r| has an infinite slope in |r|^2 at r = 0, where a "
          "converged solution sits; use l2sq, huber or tukey");
  }
  throw std::invalid_argument("loss_function_for_norm: unknown norm '" + norm.name() + "'");
}

}  // namespace geomloss::ceres_adapter
