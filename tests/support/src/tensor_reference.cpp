// Plain-tensor versions of the losses (see geomloss/testing/tensor_reference.h). Written the way a PyTorch
// user would: batched tensor expressions, masks instead of branches, autograd for gradients.
#include "geomloss/testing/tensor_reference.h"

#include <cmath>

#include <ATen/ATen.h>

#include "geomloss/norms.h"

namespace geomloss::torch_reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

// sqrt(s) with value and derivative 0 at s <= 0 (no NaN from autograd at a zero residual).
at::Tensor safe_sqrt(const at::Tensor& s) {
  const at::Tensor positive = s > 0;
  return at::where(positive, at::sqrt(at::where(positive, s, at::ones_like(s))),
                   at::zeros_like(s));
}

at::Tensor column(const at::Tensor& t, int64_t i) { return t.select(-1, i); }

// Hamilton product of [B, 4] quaternions (w, x, y, z).
at::Tensor quaternion_product(const at::Tensor& a, const at::Tensor& b) {
  const auto aw = column(a, 0), ax = column(a, 1), ay = column(a, 2), az = column(a, 3);
  const auto bw = column(b, 0), bx = column(b, 1), by = column(b, 2), bz = column(b, 3);
  return at::stack({aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                    aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw},
                   -1);
}

at::Tensor normalized(const at::Tensor& q) { return q / q.norm(2, -1, /*keepdim=*/true); }

}  // namespace

at::Tensor norm_last_dim(const at::Tensor& r, const std::string& text) {
  const Norm norm = Norm::parse(text);
  switch (norm.kind) {
    case NormKind::kL1:
      return r.abs().sum(-1);
    case NormKind::kL2:
      return safe_sqrt((r * r).sum(-1));
    case NormKind::kSquaredL2:
      return (r * r).sum(-1);
    case NormKind::kHuber: {
      const double d = norm.parameter;
      const at::Tensor s = (r * r).sum(-1);
      return at::where(s <= d * d, 0.5 * s, d * (safe_sqrt(s) - 0.5 * d));
    }
    case NormKind::kTukey: {
      const double c2 = norm.parameter * norm.parameter;
      const at::Tensor s = (r * r).sum(-1);
      const at::Tensor u = 1.0 - s / c2;
      return at::where(s >= c2, at::full_like(s, c2 / 6.0), (c2 / 6.0) * (1.0 - u * u * u));
    }
  }
  return r.abs().sum(-1);
}

at::Tensor rotation_matrices(const at::Tensor& q_in) {
  const at::Tensor q = normalized(q_in);
  const auto w = column(q, 0), x = column(q, 1), y = column(q, 2), z = column(q, 3);
  const at::Tensor rows = at::stack(
      {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
      -1);
  return rows.reshape({q.size(0), 3, 3});
}

at::Tensor canonical_unit_quaternions(const at::Tensor& q_in) {
  const at::Tensor q = normalized(q_in);
  const auto w = column(q, 0), x = column(q, 1), y = column(q, 2), z = column(q, 3);
  const at::Tensor negate =
      (w < 0) | ((w == 0) & ((x < 0) | ((x == 0) & ((y < 0) | ((y == 0) & (z < 0))))));
  return at::where(negate.unsqueeze(-1), -q, q);
}

at::Tensor position_loss(const at::Tensor& x_pred, const at::Tensor& x_label,
                         const std::string& norm) {
  return norm_last_dim(x_label - x_pred, norm);
}

at::Tensor orientation_loss(const at::Tensor& q_pred, const at::Tensor& q_label,
                            const std::string& norm) {
  return norm_last_dim(canonical_unit_quaternions(q_label) - normalized(q_pred), norm);
}

at::Tensor beta_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                     const at::Tensor& x_label, const at::Tensor& q_label, double beta,
                     const std::string& norm) {
  return position_loss(x_pred, x_label, norm) + beta * orientation_loss(q_pred, q_label, norm);
}

at::Tensor homoscedastic_loss(const at::Tensor& x_pred, const at::Tensor& q_pred,
                              const at::Tensor& x_label, const at::Tensor& q_label,
                              const at::Tensor& s_x, const at::Tensor& s_q,
                              const std::string& norm) {
  const at::Tensor sx = s_x.reshape({});
  const at::Tensor sq = s_q.reshape({});
  return position_loss(x_pred, x_label, norm) * at::exp(-sx) + sx +
         orientation_loss(q_pred, q_label, norm) * at::exp(-sq) + sq;
}

at::Tensor quaternion_angle_error(const at::Tensor& q1, const at::Tensor& q2) {
  const at::Tensor conj = q1 * at::tensor({1.0, -1.0, -1.0, -1.0}, q1.options());
  const at::Tensor d = quaternion_product(conj, q2);
  const at::Tensor vec = d.narrow(-1, 1, 3);
  return 2.0 * at::atan2(safe_sqrt((vec * vec).sum(-1)), column(d, 0).abs()) * (180.0 / kPi);
}

std::tuple<at::Tensor, at::Tensor> reprojection_loss(
    const at::Tensor& x_pred, const at::Tensor& q_pred, const at::Tensor& x_label,
    const at::Tensor& q_label, const at::Tensor& points, const at::Tensor& offsets,
    const at::Tensor& intrinsics, const at::Tensor& image_bounds, const std::string& norm,
    double margin, double min_depth) {
  const int64_t B = x_pred.size(0);
  const at::Tensor counts = offsets.narrow(0, 1, B) - offsets.narrow(0, 0, B);
  const int64_t slots = B > 0 ? counts.max().item<int64_t>() : 0;

  // The packed points laid out as a padded [B, slots, 3] batch (a mask marks the real ones),
  // so that every image's transform is one batched matrix product and the per-image mean
  // a reduction over dimension 1. (Gathering a [P, 3, 3] rotation per point instead is
  // several times slower.)
  const at::Tensor image = at::repeat_interleave(counts);                    // [P]
  const at::Tensor slot = at::arange(points.size(0), offsets.options()) -
                          offsets.index_select(0, image);                    // [P]
  const at::Tensor flat = image * slots + slot;
  const at::Tensor padded =
      at::zeros({B * slots, 3}, points.options()).index_copy(0, flat, points).view({B, slots, 3});
  const at::Tensor real = at::zeros({B * slots}, points.options().dtype(at::kBool))
                              .index_fill(0, flat, true)
                              .view({B, slots});

  // Camera coordinates R (g - x), [B, slots, 3], for both cameras.
  auto camera_points = [&](const at::Tensor& x, const at::Tensor& q) {
    return at::bmm(padded - x.unsqueeze(1), rotation_matrices(q).transpose(1, 2));
  };
  const at::Tensor p_pred = camera_points(x_pred, q_pred);
  const at::Tensor p_label = camera_points(x_label, q_label);

  const at::Tensor fx = intrinsics.narrow(1, 0, 1), fy = intrinsics.narrow(1, 1, 1);  // [B, 1]
  const at::Tensor cx = intrinsics.narrow(1, 2, 1), cy = intrinsics.narrow(1, 3, 1);
  const at::Tensor in_front =
      real & (column(p_pred, 2) > min_depth) & (column(p_label, 2) > min_depth);
  // Pixels, [B, slots, 2]; points behind a camera get a harmless depth so nothing is NaN.
  auto pixels = [&](const at::Tensor& p) {
    const at::Tensor z = at::where(in_front, column(p, 2), at::ones_like(column(p, 2)));
    return at::stack({fx * column(p, 0) / z + cx, fy * column(p, 1) / z + cy}, -1);
  };
  const at::Tensor uv_pred = pixels(p_pred);
  const at::Tensor uv_label = pixels(p_label);

  const at::Tensor uv = uv_pred.detach();
  // A side at +-inf is untested (a NaN coordinate passes it); a finite one rejects NaN.
  const at::Tensor bounds = image_bounds.to(at::kDouble);
  auto inside = [&](const at::Tensor& x, int64_t lo_col, int64_t hi_col) {
    const at::Tensor lo = bounds.narrow(1, lo_col, 1), hi = bounds.narrow(1, hi_col, 1);  // [B, 1]
    const at::Tensor xd = x.to(at::kDouble);
    return (at::isinf(lo) | (xd >= lo - margin)) & (at::isinf(hi) | (xd <= hi + margin));
  };
  const at::Tensor inside_u = inside(column(uv, 0), 0, 1);
  const at::Tensor inside_v = inside(column(uv, 1), 2, 3);
  const at::Tensor used = in_front & inside_u & inside_v;                   // [B, slots]

  const at::Tensor per_point = norm_last_dim(uv_pred - uv_label, norm);     // [B, slots]
  const at::Tensor sum = at::where(used, per_point, at::zeros_like(per_point)).sum(1);
  const at::Tensor count = used.sum(1).to(offsets.scalar_type());
  return {sum / count.clamp_min(1).to(sum.scalar_type()), count};
}

}  // namespace geomloss::torch_reference
