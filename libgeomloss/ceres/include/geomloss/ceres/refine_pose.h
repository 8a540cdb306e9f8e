// Refinement of one camera pose against 2D-3D observations (the structure-based
// baseline's final step): minimise 0.5 sum_i rho(|pi(centre, q, g_i) - (u_i, v_i)|^2) over
// centre and q, with q on ceres::QuaternionManifold. Conventions: see pose_costs.h.
#pragma once

#include <string>
#include <vector>

#include "geomloss/ceres/pose_costs.h"
#include "geomloss/projection.h"
#include "geomloss/reprojection.h"

namespace geomloss::ceres_adapter {

struct RefinePoseOptions {
  std::string robust_loss = "cauchy";  // a make_loss_function name
  double loss_scale = 2.0;             // pixels (Ceres' a)
  int max_iterations = 100;
  // A point must have depth > min_depth (world units) at the start, and stays in front.
  double min_depth = ReprojectionOptions().min_depth;
  // Ceres' stopping tolerances, tighter than its defaults so noiseless data converges to
  // machine precision.
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-16;
  double parameter_tolerance = 1e-14;
};

struct RefinePoseSummary {
  double initial_cost = 0;  // Ceres' cost, 0.5 sum rho(|r|^2), pixels^2
  double final_cost = 0;
  int iterations = 0;       // trust-region steps taken, successful or not
  bool converged = false;   // Ceres reported CONVERGENCE (not a limit, not a failure)
  int num_used = 0;         // observations in the problem
  int num_behind = 0;       // observations skipped: not in front of the starting pose
  std::string message;      // Ceres' termination message, or why nothing was solved
};

// Refines (centre, q) in place. q may have any non-zero scale on input; on output it is
// unit and on the w >= 0 hemisphere. Observations not in front of the starting pose
// (depth <= options.min_depth) are not used and are counted in num_behind; with none
// left, nothing is solved (converged = false, pose unchanged but for q's normalisation).
// Throws std::invalid_argument on a zero or non-finite q, a non-finite centre or
// observation, an unknown loss name or invalid solver options.
RefinePoseSummary refine_pose(const std::vector<Observation2D3D>& observations,
                              const PinholeIntrinsics& K, double centre[3], double q[4],
                              const RefinePoseOptions& options = RefinePoseOptions());

}  // namespace geomloss::ceres_adapter
