// The geomloss:: operator schemas (TORCH_LIBRARY) and their CPU kernels: input checks, then
// the loops of kernels.cpp over at::parallel_for. The Autograd kernels are in
// ops_autograd.cpp; both are registered in this one shared library, which is what Python's
// torch.ops.load_library loads.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include <ATen/Dispatch.h>
#include <ATen/Parallel.h>
#include <ATen/core/Tensor.h>
#include <ATen/ops/empty.h>
#include <c10/util/Exception.h>
#include <torch/library.h>

#include "geomloss/norms.h"
#include "kernels.h"
#include "op_signatures.h"

namespace geomloss::torch_ops {
namespace {

using at::Tensor;
using signatures::Str;

// Samples per task for the cheap per-sample losses; images are parallelised one by one.
constexpr std::int64_t kPoseGrain = 1024;

std::string shape_text(c10::IntArrayRef sizes) {
  std::ostringstream out;
  out << '[';
  for (std::size_t i = 0; i < sizes.size(); ++i) out << (i ? ", " : "") << sizes[i];
  out << ']';
  return out.str();
}

// Checks of one operator's inputs. Every message starts with the operator's name and names
// the argument it is about, e.g. "reprojection_loss: x_pred contains NaN or Inf".
class Checker {
 public:
  explicit Checker(const char* op) : op_(op) {}

  // The first floating input fixes the batch size B (rows) and the dtype of all others.
  Tensor first(const char* name, const Tensor& t, std::int64_t columns) {
    defined_on_cpu(name, t);
    TORCH_CHECK(t.scalar_type() == at::kFloat || t.scalar_type() == at::kDouble, op_, ": ",
                name, " must be float32 or float64, got ", t.scalar_type());
    dtype_ = t.scalar_type();
    dtype_source_ = name;
    TORCH_CHECK(t.dim() == 2 && t.size(1) == columns, op_, ": ", name, " must have shape [B, ",
                columns, "], got ", shape_text(t.sizes()));
    batch_ = t.size(0);
    batch_source_ = name;
    return finite(name, t.contiguous());
  }

  // A floating input of shape [B, columns], or [P, columns] (any rows) when !batch_rows.
  Tensor rows(const char* name, const Tensor& t, std::int64_t columns, bool batch_rows = true) {
    same_dtype(name, t);
    if (batch_rows) {
      TORCH_CHECK(t.dim() == 2 && t.size(0) == batch_ && t.size(1) == columns, op_, ": ", name,
                  " must have shape [B, ", columns, "] = [", batch_, ", ", columns,
                  "] (B from ", batch_source_, "), got ", shape_text(t.sizes()));
    } else {
      TORCH_CHECK(t.dim() == 2 && t.size(1) == columns, op_, ": ", name, " must have shape [P, ",
                  columns, "], got ", shape_text(t.sizes()));
    }
    return finite(name, t.contiguous());
  }

  // A learned scalar: a 0-dim or [1] tensor of the batch's dtype.
  Tensor scalar(const char* name, const Tensor& t) {
    same_dtype(name, t);
    TORCH_CHECK(t.dim() <= 1 && t.numel() == 1, op_, ": ", name,
                " must be a 0-dim or [1] tensor, got shape ", shape_text(t.sizes()));
    return finite(name, t.contiguous());
  }

  // Each row of a [B, 4] quaternion tensor must have a positive, finite norm (the core
  // normalises it, and a zero quaternion is no rotation).
  template <typename S>
  void nonzero_quaternions(const char* name, const Tensor& q) {
    const S* data = q.data_ptr<S>();
    for (std::int64_t b = 0; b < q.size(0); ++b) {
      const S* r = data + 4 * b;
      const S n2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
      TORCH_CHECK(n2 > 0 && std::isfinite(n2), op_, ": ", name, "[", b,
                  "] has zero (or overflowing) norm; expected a non-zero quaternion (w, x, y, z)");
    }
  }

  Tensor offsets(const char* name, const Tensor& t, std::int64_t num_points) {
    defined_on_cpu(name, t);
    TORCH_CHECK(t.scalar_type() == at::kLong, op_, ": ", name, " must be int64, got ",
                t.scalar_type());
    TORCH_CHECK(t.dim() == 1 && t.size(0) == batch_ + 1, op_, ": ", name,
                " must have shape [B + 1] = [", batch_ + 1, "] (B from ", batch_source_,
                "), got ", shape_text(t.sizes()));
    Tensor c = t.contiguous();
    const std::int64_t* o = c.data_ptr<std::int64_t>();
    TORCH_CHECK(o[0] == 0, op_, ": ", name, "[0] must be 0, got ", o[0]);
    for (std::int64_t b = 0; b < batch_; ++b) {
      TORCH_CHECK(o[b] <= o[b + 1], op_, ": ", name, " must be non-decreasing, but ", name, "[",
                  b, "] = ", o[b], " > ", name, "[", b + 1, "] = ", o[b + 1]);
    }
    TORCH_CHECK(o[batch_] == num_points, op_, ": ", name, " must end at P = ", num_points,
                " (the number of points), but ", name, "[B] = ", o[batch_]);
    return c;
  }

  // (u_min, u_max, v_min, v_max) per image, any real or integer dtype, returned as float64:
  // no NaN; an infinite side is not tested; a finite side pair must not be reversed.
  Tensor image_bounds(const char* name, const Tensor& t) {
    defined_on_cpu(name, t);
    TORCH_CHECK(at::isFloatingType(t.scalar_type()) || at::isIntegralType(t.scalar_type(), false),
                op_, ": ", name, " must be a real or integer tensor, got ", t.scalar_type());
    TORCH_CHECK(t.dim() == 2 && t.size(0) == batch_ && t.size(1) == 4, op_, ": ", name,
                " must have shape [B, 4] = [", batch_, ", 4] (u_min, u_max, v_min, v_max; B from ", batch_source_,
                "), got ", shape_text(t.sizes()));
    const Tensor d = t.to(at::kDouble).contiguous();
    TORCH_CHECK(!d.isnan().any().item<bool>(), op_, ": ", name, " contains NaN (use +-inf for an untested side)");
    const double* v = d.data_ptr<double>();
    for (std::int64_t b = 0; b < batch_; ++b) {
      TORCH_CHECK(v[4 * b] <= v[4 * b + 1] && v[4 * b + 2] <= v[4 * b + 3], op_, ": ", name, "[", b,
                  "] = (", v[4 * b], ", ", v[4 * b + 1], ", ", v[4 * b + 2], ", ", v[4 * b + 3],
                  ") must have u_min <= u_max and v_min <= v_max");
    }
    return d;
  }

  void finite_number(const char* name, double value) {
    TORCH_CHECK(std::isfinite(value), op_, ": ", name, " must be finite, got ", value);
  }

  Norm norm(Str text) {
    try {
      return Norm::parse(std::string(text.data(), text.size()));
    } catch (const std::invalid_argument& e) {
      TORCH_CHECK(false, op_, ": ", e.what());
    }
  }

  std::int64_t batch() const { return batch_; }
  at::ScalarType dtype() const { return dtype_; }
  const char* op() const { return op_; }

 private:
  void defined_on_cpu(const char* name, const Tensor& t) {
    TORCH_CHECK(t.defined(), op_, ": ", name, " is undefined");
    TORCH_CHECK(t.device().is_cpu(), op_, ": ", name, " must be a CPU tensor, got device ",
                t.device());
  }

  void same_dtype(const char* name, const Tensor& t) {
    defined_on_cpu(name, t);
    TORCH_CHECK(t.scalar_type() == dtype_, op_, ": ", name, " has dtype ", t.scalar_type(),
                " but ", dtype_source_, " has ", dtype_,
                "; all floating inputs must share one dtype (float32 or float64)");
  }

  // NaN/Inf scan of a contiguous tensor (float, double): a value is NaN or Inf exactly when
  // its exponent bits are all ones. Written on the bit patterns so that the loop vectorises
  // (std::isfinite does not); the scan of the points costs a few percent of the op otherwise.
  Tensor finite(const char* name, const Tensor& t) {
    AT_DISPATCH_FLOATING_TYPES(t.scalar_type(), "geomloss_finite", [&] {
      using Bits = std::conditional_t<sizeof(scalar_t) == 4, std::uint32_t, std::uint64_t>;
      constexpr Bits exponent =
          static_cast<Bits>(sizeof(scalar_t) == 4 ? 0x7f800000ull : 0x7ff0000000000000ull);
      const scalar_t* data = t.data_ptr<scalar_t>();
      const std::int64_t n = t.numel();
      Bits bad = 0;
      for (std::int64_t i = 0; i < n; ++i) {
        Bits bits;
        std::memcpy(&bits, data + i, sizeof(bits));
        bad |= static_cast<Bits>((bits & exponent) == exponent);
      }
      TORCH_CHECK(bad == 0, op_, ": ", name, " contains NaN or Inf");
    });
    return t;
  }

  const char* op_;
  at::ScalarType dtype_ = at::kFloat;
  const char* dtype_source_ = "";
  std::int64_t batch_ = 0;
  const char* batch_source_ = "";
};

Tensor batch_vector(const Checker& c) { return at::empty({c.batch()}, at::TensorOptions(c.dtype())); }
Tensor jacobian_matrix(const Checker& c, int columns) {
  return at::empty({c.batch(), columns}, at::TensorOptions(c.dtype()));
}

// ---- position_loss ------------------------------------------------------------------------

std::tuple<Tensor, Tensor> position_impl(const Tensor& x_pred_in, const Tensor& x_label_in,
                                         Str norm_text, bool with_jacobian) {
  Checker c("position_loss");
  const Tensor x_pred = c.first("x_pred", x_pred_in, 3);
  const Tensor x_label = c.rows("x_label", x_label_in, 3);
  const Norm norm = c.norm(norm_text);
  Tensor loss = batch_vector(c);
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kPositionParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "position_loss", [&] {
    const scalar_t* xp = x_pred.data_ptr<scalar_t>();
    const scalar_t* xl = x_label.data_ptr<scalar_t>();
    scalar_t* out = loss.data_ptr<scalar_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    at::parallel_for(0, c.batch(), kPoseGrain, [&](std::int64_t begin, std::int64_t end) {
      kernels::position_loss(xp, xl, norm, begin, end, out, j);
    });
  });
  return {loss, jac};
}

Tensor position_loss_cpu(const Tensor& x_pred, const Tensor& x_label, Str norm) {
  return std::get<0>(position_impl(x_pred, x_label, norm, false));
}
std::tuple<Tensor, Tensor> position_loss_jacobian_cpu(const Tensor& x_pred, const Tensor& x_label,
                                                      Str norm) {
  return position_impl(x_pred, x_label, norm, true);
}

// ---- orientation_loss ---------------------------------------------------------------------

std::tuple<Tensor, Tensor> orientation_impl(const Tensor& q_pred_in, const Tensor& q_label_in,
                                            Str norm_text, bool with_jacobian) {
  Checker c("orientation_loss");
  const Tensor q_pred = c.first("q_pred", q_pred_in, 4);
  const Tensor q_label = c.rows("q_label", q_label_in, 4);
  const Norm norm = c.norm(norm_text);
  Tensor loss = batch_vector(c);
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kOrientationParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "orientation_loss", [&] {
    c.nonzero_quaternions<scalar_t>("q_pred", q_pred);
    c.nonzero_quaternions<scalar_t>("q_label", q_label);
    const scalar_t* qp = q_pred.data_ptr<scalar_t>();
    const scalar_t* ql = q_label.data_ptr<scalar_t>();
    scalar_t* out = loss.data_ptr<scalar_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    at::parallel_for(0, c.batch(), kPoseGrain, [&](std::int64_t begin, std::int64_t end) {
      kernels::orientation_loss(qp, ql, norm, begin, end, out, j);
    });
  });
  return {loss, jac};
}

Tensor orientation_loss_cpu(const Tensor& q_pred, const Tensor& q_label, Str norm) {
  return std::get<0>(orientation_impl(q_pred, q_label, norm, false));
}
std::tuple<Tensor, Tensor> orientation_loss_jacobian_cpu(const Tensor& q_pred,
                                                         const Tensor& q_label, Str norm) {
  return orientation_impl(q_pred, q_label, norm, true);
}

// ---- beta_loss and homoscedastic_loss -----------------------------------------------------

struct PoseInputs {
  Tensor x_pred, q_pred, x_label, q_label;
};

PoseInputs check_pose(Checker& c, const Tensor& x_pred, const Tensor& q_pred,
                      const Tensor& x_label, const Tensor& q_label) {
  PoseInputs in;
  in.x_pred = c.first("x_pred", x_pred, 3);
  in.q_pred = c.rows("q_pred", q_pred, 4);
  in.x_label = c.rows("x_label", x_label, 3);
  in.q_label = c.rows("q_label", q_label, 4);
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "check_pose", [&] {
    c.nonzero_quaternions<scalar_t>("q_pred", in.q_pred);
    c.nonzero_quaternions<scalar_t>("q_label", in.q_label);
  });
  return in;
}

std::tuple<Tensor, Tensor> beta_impl(const Tensor& x_pred, const Tensor& q_pred,
                                     const Tensor& x_label, const Tensor& q_label, double beta,
                                     Str norm_text, bool with_jacobian) {
  Checker c("beta_loss");
  const PoseInputs in = check_pose(c, x_pred, q_pred, x_label, q_label);
  c.finite_number("beta", beta);
  const Norm norm = c.norm(norm_text);
  Tensor loss = batch_vector(c);
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kPoseParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "beta_loss", [&] {
    const scalar_t* xp = in.x_pred.data_ptr<scalar_t>();
    const scalar_t* qp = in.q_pred.data_ptr<scalar_t>();
    const scalar_t* xl = in.x_label.data_ptr<scalar_t>();
    const scalar_t* ql = in.q_label.data_ptr<scalar_t>();
    scalar_t* out = loss.data_ptr<scalar_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    at::parallel_for(0, c.batch(), kPoseGrain, [&](std::int64_t begin, std::int64_t end) {
      kernels::beta_loss(xp, qp, xl, ql, beta, norm, begin, end, out, j);
    });
  });
  return {loss, jac};
}

Tensor beta_loss_cpu(const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label,
                     const Tensor& q_label, double beta, Str norm) {
  return std::get<0>(beta_impl(x_pred, q_pred, x_label, q_label, beta, norm, false));
}
std::tuple<Tensor, Tensor> beta_loss_jacobian_cpu(const Tensor& x_pred, const Tensor& q_pred,
                                                  const Tensor& x_label, const Tensor& q_label,
                                                  double beta, Str norm) {
  return beta_impl(x_pred, q_pred, x_label, q_label, beta, norm, true);
}

std::tuple<Tensor, Tensor> homoscedastic_impl(const Tensor& x_pred, const Tensor& q_pred,
                                              const Tensor& x_label, const Tensor& q_label,
                                              const Tensor& s_x_in, const Tensor& s_q_in,
                                              Str norm_text, bool with_jacobian) {
  Checker c("homoscedastic_loss");
  const PoseInputs in = check_pose(c, x_pred, q_pred, x_label, q_label);
  const Tensor s_x = c.scalar("s_x", s_x_in);
  const Tensor s_q = c.scalar("s_q", s_q_in);
  const Norm norm = c.norm(norm_text);
  Tensor loss = batch_vector(c);
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kHomoscedasticParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "homoscedastic_loss", [&] {
    const scalar_t* xp = in.x_pred.data_ptr<scalar_t>();
    const scalar_t* qp = in.q_pred.data_ptr<scalar_t>();
    const scalar_t* xl = in.x_label.data_ptr<scalar_t>();
    const scalar_t* ql = in.q_label.data_ptr<scalar_t>();
    const scalar_t sx = *s_x.data_ptr<scalar_t>();
    const scalar_t sq = *s_q.data_ptr<scalar_t>();
    scalar_t* out = loss.data_ptr<scalar_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    at::parallel_for(0, c.batch(), kPoseGrain, [&](std::int64_t begin, std::int64_t end) {
      kernels::homoscedastic_loss(xp, qp, xl, ql, sx, sq, norm, begin, end, out, j);
    });
  });
  return {loss, jac};
}

Tensor homoscedastic_loss_cpu(const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label,
                              const Tensor& q_label, const Tensor& s_x, const Tensor& s_q,
                              Str norm) {
  return std::get<0>(homoscedastic_impl(x_pred, q_pred, x_label, q_label, s_x, s_q, norm, false));
}
std::tuple<Tensor, Tensor> homoscedastic_loss_jacobian_cpu(const Tensor& x_pred,
                                                           const Tensor& q_pred,
                                                           const Tensor& x_label,
                                                           const Tensor& q_label,
                                                           const Tensor& s_x, const Tensor& s_q,
                                                           Str norm) {
  return homoscedastic_impl(x_pred, q_pred, x_label, q_label, s_x, s_q, norm, true);
}

// ---- quaternion_angle_error ---------------------------------------------------------------

std::tuple<Tensor, Tensor> angle_impl(const Tensor& q1_in, const Tensor& q2_in,
                                      bool with_jacobian) {
  Checker c("quaternion_angle_error");
  const Tensor q1 = c.first("q1", q1_in, 4);
  const Tensor q2 = c.rows("q2", q2_in, 4);
  Tensor angle = batch_vector(c);
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kAngleParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "quaternion_angle_error", [&] {
    c.nonzero_quaternions<scalar_t>("q1", q1);
    c.nonzero_quaternions<scalar_t>("q2", q2);
    const scalar_t* a = q1.data_ptr<scalar_t>();
    const scalar_t* b = q2.data_ptr<scalar_t>();
    scalar_t* out = angle.data_ptr<scalar_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    at::parallel_for(0, c.batch(), kPoseGrain, [&](std::int64_t begin, std::int64_t end) {
      kernels::quaternion_angle_error(a, b, begin, end, out, j);
    });
  });
  return {angle, jac};
}

Tensor quaternion_angle_error_cpu(const Tensor& q1, const Tensor& q2) {
  return std::get<0>(angle_impl(q1, q2, false));
}
std::tuple<Tensor, Tensor> quaternion_angle_error_jacobian_cpu(const Tensor& q1,
                                                               const Tensor& q2) {
  return angle_impl(q1, q2, true);
}

// ---- reprojection_loss --------------------------------------------------------------------

std::tuple<Tensor, Tensor, Tensor> reprojection_impl(
    const Tensor& x_pred_in, const Tensor& q_pred_in, const Tensor& x_label_in,
    const Tensor& q_label_in, const Tensor& points_in, const Tensor& offsets_in,
    const Tensor& intrinsics_in, const Tensor& image_bounds_in, Str norm_text, double margin,
    bool with_jacobian) {
  Checker c("reprojection_loss");
  const PoseInputs in = check_pose(c, x_pred_in, q_pred_in, x_label_in, q_label_in);
  const Tensor points = c.rows("points", points_in, 3, /*batch_rows=*/false);
  const Tensor offsets = c.offsets("offsets", offsets_in, points.size(0));
  const Tensor intrinsics = c.rows("intrinsics", intrinsics_in, 4);
  const Tensor image_bounds = c.image_bounds("image_bounds", image_bounds_in);
  c.finite_number("margin", margin);
  ReprojectionOptions options;
  options.norm = c.norm(norm_text);
  options.margin = margin;

  Tensor loss = batch_vector(c);
  Tensor count = at::empty({c.batch()}, at::TensorOptions(at::kLong));
  Tensor jac = with_jacobian ? jacobian_matrix(c, kernels::kPoseParams) : Tensor();
  AT_DISPATCH_FLOATING_TYPES(c.dtype(), "reprojection_loss", [&] {
    const scalar_t* k = intrinsics.data_ptr<scalar_t>();
    for (std::int64_t b = 0; b < c.batch(); ++b) {
      TORCH_CHECK(k[4 * b] > 0 && k[4 * b + 1] > 0, c.op(), ": intrinsics[", b,
                  "] must have positive focal lengths fx, fy, got ", k[4 * b], ", ",
                  k[4 * b + 1]);
    }
    kernels::ReprojectionBatch<scalar_t> batch;
    batch.x_pred = in.x_pred.data_ptr<scalar_t>();
    batch.q_pred = in.q_pred.data_ptr<scalar_t>();
    batch.x_label = in.x_label.data_ptr<scalar_t>();
    batch.q_label = in.q_label.data_ptr<scalar_t>();
    batch.points = points.data_ptr<scalar_t>();
    batch.offsets = offsets.data_ptr<std::int64_t>();
    batch.intrinsics = k;
    batch.image_bounds = image_bounds.data_ptr<double>();
    batch.options = options;
    scalar_t* out = loss.data_ptr<scalar_t>();
    std::int64_t* used = count.data_ptr<std::int64_t>();
    scalar_t* j = with_jacobian ? jac.data_ptr<scalar_t>() : nullptr;
    // One image per task: an image's points are its work.
    at::parallel_for(0, c.batch(), 1, [&](std::int64_t begin, std::int64_t end) {
      kernels::reprojection_loss(batch, begin, end, out, used, j);
    });
  });
  return {loss, count, jac};
}

std::tuple<Tensor, Tensor> reprojection_loss_cpu(const Tensor& x_pred, const Tensor& q_pred,
                                                 const Tensor& x_label, const Tensor& q_label,
                                                 const Tensor& points, const Tensor& offsets,
                                                 const Tensor& intrinsics,
                                                 const Tensor& image_bounds, Str norm,
                                                 double margin) {
  auto r = reprojection_impl(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                             image_bounds, norm, margin, false);
  return {std::get<0>(r), std::get<1>(r)};
}
std::tuple<Tensor, Tensor, Tensor> reprojection_loss_jacobian_cpu(
    const Tensor& x_pred, const Tensor& q_pred, const Tensor& x_label, const Tensor& q_label,
    const Tensor& points, const Tensor& offsets, const Tensor& intrinsics,
    const Tensor& image_bounds, Str norm, double margin) {
  return reprojection_impl(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                           image_bounds, norm, margin, true);
}

}  // namespace
}  // namespace geomloss::torch_ops

// Per-sample outputs [B]; a trainer takes the mean. Norm strings: l1, l2, l2sq, huber[:delta],
// tukey[:c] (geomloss::Norm::parse). Poses: x the camera centre, q (w, x, y, z) rotating
// world into camera. Gradients flow to the predictions (and s_x, s_q; both quaternions of
// quaternion_angle_error); labels, points and intrinsics are constants.
TORCH_LIBRARY(geomloss, m) {
  m.def("position_loss(Tensor x_pred, Tensor x_label, str norm=\"l1\") -> Tensor");
  m.def("orientation_loss(Tensor q_pred, Tensor q_label, str norm=\"l1\") -> Tensor");
  m.def(
      "beta_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label, "
      "float beta=500., str norm=\"l1\") -> Tensor");
  m.def(
      "homoscedastic_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label, "
      "Tensor s_x, Tensor s_q, str norm=\"l1\") -> Tensor");
  m.def("quaternion_angle_error(Tensor q1, Tensor q2) -> Tensor");
  m.def(
      "reprojection_loss(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label, "
      "Tensor points, Tensor offsets, Tensor intrinsics, Tensor image_bounds, "
      "str norm=\"l1\", float margin=0.) -> (Tensor loss, Tensor count)");

  // Internal: the value and the per-sample Jacobian [B, N] of the differentiable inputs, from
  // one Jet evaluation. The Autograd kernels call these when a gradient is needed and save
  // only the Jacobian for backward.
  m.def("_position_loss_jacobian(Tensor x_pred, Tensor x_label, str norm) -> (Tensor, Tensor)");
  m.def(
      "_orientation_loss_jacobian(Tensor q_pred, Tensor q_label, str norm) -> (Tensor, Tensor)");
  m.def(
      "_beta_loss_jacobian(Tensor x_pred, Tensor q_pred, Tensor x_label, Tensor q_label, "
      "float beta, str norm) -> (Tensor, Tensor)");
  m.def(
      "_homoscedastic_loss_jacobian(Tensor x_pred, Tensor q_pred, Tensor x_label, "
      "Tensor q_label, Tensor s_x, Tensor s_q, str norm) -> (Tensor, Tensor)");
  m.def("_quaternion_angle_error_jacobian(Tensor q1, Tensor q2) -> (Tensor, Tensor)");
  m.def(
      "_reprojection_loss_jacobian(Tensor x_pred, Tensor q_pred, Tensor x_label, "
      "Tensor q_label, Tensor points, Tensor offsets, Tensor intrinsics, Tensor image_bounds, "
      "str norm, float margin) -> (Tensor, Tensor, Tensor)");
}

TORCH_LIBRARY_IMPL(geomloss, CPU, m) {
  using namespace geomloss::torch_ops;
  namespace sig = geomloss::torch_ops::signatures;
  static_assert(std::is_same_v<decltype(position_loss_cpu), sig::PositionLoss>);
  static_assert(std::is_same_v<decltype(orientation_loss_cpu), sig::OrientationLoss>);
  static_assert(std::is_same_v<decltype(beta_loss_cpu), sig::BetaLoss>);
  static_assert(std::is_same_v<decltype(homoscedastic_loss_cpu), sig::HomoscedasticLoss>);
  static_assert(std::is_same_v<decltype(quaternion_angle_error_cpu), sig::QuaternionAngleError>);
  static_assert(std::is_same_v<decltype(reprojection_loss_cpu), sig::ReprojectionLoss>);
  static_assert(std::is_same_v<decltype(position_loss_jacobian_cpu), sig::PositionLossJacobian>);
  static_assert(
      std::is_same_v<decltype(orientation_loss_jacobian_cpu), sig::OrientationLossJacobian>);
  static_assert(std::is_same_v<decltype(beta_loss_jacobian_cpu), sig::BetaLossJacobian>);
  static_assert(
      std::is_same_v<decltype(homoscedastic_loss_jacobian_cpu), sig::HomoscedasticLossJacobian>);
  static_assert(std::is_same_v<decltype(quaternion_angle_error_jacobian_cpu),
                               sig::QuaternionAngleErrorJacobian>);
  static_assert(
      std::is_same_v<decltype(reprojection_loss_jacobian_cpu), sig::ReprojectionLossJacobian>);
  m.impl("position_loss", &position_loss_cpu);
  m.impl("orientation_loss", &orientation_loss_cpu);
  m.impl("beta_loss", &beta_loss_cpu);
  m.impl("homoscedastic_loss", &homoscedastic_loss_cpu);
  m.impl("quaternion_angle_error", &quaternion_angle_error_cpu);
  m.impl("reprojection_loss", &reprojection_loss_cpu);
  m.impl("_position_loss_jacobian", &position_loss_jacobian_cpu);
  m.impl("_orientation_loss_jacobian", &orientation_loss_jacobian_cpu);
  m.impl("_beta_loss_jacobian", &beta_loss_jacobian_cpu);
  m.impl("_homoscedastic_loss_jacobian", &homoscedastic_loss_jacobian_cpu);
  m.impl("_quaternion_angle_error_jacobian", &quaternion_angle_error_jacobian_cpu);
  m.impl("_reprojection_loss_jacobian", &reprojection_loss_jacobian_cpu);
}
