// Reads a COLMAP model (any model geomloss reads: a COLMAP folder, .nvm or .out), moves one
// camera away from its pose and brings it back with geomloss' Ceres pose refinement over the
// camera's 2D-3D observations (geomloss/ceres/refine_pose.h).
//
//   refine_pose MODEL [IMAGE_NAME]
//
// Prints the pose error before and after. Exit status 0 when Ceres converged, 1 otherwise,
// 2 for a usage or input error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/ceres/refine_pose.h"
#include "geomloss/quaternion.h"
#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/open_model.h"

namespace {

using geomloss::sfm::Image;
using geomloss::sfm::Scene;

// The image to refine: the one named, else the one with the most observed 3-D points.
const Image& pick_image(const Scene& scene, const std::string& name) {
  const Image* best = nullptr;
  for (const auto& [id, image] : scene.images) {
    if (!name.empty() && image.name == name) return image;
    if (name.empty() && (!best || image.num_points3D() > best->num_points3D())) best = &image;
  }
  if (!best) throw std::runtime_error(name.empty() ? "the model has no images" : "no image named '" + name + "'");
  return *best;
}

// A pose error: the distance of the centres and the angle of the rotations (degrees).
void print_error(const char* what, const Eigen::Vector3d& centre, const double q[4], const Image& truth) {
  const Eigen::Vector3d c = truth.centre();
  const double angle = geomloss::quaternion_angle_deg(q, truth.q.data());
  std::printf("%s: position error %.6g, rotation error %.6g deg\n", what, (centre - c).norm(), angle);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s MODEL [IMAGE_NAME]\n", argv[0]);
    return 2;
  }
  try {
    const Scene scene = geomloss::sfm::open_model(argv[1]).scene;
    const Image& image = pick_image(scene, argc == 3 ? argv[2] : "");
    const geomloss::PinholeIntrinsics K =
        geomloss::sfm::pinhole_intrinsics(scene.cameras.at(image.camera_id)).pinhole();

    std::vector<geomloss::ceres_adapter::Observation2D3D> observations;
    for (const auto& p : image.points2D) {
      if (!p.has_point3D()) continue;
      const Eigen::Vector3d& g = scene.points3D.at(p.point3D_id).xyz;
      observations.push_back({{p.xy.x(), p.xy.y()}, {g.x(), g.y(), g.z()}});
    }
    if (observations.size() < 6) throw std::runtime_error("'" + image.name + "' observes fewer than 6 points");

    // Move the camera by 2 % of its median distance to the points it sees, and turn it by 2
    // degrees about a tilted axis.
    std::vector<double> depth;
    for (const auto& o : observations) depth.push_back((Eigen::Vector3d(o.point[0], o.point[1], o.point[2]) - image.centre()).norm());
    std::nth_element(depth.begin(), depth.begin() + depth.size() / 2, depth.end());
    const double step = 0.02 * depth[depth.size() / 2];
    Eigen::Vector3d centre = image.centre() + step * Eigen::Vector3d(0.6, -0.48, 0.64);
    constexpr double kPi = 3.14159265358979323846;
    const double half = 0.5 * 2.0 * kPi / 180.0;
    const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 2).normalized();
    const double turn[4] = {std::cos(half), std::sin(half) * axis.x(), std::sin(half) * axis.y(), std::sin(half) * axis.z()};
    double q[4];
    geomloss::quaternion_product(turn, image.q.data(), q);

    std::printf("image %s: %zu observations\n", image.name.c_str(), observations.size());
    print_error("start", centre, q, image);
    const auto summary = geomloss::ceres_adapter::refine_pose(observations, K, centre.data(), q);
    print_error("refined", centre, q, image);
    std::printf("ceres: %s after %d iterations, cost %.6g -> %.6g\n", summary.converged ? "converged" : "did not converge",
                summary.iterations, summary.initial_cost, summary.final_cost);
    return summary.converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refine_pose: %s\n", e.what());
    return 2;
  }
}
