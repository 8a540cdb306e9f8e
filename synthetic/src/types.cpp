#include "geomloss/synthetic/types.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "geomloss/quaternion.h"

namespace geomloss::synthetic {

std::array<double, 9> Pose::rotation() const {
  std::array<double, 9> R{};
  double unit[4];
  quaternion_normalize(q.data(), unit);
  quaternion_to_rotation_matrix(unit, R.data());
  return R;
}

Eigen::Vector3d Pose::to_camera(const Eigen::Vector3d& g) const {
  const auto R = rotation();
  const Eigen::Vector3d d = g - centre;
  return {R[0] * d.x() + R[1] * d.y() + R[2] * d.z(), R[3] * d.x() + R[4] * d.y() + R[5] * d.z(),
          R[6] * d.x() + R[7] * d.y() + R[8] * d.z()};
}

Pose look_along(const Eigen::Vector3d& centre, const Eigen::Vector3d& forward,
                const Eigen::Vector3d& up, double roll_rad) {
  if (!(forward.norm() > 0)) throw std::invalid_argument("look_along: zero forward direction");
  const Eigen::Vector3d z = forward.normalized();
  Eigen::Vector3d x = z.cross(up);  // camera right
  if (!(x.norm() > 1e-9)) throw std::invalid_argument("look_along: forward is parallel to up");
  x.normalize();
  Eigen::Vector3d y = z.cross(x);  // camera down
  // Roll about the optical axis.
  const double c = std::cos(roll_rad), s = std::sin(roll_rad);
  const Eigen::Vector3d xr = c * x + s * y;
  const Eigen::Vector3d yr = -s * x + c * y;
  // World-to-camera rotation: rows are the camera axes in world coordinates.
  double R[9] = {xr.x(), xr.y(), xr.z(), yr.x(), yr.y(), yr.z(), z.x(), z.y(), z.z()};
  Pose pose;
  pose.centre = centre;
  rotation_matrix_to_quaternion(R, pose.q.data());
  return pose;
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose out;
  out.centre = a.centre + s * (b.centre - a.centre);
  // Eigen's constructor takes (w, x, y, z); this is the one conversion point here.
  const Eigen::Quaterniond qa(a.q[0], a.q[1], a.q[2], a.q[3]);
  const Eigen::Quaterniond qb(b.q[0], b.q[1], b.q[2], b.q[3]);
  const Eigen::Quaterniond qs = qa.normalized().slerp(s, qb.normalized());
  out.q = {qs.w(), qs.x(), qs.y(), qs.z()};
  if (out.q[0] < 0) {
    for (double& c : out.q) c = -c;
  }
  return out;
}

Camera Camera::with_hfov(int width, int height, double hfov_deg) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("Camera::with_hfov: image size " + std::to_string(width) + " x " +
                                std::to_string(height) + " is not positive");
  }
  if (!(hfov_deg > 0 && hfov_deg < 180)) {
    throw std::invalid_argument("Camera::with_hfov: field of view must be in (0, 180) degrees");
  }
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 0.5 * width / std::tan(0.5 * hfov_deg * 3.14159265358979323846 / 180.0);
  cam.cx = 0.5 * width;
  cam.cy = 0.5 * height;
  return cam;
}

double Camera::hfov_deg() const { return 2.0 * std::atan(0.5 * width / fx) * 180.0 / 3.14159265358979323846; }

}  // namespace geomloss::synthetic
