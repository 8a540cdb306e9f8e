#include "geomloss/ceres/pose_costs.h"

namespace geomloss::ceres_adapter {

ceres::CostFunction* PoseObservationCost::Create(const Observation2D3D& observation,
                                                 const PinholeIntrinsics& K, double min_depth) {
  // Residuals: 2 (pixels). Blocks: centre[3], q[4].
  return new ceres::AutoDiffCostFunction<PoseObservationCost, 2, 3, 4>(
      new PoseObservationCost(observation, K, min_depth));
}

ceres::CostFunction* ReprojectionBetweenPosesCost::Create(const double point[3],
                                                          const PinholeIntrinsics& K,
                                                          const ImageBounds& bounds,
                                                          const ReprojectionOptions& options) {
  // Residuals: 2 (pixels). Blocks: centre_a[3], q_a[4], centre_b[3], q_b[4].
  return new ceres::AutoDiffCostFunction<ReprojectionBetweenPosesCost, 2, 3, 4, 3, 4>(
      new ReprojectionBetweenPosesCost(point, K, bounds, options));
}

void set_quaternion_manifold(ceres::Problem& problem, double* q) {
  if (!problem.HasManifold(q)) problem.SetManifold(q, new ceres::QuaternionManifold);
}

ceres::ResidualBlockId add_pose_observation(ceres::Problem& problem, double* centre, double* q,
                                            const Observation2D3D& observation,
                                            const PinholeIntrinsics& K, ceres::LossFunction* loss,
                                            double min_depth) {
  ceres::ResidualBlockId id = problem.AddResidualBlock(
      PoseObservationCost::Create(observation, K, min_depth), loss, centre, q);
  set_quaternion_manifold(problem, q);
  return id;
}

ceres::ResidualBlockId add_reprojection_between_poses(
    ceres::Problem& problem, double* centre_a, double* q_a, double* centre_b, double* q_b,
    const double point[3], const PinholeIntrinsics& K, const ImageBounds& bounds,
    const ReprojectionOptions& options, ceres::LossFunction* loss) {
  ceres::ResidualBlockId id = problem.AddResidualBlock(
      ReprojectionBetweenPosesCost::Create(point, K, bounds, options), loss, centre_a, q_a,
      centre_b, q_b);
  set_quaternion_manifold(problem, q_a);
  set_quaternion_manifold(problem, q_b);
  return id;
}

}  // namespace geomloss::ceres_adapter
