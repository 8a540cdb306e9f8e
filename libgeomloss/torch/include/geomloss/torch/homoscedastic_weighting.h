// The paper's learned homoscedastic weighting (eq. (3), in its log-variance form eq. (4)) as a torch::nn::Module:
//   L = L_x exp(-s_x) + s_x + L_q exp(-s_q) + s_q,
// with s_x and s_q registered parameters (s = log sigma^2), learned with the network and
// initialised to the paper's s_x = 0, s_q = -3. forward() calls geomloss::homoscedastic_loss.
#pragma once

#include <string>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

namespace geomloss::torch_ops {

struct HomoscedasticWeightingOptions {
  double s_x = 0.0;
  double s_q = -3.0;
  std::string norm = "l1";  // as geomloss::Norm::parse
};

class HomoscedasticWeightingImpl : public torch::nn::Module {
 public:
  explicit HomoscedasticWeightingImpl(HomoscedasticWeightingOptions options = {});

  // The batch mean of the per-sample loss (a 0-dim tensor of the inputs' dtype). The
  // parameters are cast to the inputs' dtype inside (a differentiable cast), so float64
  // inputs work without converting the module.
  torch::Tensor forward(const torch::Tensor& x_pred, const torch::Tensor& q_pred,
                        const torch::Tensor& x_label, const torch::Tensor& q_label);

  // The per-sample loss [B].
  torch::Tensor per_sample(const torch::Tensor& x_pred, const torch::Tensor& q_pred,
                           const torch::Tensor& x_label, const torch::Tensor& q_label);

  const HomoscedasticWeightingOptions& options() const { return options_; }

  torch::Tensor s_x;  // 0-dim, float32 unless the module is converted
  torch::Tensor s_q;

 private:
  HomoscedasticWeightingOptions options_;
};

TORCH_MODULE(HomoscedasticWeighting);

}  // namespace geomloss::torch_ops
