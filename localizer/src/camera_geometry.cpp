#include "geomloss/localizer/camera_geometry.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "geomloss/sfm/camera_models.h"

namespace geomloss::localizer {

Eigen::Vector2d undistort_pixel(const sfm::Camera& camera, const Eigen::Vector2d& pixel) {
  const sfm::PinholeIntrinsics K = sfm::pinhole_intrinsics(camera);
  if (!sfm::has_distortion(camera)) return pixel;
  // Fixed point on u <- u + (target - project(u)) / f: the distortion's Jacobian is close to
  // the identity for the mild distortion SfM cameras have.
  Eigen::Vector2d uv((pixel.x() - K.cx) / K.fx, (pixel.y() - K.cy) / K.fy);
  for (int it = 0; it < 100; ++it) {
    const Eigen::Vector2d projected = sfm::project_normalized(camera.model, camera.params, uv);
    const Eigen::Vector2d step((pixel.x() - projected.x()) / K.fx,
                               (pixel.y() - projected.y()) / K.fy);
    uv += step;
    if (std::abs(step.x() * K.fx) + std::abs(step.y() * K.fy) < 1e-9) break;
  }
  return {K.fx * uv.x() + K.cx, K.fy * uv.y() + K.cy};
}

}  // namespace geomloss::localizer
