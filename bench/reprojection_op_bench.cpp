// reprojection_loss forward + backward: the geomloss op (core functors, ceres::Jet gradient)
// against the same loss written with plain LibTorch tensor ops and autograd
// (geomloss/testing/tensor_reference.h, tests/support), on the same float32 batch and the same thread count.
//
//   BM_ReprojectionOp/64/1024         the op, forward + backward (what training runs)
//   BM_ReprojectionTensor/64/1024     the tensor-op version, forward + backward
//   BM_ReprojectionOp/64/4096         the op on 4x the points
//   BM_ReprojectionOpUnfused/64/1024  the alternative the op does not use: a value pass in
//                                     forward, then a separate Jet pass for backward
//   BM_ReprojectionOpForward/64/1024  the op without autograd (evaluation)
//
// items_per_second counts points. The scene is realistic: B images of 224 x 224 pixels,
// fx = fy = 200, points 2..20 m in front of the label camera and about 90 % inside the image,
// predictions a few centimetres and about a degree off. At the end the program prints the
// op / tensor ratio. Threads: all cores (at::set_num_threads), the same for every case;
// GEOMLOSS_BENCH_THREADS=N overrides.
#include <benchmark/benchmark.h>
#include <torch/torch.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "bench_support.h"
#include "geomloss/torch/ops.h"
#include "geomloss/testing/tensor_reference.h"

namespace {

namespace ops = geomloss::torch_ops;
namespace ref = geomloss::torch_reference;

struct Scene {
  at::Tensor x_pred, q_pred, x_label, q_label, points, offsets, intrinsics, image_bounds;
};

Scene make_scene(int64_t images, int64_t points_per_image) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(1234);
  const auto f64 = torch::kDouble;
  Scene s;
  s.x_label = 10 * torch::rand({images, 3}, f64) - 5;
  s.q_label = torch::randn({images, 4}, f64);
  s.q_label = s.q_label / s.q_label.norm(2, 1, true);
  const double width = 224, height = 224, f = 200;
  // Pixels over [-6, 230] on each axis (about 90 % of the points inside), depths 2..20 m.
  const at::Tensor u = -6 + (width + 12) * torch::rand({images, points_per_image}, f64);
  const at::Tensor v = -6 + (height + 12) * torch::rand({images, points_per_image}, f64);
  const at::Tensor z = 2 + 18 * torch::rand({images, points_per_image}, f64);
  const at::Tensor p_cam =
      torch::stack({(u - width / 2) / f * z, (v - height / 2) / f * z, z}, -1);  // [B, N, 3]
  // World points g = R^T p + c (row vectors: p R).
  const at::Tensor g =
      torch::bmm(p_cam, ref::rotation_matrices(s.q_label)) + s.x_label.unsqueeze(1);
  s.points = g.reshape({-1, 3});
  s.offsets = torch::arange(0, images + 1, torch::kLong) * points_per_image;
  s.intrinsics = torch::tensor({f, f, width / 2, height / 2}, f64).repeat({images, 1});
  s.image_bounds = torch::tensor({0.0, width, 0.0, height}, f64).repeat({images, 1});
  s.x_pred = s.x_label + 0.05 * torch::randn({images, 3}, f64);
  s.q_pred = s.q_label + 0.01 * torch::randn({images, 4}, f64);
  for (at::Tensor* t : {&s.x_pred, &s.q_pred, &s.x_label, &s.q_label, &s.points, &s.intrinsics,
                        &s.image_bounds}) {
    *t = t->to(torch::kFloat).contiguous();
  }
  return s;
}

const Scene& scene(int64_t images, int64_t points_per_image) {
  static std::map<std::pair<int64_t, int64_t>, Scene> cache;
  auto key = std::make_pair(images, points_per_image);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, make_scene(images, points_per_image)).first;
  return it->second;
}

using LossFn = std::tuple<at::Tensor, at::Tensor> (*)(
    const at::Tensor&, const at::Tensor&, const at::Tensor&, const at::Tensor&,
    const at::Tensor&, const at::Tensor&, const at::Tensor&, const at::Tensor&,
    const std::string&, double);

// One training step's worth of loss work: forward, mean over the batch, gradients of the
// predictions.
std::vector<at::Tensor> forward_backward(LossFn fn, const Scene& s, const at::Tensor& x_pred,
                                         const at::Tensor& q_pred) {
  auto [loss, count] = fn(x_pred, q_pred, s.x_label, s.q_label, s.points, s.offsets,
                          s.intrinsics, s.image_bounds, "l1", 0.0);
  return torch::autograd::grad({loss.mean()}, {x_pred, q_pred});
}

std::tuple<at::Tensor, at::Tensor> reference_loss(
    const at::Tensor& x_pred, const at::Tensor& q_pred, const at::Tensor& x_label,
    const at::Tensor& q_label, const at::Tensor& points, const at::Tensor& offsets,
    const at::Tensor& intrinsics, const at::Tensor& image_bounds, const std::string& norm,
    double margin) {
  return ref::reprojection_loss(x_pred, q_pred, x_label, q_label, points, offsets, intrinsics,
                                image_bounds, norm, margin);
}

void run_forward_backward(benchmark::State& state, LossFn fn) {
  const Scene& s = scene(state.range(0), state.range(1));
  const at::Tensor x_pred = s.x_pred.clone().set_requires_grad(true);
  const at::Tensor q_pred = s.q_pred.clone().set_requires_grad(true);
  for (auto _ : state) {
    auto grads = forward_backward(fn, s, x_pred, q_pred);
    benchmark::DoNotOptimize(grads[0].data_ptr());
  }
  state.SetItemsProcessed(state.iterations() * s.points.size(0));
}

void BM_ReprojectionOp(benchmark::State& state) {
  run_forward_backward(state, &ops::reprojection_loss);
}

void BM_ReprojectionTensor(benchmark::State& state) {
  run_forward_backward(state, &reference_loss);
}

// The unfused alternative: forward evaluates the values (T = float), backward a second pass
// with Jets (the internal Jacobian operator), then grad * Jacobian.
void BM_ReprojectionOpUnfused(benchmark::State& state) {
  const Scene& s = scene(state.range(0), state.range(1));
  static const auto jacobian_op =
      c10::Dispatcher::singleton()
          .findSchemaOrThrow("geomloss::_reprojection_loss_jacobian", "")
          .typed<std::tuple<at::Tensor, at::Tensor, at::Tensor>(
              const at::Tensor&, const at::Tensor&, const at::Tensor&, const at::Tensor&,
              const at::Tensor&, const at::Tensor&, const at::Tensor&, const at::Tensor&,
              c10::string_view, double)>();
  torch::NoGradGuard no_grad;
  for (auto _ : state) {
    auto [loss, count] = ops::reprojection_loss(s.x_pred, s.q_pred, s.x_label, s.q_label,
                                                s.points, s.offsets, s.intrinsics,
                                                s.image_bounds, "l1", 0.0);
    const at::Tensor grad = torch::full_like(loss, 1.0 / static_cast<double>(loss.numel()));
    auto [l2, c2, jacobian] =
        jacobian_op.call(s.x_pred, s.q_pred, s.x_label, s.q_label, s.points, s.offsets,
                         s.intrinsics, s.image_bounds, "l1", 0.0);
    const at::Tensor g = grad.unsqueeze(1) * jacobian;
    benchmark::DoNotOptimize(g.data_ptr());
    benchmark::DoNotOptimize(loss.data_ptr());
  }
  state.SetItemsProcessed(state.iterations() * s.points.size(0));
}

void BM_ReprojectionOpForward(benchmark::State& state) {
  const Scene& s = scene(state.range(0), state.range(1));
  torch::NoGradGuard no_grad;
  for (auto _ : state) {
    auto [loss, count] = ops::reprojection_loss(s.x_pred, s.q_pred, s.x_label, s.q_label,
                                                s.points, s.offsets, s.intrinsics,
                                                s.image_bounds, "l1", 0.0);
    benchmark::DoNotOptimize(loss.data_ptr());
  }
  state.SetItemsProcessed(state.iterations() * s.points.size(0));
}

BENCHMARK(BM_ReprojectionOp)->Args({64, 1024})->Args({64, 4096})->UseRealTime();
BENCHMARK(BM_ReprojectionTensor)->Args({64, 1024})->UseRealTime();
BENCHMARK(BM_ReprojectionOpUnfused)->Args({64, 1024})->UseRealTime();
BENCHMARK(BM_ReprojectionOpForward)->Args({64, 1024})->UseRealTime();

// Before timing: the two implementations agree on this scene.
void check_agreement() {
  const Scene& s = scene(64, 1024);
  const at::Tensor x1 = s.x_pred.clone().set_requires_grad(true);
  const at::Tensor q1 = s.q_pred.clone().set_requires_grad(true);
  const at::Tensor x2 = s.x_pred.clone().set_requires_grad(true);
  const at::Tensor q2 = s.q_pred.clone().set_requires_grad(true);
  auto [loss, count] = ops::reprojection_loss(x1, q1, s.x_label, s.q_label, s.points, s.offsets,
                                              s.intrinsics, s.image_bounds, "l1", 0.0);
  auto [ref_loss, ref_count] = reference_loss(x2, q2, s.x_label, s.q_label, s.points, s.offsets,
                                              s.intrinsics, s.image_bounds, "l1", 0.0);
  const auto g1 = forward_backward(&ops::reprojection_loss, s, x1, q1);
  const auto g2 = forward_backward(&reference_loss, s, x2, q2);
  auto rel = [](const at::Tensor& a, const at::Tensor& b) {
    return ((a - b).abs().max() / b.abs().max().clamp_min(1e-30)).item<double>();
  };
  std::printf(
      "scene 64 x 1024 (float32): %.1f %% of points used, mean loss %.3f px; op vs tensor: "
      "loss %.1e, grad x %.1e, grad q %.1e (max relative difference)\n",
      100.0 * count.sum().item<double>() / static_cast<double>(s.points.size(0)),
      loss.mean().item<double>(), rel(loss.detach(), ref_loss.detach()), rel(g1[0], g2[0]),
      rel(g1[1], g2[1]));
}

}  // namespace

int main(int argc, char** argv) {
  // All cores unless GEOMLOSS_BENCH_THREADS says otherwise; the same for every case.
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (const char* env = std::getenv("GEOMLOSS_BENCH_THREADS")) {
    threads = std::max(1, std::atoi(env));
  }
  at::set_num_threads(threads);
  std::printf("at::get_num_threads() = %d (both implementations)\n", at::get_num_threads());
  check_agreement();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  geomloss::bench::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  auto rate = [&](const std::string& name) { return reporter.counter(name, "items_per_second"); };
  const double op = rate("BM_ReprojectionOp/64/1024");
  const double tensor = rate("BM_ReprojectionTensor/64/1024");
  const double op_large = rate("BM_ReprojectionOp/64/4096");
  const double unfused = rate("BM_ReprojectionOpUnfused/64/1024");
  std::printf("\nreprojection_loss forward + backward, float32, %d threads (points per second):\n",
              at::get_num_threads());
  if (op > 0) std::printf("  op      64 x 1024: %10.3g\n", op);
  if (tensor > 0) std::printf("  tensor  64 x 1024: %10.3g\n", tensor);
  if (op > 0 && tensor > 0) std::printf("  op / tensor:       %10.2fx\n", op / tensor);
  if (op_large > 0) std::printf("  op      64 x 4096: %10.3g\n", op_large);
  if (op > 0 && unfused > 0) {
    std::printf("  fused / unfused gradient (64 x 1024): %.2fx\n", op / unfused);
  }
  return 0;
}
