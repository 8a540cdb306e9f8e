// Fixtures for the tests of evaluation/ and experiments/: a small hand-made dataset written with
// datasets::write_dataset, predictions with known errors, and the info summary.json needs.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "geomloss/evaluation/results.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::evaluation::testing {

using geomloss::testing::read_file_bytes;
using geomloss::testing::TempDir;

// A quaternion (w, x, y, z) of `deg` degrees about the unit axis.
inline Eigen::Vector4d axis_angle_q(double deg, const Eigen::Vector3d& axis) {
  const double half = deg * M_PI / 360.0;
  const Eigen::Vector3d a = axis.normalized() * std::sin(half);
  return {std::cos(half), a.x(), a.y(), a.z()};
}

// A localized result of image `name` with the given label and predicted poses.
inline PoseResult pose_result(const Eigen::Vector3d& label_centre, const Eigen::Vector4d& label_q,
                              const Eigen::Vector3d& predicted_centre, const Eigen::Vector4d& predicted_q,
                              const std::string& name = "x.png") {
  PoseResult r;
  r.image = name;
  r.label_centre = label_centre;
  r.label_q = label_q;
  r.predicted_centre = predicted_centre;
  r.predicted_q = predicted_q;
  return r;
}

// Camera 7 (PINHOLE 640x480); images 1..8 named "frame_N.png" (image 3 is "frame,3.png" to
// exercise CSV quoting) along a street (world y) at (100, 195 + 1.5 N, 5), upright (world z
// up) and looking along +x; images 1-6 train, 7-8 test; 40 points on a wall at x = 108. The
// frame offset is therefore non-zero.
inline datasets::Dataset make_fixture_dataset(const std::filesystem::path& dir) {
  sfm::Scene scene;
  sfm::Camera camera;
  camera.id = 7;
  camera.model = sfm::CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 500, 320, 240};
  scene.cameras[camera.id] = camera;
  std::vector<std::string> train, test;
  for (sfm::image_t id = 1; id <= 8; ++id) {
    sfm::Image image;
    image.id = id;
    image.name = id == 3 ? "frame,3.png" : "frame_" + std::to_string(id) + ".png";
    image.camera_id = camera.id;
    // The rows of R are the camera axes in world coordinates: right = -y, down = -z,
    // forward = +x; its quaternion is (0.5, 0.5, -0.5, 0.5).
    image.q = {0.5, 0.5, -0.5, 0.5};
    image.set_centre(Eigen::Vector3d(100, 195 + 1.5 * id, 5));
    scene.images[id] = image;
    (id <= 6 ? train : test).push_back(image.name);
  }
  for (int i = 0; i < 40; ++i) {
    sfm::Point3D point;
    point.id = static_cast<sfm::point3D_t>(1000 + i);
    point.xyz = Eigen::Vector3d(108, 195 + 0.4 * i, 2 + (i % 5));
    point.rgb = {200, 100, 50};
    scene.points3D[point.id] = point;
  }
  datasets::DatasetMetadata metadata;
  metadata.source_format = datasets::SourceFormat::kSynthetic;
  metadata.units = "metres";
  datasets::write_dataset(dir, scene, train, test, metadata);
  return datasets::read_dataset(dir);
}

// One prediction per named image: the dataset's label pose moved by `offset` metres along
// world x and rotated by `deg` degrees about world z.
inline Prediction prediction_for(const datasets::Dataset& dataset, const std::string& name,
                                 double offset, double deg) {
  for (const auto& [id, image] : dataset.scene.images) {
    if (image.name != name) continue;
    Prediction r;
    r.image = name;
    r.centre = image.centre() + Eigen::Vector3d(offset, 0, 0);
    const Eigen::Vector4d d = axis_angle_q(deg, Eigen::Vector3d::UnitZ());
    // predicted = label * d: a relative rotation of exactly `deg`.
    const Eigen::Quaterniond label(image.q[0], image.q[1], image.q[2], image.q[3]);
    const Eigen::Quaterniond delta(d[0], d[1], d[2], d[3]);
    const Eigen::Quaterniond p = label * delta;
    r.q = Eigen::Vector4d(p.w(), p.x(), p.y(), p.z());
    r.inference_ms = 2.5;
    return r;
  }
  throw std::invalid_argument("no image " + name);
}

inline EvalInfo make_info(const std::string& method, const std::string& label,
                          const std::string& scene = "fixture", bool converged = true,
                          nlohmann::json settings = nlohmann::json::object()) {
  return {method, label, scene, "test", converged, std::move(settings), "", ""};  // fingerprint and units: write_eval_dir's
}

}  // namespace geomloss::evaluation::testing
