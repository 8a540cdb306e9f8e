// The query and map cameras as a pinhole: distorted pixels of the scene model's cameras are
// mapped to the pixels an undistorted pinhole with the same focal length and principal point
// would see, so the minimal solver, the RANSAC test and the Ceres pose cost (all pinhole) can
// be used for every camera model the scene model projects (ids 0-4). The pinhole part itself
// is sfm::pinhole_intrinsics (geomloss/sfm/camera_models.h).
#pragma once

#include <Eigen/Core>

#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::localizer {

// The pinhole pixel of a distorted pixel: inverts sfm::project_normalized by fixed-point
// iteration (to 1e-9 px; the distortion of real cameras is mild enough to converge).
Eigen::Vector2d undistort_pixel(const sfm::Camera& camera, const Eigen::Vector2d& pixel);

}  // namespace geomloss::localizer
