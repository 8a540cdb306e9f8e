#include "geomloss/ceres/refine_pose.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "geomloss/ceres/loss_functions.h"
#include "geomloss/quaternion.h"

namespace geomloss::ceres_adapter {
namespace {

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

// The unit quaternion of q on the w >= 0 hemisphere, written back into q.
void canonicalise(double q[4]) {
  double unit[4];
  quaternion_normalize(q, unit);
  quaternion_canonical_hemisphere(unit, q);
}

}  // namespace

RefinePoseSummary refine_pose(const std::vector<Observation2D3D>& observations,
                              const PinholeIntrinsics& K, double centre[3], double q[4],
                              const RefinePoseOptions& options) {
  if (!all_finite(centre, 3)) {
    throw std::invalid_argument("refine_pose: the starting centre is not finite");
  }
  if (!all_finite(q, 4)) {
    throw std::invalid_argument("refine_pose: the starting quaternion is not finite");
  }
  canonicalise(q);  // throws std::invalid_argument on a zero quaternion

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;  // 6 unknowns
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;
  std::string error;
  if (!solver_options.IsValid(&error)) {
    throw std::invalid_argument("refine_pose: invalid solver options: " + error);
  }
  if (!(options.min_depth >= 0) || !std::isfinite(options.min_depth)) {
    throw std::invalid_argument("refine_pose: min_depth must be finite and >= 0, got " +
                                std::to_string(options.min_depth));
  }
  // Validates the name and scale before anything is built; the problem takes ownership
  // (once, although every residual block shares it).
  std::unique_ptr<ceres::LossFunction> loss =
      make_loss_function(options.robust_loss, options.loss_scale);

  // Everything is checked before the problem is built: once a residual block holds the
  // loss, the problem deletes it, and throwing then would free it twice.
  for (std::size_t i = 0; i < observations.size(); ++i) {
    if (!all_finite(observations[i].pixel, 2) || !all_finite(observations[i].point, 3)) {
      throw std::invalid_argument("refine_pose: observation " + std::to_string(i) +
                                  " has a non-finite pixel or point");
    }
  }

  RefinePoseSummary summary;
  ceres::Problem problem;
  const WorldToCamera<double> start = world_to_camera(centre, q);
  for (const Observation2D3D& obs : observations) {
    double uv[2];
    if (!project_point(start, K, obs.point, options.min_depth, uv)) {
      ++summary.num_behind;
      continue;
    }
    add_pose_observation(problem, centre, q, obs, K, loss.get(), options.min_depth);
    ++summary.num_used;
  }
  if (summary.num_used == 0) {
    summary.message = "no observation in front of the starting pose (" +
                      std::to_string(summary.num_behind) + " behind); nothing solved";
    return summary;  // loss is freed here: no residual block took it
  }
  loss.release();  // now owned by problem

  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  canonicalise(q);

  summary.initial_cost = ceres_summary.initial_cost;
  summary.final_cost = ceres_summary.final_cost;
  summary.iterations =
      ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps;
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.message = ceres_summary.message;
  return summary;
}

}  // namespace geomloss::ceres_adapter
