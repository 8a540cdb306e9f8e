#include "step_loss.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geomloss/torch/ops.h"

namespace geomloss::trainers {

LocalLoss local_loss(LossKind loss, const TrainSettings& s, const ReprojectionPoints& rule, const PoseOutput& out,
                     const Batch& b, torch_ops::HomoscedasticWeighting& weighting) {
  const auto x = out.x.to(torch::kCPU);
  const auto q = out.q.to(torch::kCPU);
  LocalLoss r;
  r.images = static_cast<double>(x.size(0));
  r.count = r.images;
  switch (loss) {
    case LossKind::kBeta:
      r.numerator = torch_ops::beta_loss(x, q, b.x, b.q, s.beta, s.norm).sum();
      break;
    case LossKind::kSigma:
      r.numerator = weighting->per_sample(x, q, b.x, b.q).sum();
      break;
    case LossKind::kReprojection:
    case LossKind::kWeightedReprojection: {
      auto [per_image, count] = torch_ops::reprojection_loss(
          x, q, b.x, b.q, b.points, b.offsets, b.intrinsics, b.image_bounds, s.norm, s.margin);
      const ReprojectionTerms t = reprojection_terms(per_image, count, b.offsets, rule.over_visible);
      if (loss == LossKind::kReprojection) {
        r.numerator = t.numerator;
        r.count = t.images;
      } else {
        r.numerator = weighting->per_sample(x, q, b.x, b.q).sum();
        r.numerator_g = t.numerator;
        r.count_g = t.images;
      }
      r.points_used = count.sum().item<double>();
      r.points_total = static_cast<double>(b.points.size(0));
      break;
    }
  }
  torch::NoGradGuard no_grad;
  r.loss_x_sum = torch_ops::position_loss(x, b.x, s.norm).sum();
  r.loss_q_sum = torch_ops::orientation_loss(q, b.q, s.norm).sum();
  return r;
}

StepLosses single_process_loss(LossKind loss, const LocalLoss& l, bool poisoned) {
  StepLosses r;
  r.loss = l.numerator / std::max(1.0, l.count);
  r.value = poisoned ? std::numeric_limits<double>::quiet_NaN() : r.loss.item<double>();
  if (loss == LossKind::kReprojection) r.loss_reprojection = r.value;
  if (l.numerator_g.defined()) {
    r.loss_g_share = l.numerator_g / std::max(1.0, l.count_g);
    r.loss_reprojection = r.loss_g_share.item<double>();
  }
  r.loss_x = (l.loss_x_sum / l.images).item<double>();
  r.loss_q = (l.loss_q_sum / l.images).item<double>();
  r.points_used = l.points_total > 0 ? l.points_used / l.points_total : 0.0;
  return r;
}

StepLosses data_parallel_loss(LossKind loss, const LocalLoss& l, bool poisoned, Communicator& comm) {
  enum { kNumerator, kCount, kNumeratorG, kCountG, kLossX, kLossQ, kImages, kPointsUsed, kPointsTotal, kFlags };
  const int n = comm.world_size();
  torch::Tensor terms = torch::zeros({kFlags + n}, torch::kFloat64);
  {
    auto t = terms.accessor<double, 1>();
    t[kNumerator] = l.numerator.item<double>();
    t[kCount] = l.count;
    t[kNumeratorG] = l.numerator_g.defined() ? l.numerator_g.item<double>() : 0.0;
    t[kCountG] = l.count_g;
    t[kLossX] = l.loss_x_sum.item<double>();
    t[kLossQ] = l.loss_q_sum.item<double>();
    t[kImages] = l.images;
    t[kPointsUsed] = l.points_used;
    t[kPointsTotal] = l.points_total;
    t[kFlags + comm.rank()] = poisoned || !std::isfinite(t[kNumerator]) || !std::isfinite(t[kNumeratorG]) ? 1.0 : 0.0;
  }
  comm.all_reduce_sum(terms);
  auto t = terms.accessor<double, 1>();
  StepLosses r;
  const double count = std::max(1.0, t[kCount]);
  r.loss = l.numerator / count;
  r.value = t[kNumerator] / count;
  for (int k = 0; k < n; ++k) {
    if (t[kFlags + k] != 0) r.nonfinite_ranks.push_back(k);
  }
  if (!r.nonfinite_ranks.empty()) r.value = std::numeric_limits<double>::quiet_NaN();
  if (loss == LossKind::kReprojection) r.loss_reprojection = r.value;
  if (l.numerator_g.defined()) {
    const double count_g = std::max(1.0, t[kCountG]);
    r.loss_g_share = l.numerator_g / count_g;
    r.loss_reprojection = t[kNumeratorG] / count_g;
  }
  r.loss_x = t[kLossX] / t[kImages];
  r.loss_q = t[kLossQ] / t[kImages];
  r.points_used = t[kPointsTotal] > 0 ? t[kPointsUsed] / t[kPointsTotal] : 0.0;
  return r;
}

void add_learned_reprojection(StepLosses& l, const torch::Tensor& s_g, int ranks) {
  const torch::Tensor s = s_g.to(l.loss_g_share.scalar_type());
  l.loss = l.loss + l.loss_g_share * torch::exp(-s) + s / static_cast<double>(ranks);
  const double sv = s_g.item<double>();
  if (std::isfinite(l.value)) l.value += l.loss_reprojection * std::exp(-sv) + sv;
}

}  // namespace geomloss::trainers
