// The reprojection loss as the trainer feeds it has its minimum at the labels: free poses (no
// network), started from the labels moved by fixed errors, optimised with the reprojection op
// on the loader's batches (random crops, K = I, every visible point) and Adam, come back to
// every label within 1e-3 of the training cameras' extent and 0.1 degrees, for each choice of
// which points count (reprojection_points.h) and for L1 and L2. A loss that rewarded wrong
// poses (through the crop bounds, the clipping or the mean) would leave them elsewhere.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/optim/adam.h>
#include <torch/types.h>
#include <torch/utils.h>

#include "geomloss/quaternion.h"
#include "geomloss/torch/ops.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/reprojection_at_poses.h"
#include "trainer_test_support.h"

namespace geomloss::trainers {
namespace {

using testing::TempDir;

struct Case {
  std::string clip, mean, norm;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.clip << "/" << c.mean << "/" << c.norm; }

class ReprojectionMinimiser : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("trainers_reprojection_minimiser");
    testing::write_small_street(dir_->path(), 8, 2);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static TempDir* dir_;
};
TempDir* ReprojectionMinimiser::dir_ = nullptr;

TEST_P(ReprojectionMinimiser, FreePosesReturnToTheirLabels) {
  const Case c = GetParam();
  torch::manual_seed(0);
  const datasets::Dataset ds = datasets::read_dataset(dir_->path());
  SampleOptions so;
  so.with_points = true;
  so.max_points_per_image = 0;  // --points-per-image 0
  const std::vector<PoseSample> samples = make_samples(ds, "train", so);
  const auto n = static_cast<std::int64_t>(samples.size());
  LoaderOptions lo;
  lo.batch = static_cast<int>(n);  // every pose in every step, in a new order each epoch
  lo.resize = 64;
  lo.crop = 48;
  lo.seed = 9;
  lo.identity_intrinsics = true;
  lo.reprojection = reprojection_points(c.clip, "crop", c.mean);
  BatchLoader loader(samples, lo);

  // Labels, and the extent of the training cameras (the diagonal of their bounding box).
  torch::Tensor x_label = torch::empty({n, 3}, torch::kFloat64), q_label = torch::empty({n, 4}, torch::kFloat64);
  Eigen::Vector3d lo_corner = samples[0].centre, hi_corner = samples[0].centre;
  for (std::int64_t i = 0; i < n; ++i) {
    for (int d = 0; d < 3; ++d) x_label[i][d] = samples[i].centre[d];
    for (int d = 0; d < 4; ++d) q_label[i][d] = samples[i].q[d];
    lo_corner = lo_corner.cwiseMin(samples[i].centre);
    hi_corner = hi_corner.cwiseMax(samples[i].centre);
  }
  const double extent = (hi_corner - lo_corner).norm();
  ASSERT_GT(extent, 10.0);
  // Fixed errors: 0.4 m along (1, -1, 0.5) / 1.5 and 3 degrees about (0.3, 1, -0.2), the same for every image.
  const torch::Tensor dx = torch::tensor({0.4 / 1.5, -0.4 / 1.5, 0.2 / 1.5}, torch::kFloat64);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1, -0.2).normalized();
  const double half = 1.5 * M_PI / 180;
  const torch::Tensor dq = torch::tensor({std::cos(half), std::sin(half) * axis.x(), std::sin(half) * axis.y(),
                                          std::sin(half) * axis.z()}, torch::kFloat64);
  torch::Tensor x = (x_label + dx).clone().set_requires_grad(true);
  torch::Tensor q = torch::empty({n, 4}, torch::kFloat64);
  for (std::int64_t i = 0; i < n; ++i) {
    double a[4], b[4], out[4];
    for (int d = 0; d < 4; ++d) {
      a[d] = dq[d].item<double>();
      b[d] = q_label[i][d].item<double>();
    }
    quaternion_product(a, b, out);
    for (int d = 0; d < 4; ++d) q[i][d] = out[d];
  }
  q.set_requires_grad(true);
  // Rates fall geometrically over the steps, so Adam's last steps are far below the tolerance.
  const int steps = 1200;  // 30 steps do not meet the bounds below (checked): they are not loose
  torch::optim::Adam ox({x}, torch::optim::AdamOptions(0.02));
  torch::optim::Adam oq({q}, torch::optim::AdamOptions(0.002));
  for (int step = 0; step < steps; ++step) {
    const double fall = std::pow(0.01, static_cast<double>(step) / steps);
    static_cast<torch::optim::AdamOptions&>(ox.param_groups()[0].options()).lr(0.02 * fall);
    static_cast<torch::optim::AdamOptions&>(oq.param_groups()[0].options()).lr(0.002 * fall);
    const Batch b = loader.get(step);
    std::vector<std::int64_t> order(b.indices.begin(), b.indices.end());
    const torch::Tensor index = torch::tensor(order, torch::kInt64);
    const torch::Tensor xb = x.index_select(0, index), qb = q.index_select(0, index);
    auto [per_image, count] = torch_ops::reprojection_loss(
        xb, qb, b.x.to(torch::kFloat64), b.q.to(torch::kFloat64), b.points.to(torch::kFloat64), b.offsets,
        b.intrinsics.to(torch::kFloat64), b.image_bounds, c.norm, 0.0);
    // Averaged as a training step is (reprojection_at_poses.h).
    const ReprojectionTerms terms = reprojection_terms(per_image, count, b.offsets, lo.reprojection.over_visible);
    const torch::Tensor loss = terms.numerator / std::max(1.0, terms.images);
    ox.zero_grad();
    oq.zero_grad();
    loss.backward();
    ox.step();
    oq.step();
  }
  for (std::int64_t i = 0; i < n; ++i) {
    const double position = (x[i] - x_label[i]).norm().item<double>();
    double a[4], b[4];
    for (int d = 0; d < 4; ++d) {
      a[d] = q[i][d].item<double>();
      b[d] = q_label[i][d].item<double>();
    }
    const double rotation = quaternion_angle_deg(a, b);
    EXPECT_LT(position, 1e-3 * extent) << samples[i].name << " (extent " << extent << ")";
    EXPECT_LT(rotation, 0.1) << samples[i].name;
  }
}

INSTANTIATE_TEST_SUITE_P(Choices, ReprojectionMinimiser,
                         ::testing::Values(Case{"prediction", "used", "l1"}, Case{"prediction", "used", "l2"},
                                           Case{"label", "visible", "l1"}, Case{"label", "visible", "l2"},
                                           Case{"both", "used", "l1"}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.clip + "_" + info.param.mean + "_" + info.param.norm;
                         });

}  // namespace
}  // namespace geomloss::trainers
