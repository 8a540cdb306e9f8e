// Ceres cost functions built from the header-only core (geomloss/projection.h,
// geomloss/reprojection.h); no formula is re-derived here. Conventions as everywhere in
// geomloss: a pose is (centre, q) with centre the camera centre in world coordinates and q
// = (w, x, y, z) a Hamilton quaternion rotating world into camera coordinates; a world
// point g is seen at pixel K R(q) (g - centre), camera looking down +z, x right, y down.
//
// Parameter block layouts (every cost below uses only these two kinds of block):
//   centre[3] = (x, y, z), world coordinates.
//   q[4]      = (w, x, y, z). Put it on ceres::QuaternionManifold (same storage order);
//               the add_* helpers below do this. q is normalised inside the cost, so its
//               scale never matters; a zero or non-finite q makes Evaluate return false.
#pragma once

#include <cmath>

#include <ceres/ceres.h>

#include "geomloss/projection.h"
#include "geomloss/quaternion.h"
#include "geomloss/reprojection.h"
#include "geomloss/scalar.h"

namespace geomloss::ceres_adapter {

// One 2D-3D correspondence: the pixel (u, v) at which the world point is observed, in the
// coordinates PinholeIntrinsics produces (not relative to the principal point).
struct Observation2D3D {
  double pixel[2] = {0, 0};
  double point[3] = {0, 0, 0};
};

// Residual of a camera pose against one 2D-3D observation, in pixels:
//   r = pi(centre, q, g) - (u, v)            (2 residuals)
// Parameter blocks: centre[3], q[4] (layouts above).
//
// Behind the camera: when g has depth <= min_depth in the camera, operator() returns
// false and writes nothing. Ceres treats that as "cannot evaluate here": a trust-region
// step that would put an observed point behind the camera is rejected and the radius
// shrinks, so the solver stays in the region where every point is in front (Ceres'
// documented constraint mechanism, cost_function.h). No division by a near-zero depth
// ever happens, so no Inf/NaN reaches a Jet. The start must be feasible: a point behind
// the camera at the initial state makes Solve fail at iteration 0, so drop such
// observations before solving (refine_pose does, and counts them).
class PoseObservationCost {
 public:
  PoseObservationCost(const Observation2D3D& observation, const PinholeIntrinsics& K,
                      double min_depth = ReprojectionOptions().min_depth)
      : observation_(observation), K_(K), min_depth_(min_depth) {}

  template <typename T>
  bool operator()(const T* const centre, const T* const q, T* residual) const {
    if (!is_usable_quaternion(q)) return false;
    const WorldToCamera<T> pose = world_to_camera(centre, q);
    T uv[2];
    if (!project_point(pose, K_, observation_.point, min_depth_, uv)) return false;
    residual[0] = uv[0] - T(observation_.pixel[0]);
    residual[1] = uv[1] - T(observation_.pixel[1]);
    return true;
  }

  // AutoDiffCostFunction<PoseObservationCost, 2, 3, 4>; the caller (or ceres::Problem)
  // owns the result.
  static ceres::CostFunction* Create(const Observation2D3D& observation,
                                     const PinholeIntrinsics& K,
                                     double min_depth = ReprojectionOptions().min_depth);

 private:
  Observation2D3D observation_;
  PinholeIntrinsics K_;
  double min_depth_;
};

// The paper's reprojection residual (section 3.3.4, eq. (7)) of one scene point g between pose A
// (the prediction being refined) and pose B (the label):
//   r = pi(centre_a, q_a, g) - pi(centre_b, q_b, g)        (2 residuals, pixels)
// Parameter blocks: centre_a[3], q_a[4], centre_b[3], q_b[4] (layouts above). To fine-tune
// A against a label, mark B's two blocks constant.
//
// Excluded point: when reprojection_residual excludes g (depth <= options.min_depth in A
// or B, or A's projection outside bounds + options.margin) the residual is (0, 0) with a
// zero Jacobian and Evaluate succeeds, exactly as the core's loss skips the point; the cost
// is therefore piecewise smooth, with jumps where a point enters or leaves the used set.
//
// options.norm is NOT applied here: Ceres squares residuals and applies robust norms
// through a ceres::LossFunction. loss_function_for_norm(options.norm) (loss_functions.h)
// gives the loss whose cost equals ||r||_g, where one exists.
class ReprojectionBetweenPosesCost {
 public:
  ReprojectionBetweenPosesCost(const double point[3], const PinholeIntrinsics& K,
                               const ImageBounds& bounds, const ReprojectionOptions& options)
      : point_{point[0], point[1], point[2]}, K_(K), bounds_(bounds), options_(options) {}

  template <typename T>
  bool operator()(const T* const centre_a, const T* const q_a, const T* const centre_b,
                  const T* const q_b, T* residual) const {
    if (!is_usable_quaternion(q_a) || !is_usable_quaternion(q_b)) return false;
    const WorldToCamera<T> pose_a = world_to_camera(centre_a, q_a);
    const WorldToCamera<T> pose_b = world_to_camera(centre_b, q_b);
    if (!reprojection_residual(pose_a, pose_b, K_, bounds_, point_, options_, residual)) {
      residual[0] = T(0);
      residual[1] = T(0);
    }
    return true;
  }

  // AutoDiffCostFunction<ReprojectionBetweenPosesCost, 2, 3, 4, 3, 4>.
  static ceres::CostFunction* Create(const double point[3], const PinholeIntrinsics& K,
                                     const ImageBounds& bounds,
                                     const ReprojectionOptions& options);

 private:
  double point_[3];
  PinholeIntrinsics K_;
  ImageBounds bounds_;
  ReprojectionOptions options_;
};

// Puts q[4] on ceres::QuaternionManifold unless the block already has a manifold (a
// caller's own choice is kept). q must already be a parameter block of problem. The
// manifold is allocated with new: the problem must own manifolds
// (Problem::Options::manifold_ownership == TAKE_OWNERSHIP, the default).
void set_quaternion_manifold(ceres::Problem& problem, double* q);

// Adds PoseObservationCost for (centre, q) and puts q on the quaternion manifold. loss may
// be nullptr (plain squares) and is owned as the problem's options say. The observation
// must be in front of the camera at the current (centre, q): see PoseObservationCost.
ceres::ResidualBlockId add_pose_observation(ceres::Problem& problem, double* centre, double* q,
                                            const Observation2D3D& observation,
                                            const PinholeIntrinsics& K,
                                            ceres::LossFunction* loss = nullptr,
                                            double min_depth = ReprojectionOptions().min_depth);

// Adds ReprojectionBetweenPosesCost for point g between A and B, and puts q_a and q_b on
// the quaternion manifold. Call problem.SetParameterBlockConstant on centre_b and q_b to
// refine A against a fixed label.
ceres::ResidualBlockId add_reprojection_between_poses(
    ceres::Problem& problem, double* centre_a, double* q_a, double* centre_b, double* q_b,
    const double point[3], const PinholeIntrinsics& K, const ImageBounds& bounds,
    const ReprojectionOptions& options, ceres::LossFunction* loss = nullptr);

}  // namespace geomloss::ceres_adapter
