// Tests of the Ceres adapter: residual values by hand, behaviour behind the camera and for
// excluded points, Jacobians against ceres::GradientChecker, pose recovery by Ceres, and
// the robust loss helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>

#include "geomloss/ceres/loss_functions.h"
#include "geomloss/ceres/pose_costs.h"
#include "geomloss/ceres/refine_pose.h"
#include "geomloss/norms.h"
#include "geomloss/projection.h"
#include "geomloss/quaternion.h"

namespace {

using geomloss::ImageBounds;
using geomloss::Norm;
using geomloss::PinholeIntrinsics;
using geomloss::ReprojectionOptions;
using geomloss::ceres_adapter::add_pose_observation;
using geomloss::ceres_adapter::add_reprojection_between_poses;
using geomloss::ceres_adapter::loss_function_for_norm;
using geomloss::ceres_adapter::make_loss_function;
using geomloss::ceres_adapter::Observation2D3D;
using geomloss::ceres_adapter::PoseObservationCost;
using geomloss::ceres_adapter::refine_pose;
using geomloss::ceres_adapter::RefinePoseOptions;
using geomloss::ceres_adapter::RefinePoseSummary;
using geomloss::ceres_adapter::ReprojectionBetweenPosesCost;

constexpr double kPi = 3.14159265358979323846;

PinholeIntrinsics realistic_intrinsics() { return {500, 500, 320, 240}; }
ImageBounds realistic_bounds() { return ImageBounds::pixels(640, 480); }

struct Pose {
  double centre[3];
  double q[4];
};

// q = (cos(a/2), sin(a/2) axis) for a unit axis.
void axis_angle_quaternion(const double axis[3], double angle, double q[4]) {
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  q[0] = std::cos(angle / 2);
  for (int i = 0; i < 3; ++i) q[i + 1] = std::sin(angle / 2) * axis[i] / n;
}

void random_unit_vector(std::mt19937& rng, double v[3]) {
  std::normal_distribution<double> normal(0, 1);
  double n = 0;
  do {
    for (int i = 0; i < 3; ++i) v[i] = normal(rng);
    n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  } while (n < 1e-3);
  for (int i = 0; i < 3; ++i) v[i] /= n;
}

Pose random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> coord(-2, 2);
  std::uniform_real_distribution<double> angle(0, kPi);
  Pose pose;
  for (double& c : pose.centre) c = coord(rng);
  double axis[3];
  random_unit_vector(rng, axis);
  axis_angle_quaternion(axis, angle(rng), pose.q);
  return pose;
}

// The world point seen by `pose` at pixel (u, v) and depth z: g = R(q)^T p + centre.
void back_project(const Pose& pose, const PinholeIntrinsics& K, double u, double v, double z,
                  double g[3]) {
  const double p[3] = {(u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z};
  double q_inv[4];
  geomloss::quaternion_conjugate(pose.q, q_inv);
  geomloss::quaternion_rotate_point(q_inv, p, g);
  for (int i = 0; i < 3; ++i) g[i] += pose.centre[i];
}

// n noiseless observations of points 4-12 m in front of `pose`, projecting inside the image.
std::vector<Observation2D3D> synthetic_observations(const Pose& pose, const PinholeIntrinsics& K,
                                                    int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(20, 620), v(20, 460), depth(4, 12);
  std::vector<Observation2D3D> out(n);
  for (Observation2D3D& obs : out) {
    obs.pixel[0] = u(rng);
    obs.pixel[1] = v(rng);
    back_project(pose, K, obs.pixel[0], obs.pixel[1], depth(rng), obs.point);
  }
  return out;
}

// `truth` moved by `distance` along a random direction and rotated by `angle_deg` about a
// random axis.
Pose perturbed(const Pose& truth, double distance, double angle_deg, std::mt19937& rng) {
  Pose out = truth;
  double dir[3], axis[3], dq[4];
  random_unit_vector(rng, dir);
  random_unit_vector(rng, axis);
  for (int i = 0; i < 3; ++i) out.centre[i] += distance * dir[i];
  axis_angle_quaternion(axis, angle_deg * kPi / 180, dq);
  geomloss::quaternion_product(dq, truth.q, out.q);
  return out;
}

double centre_error(const Pose& a, const Pose& b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) s += (a.centre[i] - b.centre[i]) * (a.centre[i] - b.centre[i]);
  return std::sqrt(s);
}

// max_i |a_i - b_i| over the unit quaternions, up to sign.
double quaternion_error(const double a[4], const double b[4]) {
  double ua[4], ub[4];
  geomloss::quaternion_normalize(a, ua);
  geomloss::quaternion_normalize(b, ub);
  double plus = 0, minus = 0;
  for (int i = 0; i < 4; ++i) {
    plus = std::max(plus, std::abs(ua[i] - ub[i]));
    minus = std::max(minus, std::abs(ua[i] + ub[i]));
  }
  return std::min(plus, minus);
}

double angle_error_deg(const Pose& a, const Pose& b) {
  return geomloss::quaternion_angle_deg(a.q, b.q);
}

// Evaluates a cost function at the given blocks; returns Evaluate's result.
bool evaluate(const ceres::CostFunction& cost, const std::vector<const double*>& blocks,
              double residual[2], std::vector<std::vector<double>>* jacobians = nullptr) {
  std::vector<double*> jacobian_ptrs;
  if (jacobians != nullptr) {
    jacobians->clear();
    for (int size : cost.parameter_block_sizes()) {
      jacobians->emplace_back(2 * size, -12345.0);
    }
    for (auto& j : *jacobians) jacobian_ptrs.push_back(j.data());
  }
  return cost.Evaluate(blocks.data(), residual,
                       jacobians != nullptr ? jacobian_ptrs.data() : nullptr);
}

// ---------------------------------------------------------------------------------------
// PoseObservationCost: values by hand.

TEST(PoseObservationCost, IdentityPoseResidualByHand) {
  // Identity pose, g = (1, 2, 10), fx = fy = 100, c = 0: projects to (10, 20).
  const PinholeIntrinsics K{100, 100, 0, 0};
  Observation2D3D obs;
  obs.pixel[0] = 12;
  obs.pixel[1] = 17;
  obs.point[0] = 1;
  obs.point[1] = 2;
  obs.point[2] = 10;
  std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
  ASSERT_EQ(cost->num_residuals(), 2);
  ASSERT_EQ(cost->parameter_block_sizes(), (std::vector<int32_t>{3, 4}));
  const double centre[3] = {0, 0, 0};
  const double q[4] = {1, 0, 0, 0};
  double r[2];
  ASSERT_TRUE(evaluate(*cost, {centre, q}, r));
  EXPECT_NEAR(r[0], 10 - 12, 1e-12);
  EXPECT_NEAR(r[1], 20 - 17, 1e-12);

  // The quaternion's scale does not matter.
  const double q_scaled[4] = {3, 0, 0, 0};
  ASSERT_TRUE(evaluate(*cost, {centre, q_scaled}, r));
  EXPECT_NEAR(r[0], -2, 1e-12);
  EXPECT_NEAR(r[1], 3, 1e-12);
}

TEST(PoseObservationCost, CentreAndRotationByHand) {
  // Centre (1, 2, 0) with the identity rotation: g = (1, 2, 10) is on the optical axis and
  // projects to the principal point.
  {
    const PinholeIntrinsics K{100, 100, 320, 240};
    Observation2D3D obs;
    obs.point[0] = 1;
    obs.point[1] = 2;
    obs.point[2] = 10;
    std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
    const double centre[3] = {1, 2, 0};
    const double q[4] = {1, 0, 0, 0};
    double r[2];
    ASSERT_TRUE(evaluate(*cost, {centre, q}, r));
    EXPECT_NEAR(r[0], 320, 1e-12);
    EXPECT_NEAR(r[1], 240, 1e-12);
  }
  // q = 90 degrees about +z maps world x to camera y: g = (1, 0, 5) is seen at camera
  // (0, 1, 5), pixel (0, 20) with fx = fy = 100, c = 0.
  {
    const PinholeIntrinsics K{100, 100, 0, 0};
    Observation2D3D obs;
    obs.point[0] = 1;
    obs.point[1] = 0;
    obs.point[2] = 5;
    std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
    const double centre[3] = {0, 0, 0};
    const double q[4] = {std::sqrt(0.5), 0, 0, std::sqrt(0.5)};
    double r[2];
    ASSERT_TRUE(evaluate(*cost, {centre, q}, r));
    EXPECT_NEAR(r[0], 0, 1e-12);
    EXPECT_NEAR(r[1], 20, 1e-12);
  }
}

TEST(PoseObservationCost, PointNotInFrontFailsTheEvaluation) {
  const PinholeIntrinsics K{100, 100, 0, 0};
  const double centre[3] = {0, 0, 0};
  const double q[4] = {1, 0, 0, 0};
  // Behind, exactly on the camera plane, and in front but closer than min_depth.
  for (const double z : {-5.0, 0.0, 1e-7}) {
    SCOPED_TRACE("depth " + std::to_string(z));
    Observation2D3D obs;
    obs.point[0] = 1;
    obs.point[1] = 2;
    obs.point[2] = z;
    std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
    double r[2] = {7, 7};
    std::vector<std::vector<double>> jac;
    EXPECT_FALSE(evaluate(*cost, {centre, q}, r));
    EXPECT_FALSE(evaluate(*cost, {centre, q}, r, &jac));
  }
  // A zero quaternion is refused too, rather than throwing through Ceres.
  Observation2D3D obs;
  obs.point[2] = 10;
  std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
  const double zero_q[4] = {0, 0, 0, 0};
  double r[2];
  EXPECT_FALSE(evaluate(*cost, {centre, zero_q}, r));
}

TEST(PoseObservationCost, InfeasibleStartMakesSolveFailCleanly) {
  // The documented consequence of returning false: Ceres refuses a start with a point
  // behind the camera (FAILURE at iteration 0) and leaves the parameters untouched.
  const PinholeIntrinsics K = realistic_intrinsics();
  Observation2D3D in_front, behind;
  in_front.point[2] = 5;
  behind.point[2] = -5;
  double centre[3] = {0.1, 0.2, 0.3};
  double q[4] = {1, 0, 0, 0};
  ceres::Problem problem;
  add_pose_observation(problem, centre, q, in_front, K);
  add_pose_observation(problem, centre, q, behind, K);
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_EQ(summary.termination_type, ceres::FAILURE) << summary.BriefReport();
  EXPECT_EQ(centre[0], 0.1);
  EXPECT_EQ(q[0], 1);
}

// ---------------------------------------------------------------------------------------
// Jacobians against ceres::GradientChecker (central differences in the tangent space of
// the quaternion manifold).

TEST(PoseObservationCost, GradientCheckerPassesAtRandomStates) {
  std::mt19937 rng(7);
  const PinholeIntrinsics K = realistic_intrinsics();
  ceres::QuaternionManifold quaternion_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, &quaternion_manifold};
  std::uniform_real_distribution<double> pixel_noise(-30, 30);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Pose pose = random_pose(rng);
    Observation2D3D obs = synthetic_observations(pose, K, 1, rng)[0];
    obs.pixel[0] += pixel_noise(rng);  // a non-zero residual
    obs.pixel[1] += pixel_noise(rng);
    std::unique_ptr<ceres::CostFunction> cost(PoseObservationCost::Create(obs, K));
    ceres::GradientChecker checker(cost.get(), &manifolds, ceres::NumericDiffOptions());
    const double* blocks[] = {pose.centre, pose.q};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(blocks, 1e-6, &results)) << results.error_log;
    EXPECT_GT(results.local_jacobians[1].norm(), 0);  // the rotation is really checked
  }
}

// A control: the same check must catch a Jacobian that is wrong (here the centre's z
// enters through its value only, so its derivative is lost).
struct BrokenCost {
  template <typename T>
  bool operator()(const T* const centre, const T* const q, T* residual) const {
    T c[3] = {centre[0], centre[1], T(geomloss::value_of(centre[2]))};
    const auto pose = geomloss::world_to_camera(c, q);
    const double g[3] = {0.3, -0.2, 6};
    return geomloss::project_point(pose, PinholeIntrinsics{500, 500, 320, 240}, g, 1e-6,
                                   residual);
  }
};

TEST(PoseObservationCost, GradientCheckerCatchesAWrongJacobian) {
  ceres::AutoDiffCostFunction<BrokenCost, 2, 3, 4> cost(new BrokenCost);
  ceres::QuaternionManifold quaternion_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, &quaternion_manifold};
  ceres::GradientChecker checker(&cost, &manifolds, ceres::NumericDiffOptions());
  const double centre[3] = {0.1, 0.2, 0.3};
  const double q[4] = {1, 0, 0, 0};
  const double* blocks[] = {centre, q};
  EXPECT_FALSE(checker.Probe(blocks, 1e-6, nullptr));
}

TEST(ReprojectionBetweenPosesCost, GradientCheckerPassesAtRandomStates) {
  std::mt19937 rng(11);
  const PinholeIntrinsics K = realistic_intrinsics();
  const ImageBounds bounds = realistic_bounds();
  ReprojectionOptions options;
  options.margin = 1000;  // keep the point used under the checker's small steps
  ceres::QuaternionManifold quaternion_manifold;
  const std::vector<const ceres::Manifold*> manifolds = {nullptr, &quaternion_manifold, nullptr,
                                                         &quaternion_manifold};
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Pose b = random_pose(rng);
    const Pose a = perturbed(b, 0.2, 5, rng);
    // A point 6 m in front of B near its image centre: in front of A too.
    double g[3];
    back_project(b, K, 300, 250, 6, g);
    std::unique_ptr<ceres::CostFunction> cost(
        ReprojectionBetweenPosesCost::Create(g, K, bounds, options));
    ASSERT_EQ(cost->parameter_block_sizes(), (std::vector<int32_t>{3, 4, 3, 4}));
    ceres::GradientChecker checker(cost.get(), &manifolds, ceres::NumericDiffOptions());
    const double* blocks[] = {a.centre, a.q, b.centre, b.q};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(blocks, 1e-6, &results)) << results.error_log;
    EXPECT_GT(results.residuals.norm(), 1);  // a non-trivial state
    for (int i = 0; i < 4; ++i) EXPECT_GT(results.local_jacobians[i].norm(), 0);
  }
}

// ---------------------------------------------------------------------------------------
// ReprojectionBetweenPosesCost: values, exclusion.

TEST(ReprojectionBetweenPosesCost, ResidualByHand) {
  // B at the identity, A moved by 0.1 along x: g = (1, 2, 10) is at A's camera
  // (0.9, 2, 10), pixel (9, 20), and at B's pixel (10, 20): r = (-1, 0).
  const PinholeIntrinsics K{100, 100, 0, 0};
  const double g[3] = {1, 2, 10};
  std::unique_ptr<ceres::CostFunction> cost(
      ReprojectionBetweenPosesCost::Create(g, K, ImageBounds{}, ReprojectionOptions{}));
  const double centre_a[3] = {0.1, 0, 0}, centre_b[3] = {0, 0, 0};
  const double q[4] = {1, 0, 0, 0};
  double r[2];
  ASSERT_TRUE(evaluate(*cost, {centre_a, q, centre_b, q}, r));
  EXPECT_NEAR(r[0], -1, 1e-12);
  EXPECT_NEAR(r[1], 0, 1e-12);
}

TEST(ReprojectionBetweenPosesCost, IdenticalPosesGiveZero) {
  std::mt19937 rng(3);
  const PinholeIntrinsics K = realistic_intrinsics();
  for (int trial = 0; trial < 10; ++trial) {
    const Pose pose = random_pose(rng);
    const Observation2D3D obs = synthetic_observations(pose, K, 1, rng)[0];
    std::unique_ptr<ceres::CostFunction> cost(ReprojectionBetweenPosesCost::Create(
        obs.point, K, realistic_bounds(), ReprojectionOptions{}));
    double r[2] = {1, 1};
    std::vector<std::vector<double>> jac;
    ASSERT_TRUE(evaluate(*cost, {pose.centre, pose.q, pose.centre, pose.q}, r, &jac));
    EXPECT_EQ(r[0], 0);
    EXPECT_EQ(r[1], 0);
    // The point is used (not excluded): its Jacobian is not zero.
    double sum = 0;
    for (double v : jac[0]) sum += std::abs(v);
    EXPECT_GT(sum, 0);
  }
}

TEST(ReprojectionBetweenPosesCost, ExcludedPointGivesZeroResidualAndJacobian) {
  const PinholeIntrinsics K{100, 100, 320, 240};
  const ImageBounds bounds = ImageBounds::pixels(640, 480);
  const double q[4] = {1, 0, 0, 0};
  const double origin[3] = {0, 0, 0};
  const double behind_a[3] = {0, 0, 20};  // a camera at z = 20 has g = (0, 0, 10) behind it
  const double shifted[3] = {-1, 0, 0};  // g = (3, 0, 1) at A's (4, 0, 1): u = 720 > 640
  struct Case {
    const char* what;
    double g[3];
    const double* centre_a;
    const double* centre_b;
    double margin;
    bool excluded;
  };
  const Case cases[] = {
      {"behind A", {0, 0, 10}, behind_a, origin, 0, true},
      {"behind B", {0, 0, 10}, origin, behind_a, 0, true},
      {"outside A's image", {3, 0, 1}, shifted, origin, 0, true},
      {"inside the margin", {3, 0, 1}, shifted, origin, 200, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    ReprojectionOptions options;
    options.margin = c.margin;
    std::unique_ptr<ceres::CostFunction> cost(
        ReprojectionBetweenPosesCost::Create(c.g, K, bounds, options));
    double r[2] = {7, 7};
    std::vector<std::vector<double>> jac;
    ASSERT_TRUE(evaluate(*cost, {c.centre_a, q, c.centre_b, q}, r, &jac));
    double jac_sum = 0;
    for (const auto& block : jac) {
      for (double v : block) jac_sum += std::abs(v);
    }
    if (c.excluded) {
      EXPECT_EQ(r[0], 0);
      EXPECT_EQ(r[1], 0);
      EXPECT_EQ(jac_sum, 0);
    } else {
      EXPECT_NEAR(r[0], 720 - 620, 1e-9);  // A sees u = 720, B sees u = 620
      EXPECT_NEAR(r[1], 0, 1e-9);
      EXPECT_GT(jac_sum, 0);
    }
    // Without Jacobians the residual is the same.
    double r2[2];
    ASSERT_TRUE(evaluate(*cost, {c.centre_a, q, c.centre_b, q}, r2));
    EXPECT_EQ(r2[0], r[0]);
    EXPECT_EQ(r2[1], r[1]);
  }
}

TEST(ReprojectionBetweenPosesCost, FineTuningAAgainstConstantBRecoversB) {
  std::mt19937 rng(5);
  const PinholeIntrinsics K = realistic_intrinsics();
  const Pose b = random_pose(rng);
  Pose a = perturbed(b, 0.3, 10, rng);
  const std::vector<Observation2D3D> scene = synthetic_observations(b, K, 100, rng);
  ReprojectionOptions options;
  options.margin = 100;
  options.norm = Norm::huber(1.0);
  Pose b_copy = b;
  ceres::Problem problem;
  // One loss shared by every block (the problem deletes it once).
  ceres::LossFunction* loss = loss_function_for_norm(options.norm).release();
  for (const Observation2D3D& obs : scene) {
    add_reprojection_between_poses(problem, a.centre, a.q, b_copy.centre, b_copy.q, obs.point,
                                   K, realistic_bounds(), options, loss);
  }
  problem.SetParameterBlockConstant(b_copy.centre);
  problem.SetParameterBlockConstant(b_copy.q);
  ASSERT_TRUE(problem.HasManifold(a.q));
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = 100;
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-16;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_LT(centre_error(a, b), 1e-8) << summary.BriefReport();
  EXPECT_LT(quaternion_error(a.q, b.q), 1e-8) << summary.BriefReport();
  // B did not move.
  EXPECT_EQ(centre_error(b_copy, b), 0);
  EXPECT_EQ(quaternion_error(b_copy.q, b.q), 0);
}

// ---------------------------------------------------------------------------------------
// refine_pose.

TEST(RefinePose, RecoversTheTruePoseFromNoiselessObservations) {
  std::mt19937 rng(1);
  const PinholeIntrinsics K = realistic_intrinsics();
  for (int trial = 0; trial < 5; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Pose truth = random_pose(rng);
    const auto observations = synthetic_observations(truth, K, 50, rng);
    Pose estimate = perturbed(truth, 0.3, 10, rng);
    ASSERT_NEAR(centre_error(estimate, truth), 0.3, 1e-12);
    ASSERT_NEAR(angle_error_deg(estimate, truth), 10, 1e-9);
    for (const char* loss : {"none", "cauchy"}) {
      SCOPED_TRACE(loss);
      Pose p = estimate;
      RefinePoseOptions options;
      options.robust_loss = loss;
      const RefinePoseSummary summary = refine_pose(observations, K, p.centre, p.q, options);
      EXPECT_TRUE(summary.converged) << summary.message;
      EXPECT_EQ(summary.num_used, 50);
      EXPECT_EQ(summary.num_behind, 0);
      EXPECT_GT(summary.initial_cost, 100);  // the start really is far off
      EXPECT_LT(summary.final_cost, 1e-12);
      EXPECT_GT(summary.iterations, 0);
      EXPECT_LT(centre_error(p, truth), 1e-8);
      EXPECT_LT(quaternion_error(p.q, truth.q), 1e-8);
      EXPECT_GE(p.q[0], 0);  // returned on the w >= 0 hemisphere
      EXPECT_NEAR(geomloss::quaternion_norm(p.q), 1, 1e-12);
    }
  }
}

TEST(RefinePose, RobustLossRejectsTwentyPercentOutliers) {
  std::mt19937 rng(2);
  const PinholeIntrinsics K = realistic_intrinsics();
  std::uniform_real_distribution<double> offset(50, 200), direction(0, 2 * kPi);
  double worst_robust_centre = 0, worst_robust_angle = 0;
  double best_plain_centre = 1e9, best_plain_angle = 1e9;
  for (int trial = 0; trial < 5; ++trial) {
    const Pose truth = random_pose(rng);
    auto observations = synthetic_observations(truth, K, 50, rng);
    for (int i = 0; i < 10; ++i) {  // 20 % gross outliers: pixels 50-200 px off
      const double d = offset(rng), phi = direction(rng);
      observations[5 * i].pixel[0] += d * std::cos(phi);
      observations[5 * i].pixel[1] += d * std::sin(phi);
    }
    const Pose start = perturbed(truth, 0.3, 10, rng);

    Pose robust = start;
    RefinePoseOptions options;
    options.robust_loss = "cauchy";
    options.loss_scale = 1.0;
    const RefinePoseSummary rs = refine_pose(observations, K, robust.centre, robust.q, options);
    EXPECT_TRUE(rs.converged) << rs.message;
    worst_robust_centre = std::max(worst_robust_centre, centre_error(robust, truth));
    worst_robust_angle = std::max(worst_robust_angle, angle_error_deg(robust, truth));

    Pose plain = start;
    options.robust_loss = "none";
    refine_pose(observations, K, plain.centre, plain.q, options);
    best_plain_centre = std::min(best_plain_centre, centre_error(plain, truth));
    best_plain_angle = std::min(best_plain_angle, angle_error_deg(plain, truth));
  }
  // With points 4-12 m away a pixel is about 1-2.5 cm: the robust estimate is within a
  // small fraction of a pixel, plain least squares is pulled by several pixels.
  EXPECT_LT(worst_robust_centre, 1e-3);
  EXPECT_LT(worst_robust_angle, 5e-3);
  EXPECT_GT(best_plain_centre, 1e-2);
  EXPECT_GT(best_plain_angle, 5e-2);
  RecordProperty("worst_robust_centre_m", std::to_string(worst_robust_centre));
  RecordProperty("worst_robust_angle_deg", std::to_string(worst_robust_angle));
  RecordProperty("best_plain_centre_m", std::to_string(best_plain_centre));
  RecordProperty("best_plain_angle_deg", std::to_string(best_plain_angle));
}

TEST(RefinePose, SkipsAndCountsObservationsBehindTheStart) {
  std::mt19937 rng(4);
  const PinholeIntrinsics K = realistic_intrinsics();
  const Pose truth = random_pose(rng);
  auto observations = synthetic_observations(truth, K, 50, rng);
  // Five observations of points behind the camera, with arbitrary pixels.
  for (int i = 0; i < 5; ++i) {
    Observation2D3D obs;
    obs.pixel[0] = 100 + 10 * i;
    obs.pixel[1] = 200;
    back_project(truth, K, 300, 200, -5.0 - i, obs.point);
    observations.push_back(obs);
  }
  Pose p = perturbed(truth, 0.3, 10, rng);
  RefinePoseOptions options;
  options.robust_loss = "none";
  const RefinePoseSummary summary = refine_pose(observations, K, p.centre, p.q, options);
  EXPECT_TRUE(summary.converged) << summary.message;
  EXPECT_EQ(summary.num_used, 50);
  EXPECT_EQ(summary.num_behind, 5);
  EXPECT_LT(centre_error(p, truth), 1e-8);
  EXPECT_LT(quaternion_error(p.q, truth.q), 1e-8);
}

TEST(RefinePose, NothingInFrontSolvesNothing) {
  std::vector<Observation2D3D> observations(3);
  for (auto& obs : observations) obs.point[2] = -4;
  double centre[3] = {0, 0, 0};
  double q[4] = {2, 0, 0, 0};
  const RefinePoseSummary summary =
      refine_pose(observations, realistic_intrinsics(), centre, q, RefinePoseOptions());
  EXPECT_FALSE(summary.converged);
  EXPECT_EQ(summary.num_used, 0);
  EXPECT_EQ(summary.num_behind, 3);
  EXPECT_NE(summary.message.find("no observation in front"), std::string::npos);
  EXPECT_EQ(q[0], 1);  // normalised only
  EXPECT_EQ(centre[2], 0);
}

TEST(RefinePose, RejectsBadInput) {
  std::mt19937 rng(6);
  const PinholeIntrinsics K = realistic_intrinsics();
  const Pose truth = random_pose(rng);
  auto observations = synthetic_observations(truth, K, 10, rng);
  Pose p = truth;
  double zero_q[4] = {0, 0, 0, 0};
  EXPECT_THROW(refine_pose(observations, K, p.centre, zero_q), std::invalid_argument);
  double nan_centre[3] = {0, std::nan(""), 0};
  EXPECT_THROW(refine_pose(observations, K, nan_centre, p.q), std::invalid_argument);
  RefinePoseOptions options;
  options.robust_loss = "welsch";
  EXPECT_THROW(refine_pose(observations, K, p.centre, p.q, options), std::invalid_argument);
  options = RefinePoseOptions();
  options.max_iterations = -1;
  EXPECT_THROW(refine_pose(observations, K, p.centre, p.q, options), std::invalid_argument);
  options = RefinePoseOptions();
  observations[3].point[1] = std::nan("");
  try {
    refine_pose(observations, K, p.centre, p.q, options);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observation 3"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// Robust losses.

TEST(LossFunctions, KnownNamesGiveTheirCeresLoss) {
  EXPECT_EQ(make_loss_function("none", 1.0), nullptr);
  EXPECT_EQ(make_loss_function("none", 0.0), nullptr);  // scale ignored
  for (const char* name : {"huber", "soft_l1", "cauchy", "arctan", "tukey"}) {
    SCOPED_TRACE(name);
    const auto loss = make_loss_function(name, 2.0);
    ASSERT_NE(loss, nullptr);
    double rho[3];
    loss->Evaluate(0.0, rho);  // every one is rho(0) = 0, rho'(0) = 1
    EXPECT_NEAR(rho[0], 0, 1e-15);
    EXPECT_NEAR(rho[1], 1, 1e-12);
    loss->Evaluate(1e6, rho);  // and robust: far below plain squares for outliers
    EXPECT_LT(rho[0], 1e5);
  }
  double rho[3];
  make_loss_function("huber", 2.0)->Evaluate(1.0, rho);  // inside: s
  EXPECT_DOUBLE_EQ(rho[0], 1.0);
  make_loss_function("huber", 2.0)->Evaluate(16.0, rho);  // outside: 2 a sqrt(s) - a^2
  EXPECT_DOUBLE_EQ(rho[0], 2 * 2 * 4 - 4);
  make_loss_function("cauchy", 2.0)->Evaluate(16.0, rho);  // a^2 log(1 + s / a^2)
  EXPECT_DOUBLE_EQ(rho[0], 4 * std::log(5.0));
  make_loss_function("tukey", 2.0)->Evaluate(16.0, rho);  // saturated: a^2 / 3
  EXPECT_DOUBLE_EQ(rho[0], 4.0 / 3.0);
}

TEST(LossFunctions, UnknownNameOrBadScaleIsAClearError) {
  for (const char* name : {"Huber", "l1", "", "welsch"}) {
    SCOPED_TRACE(name);
    try {
      make_loss_function(name, 1.0);
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + std::string(name) + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("none, huber, soft_l1, cauchy, arctan, tukey"), std::string::npos)
          << what;
    }
  }
  for (const double scale : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    SCOPED_TRACE(scale);
    EXPECT_THROW(make_loss_function("cauchy", scale), std::invalid_argument);
  }
}

TEST(LossFunctions, LossForNormMatchesTheCoreNorm) {
  // Ceres' cost 0.5 rho(|r|^2) must equal the core's ||r||_g, inside and outside the
  // robust region.
  const double residuals[][2] = {{0, 0}, {0.3, -0.4}, {1, 1}, {2.5, -1}, {-7, 3}, {40, 9}};
  for (const Norm& norm : {Norm::squared_l2(), Norm::huber(1.5), Norm::tukey(3.0)}) {
    SCOPED_TRACE(norm.name());
    const auto loss = loss_function_for_norm(norm);
    ASSERT_NE(loss, nullptr);
    for (const auto& r : residuals) {
      double rho[3];
      loss->Evaluate(r[0] * r[0] + r[1] * r[1], rho);
      EXPECT_NEAR(0.5 * rho[0], norm(r, 2), 1e-12 * std::max(1.0, norm(r, 2)));
    }
  }
  EXPECT_THROW(loss_function_for_norm(Norm::l1()), std::invalid_argument);
  EXPECT_THROW(loss_function_for_norm(Norm::l2()), std::invalid_argument);
}

}  // namespace
