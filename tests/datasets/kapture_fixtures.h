// Kapture folders written from a scene by the tests, following kapture's documented format
// (kapture_format.adoc 1.1, and 1.0's observations and keypoints layout), independently of the
// reader: every pose through 4x4 matrices, every number %.17g.
#pragma once

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/scene.h"
#include "geomloss/testing/files.h"

namespace geomloss::testing {

inline std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// World to camera as a 4x4 matrix.
inline Eigen::Matrix4d world_to_camera(const sfm::Image& image) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::Quaterniond(image.q[0], image.q[1], image.q[2], image.q[3]).normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = image.t;
  return m;
}

// "qw, qx, qy, qz, tx, ty, tz" of a rigid 4x4 matrix.
inline std::string kapture_pose(const Eigen::Matrix4d& m) {
  const Eigen::Quaterniond q(Eigen::Matrix3d(m.topLeftCorner<3, 3>()));
  std::string s = g17(q.w()) + ", " + g17(q.x()) + ", " + g17(q.y()) + ", " + g17(q.z());
  for (int k = 0; k < 3; ++k) s += ", " + g17(m(k, 3));
  return s;
}

struct KaptureFixtureOptions {
  std::string version = "1.1";   // "1.0", "1.1" or "" (no version line)
  // With a rig: every camera sensor is in rig "rig" at this rig-to-sensor transform, and the
  // trajectories pose the rig (world to rig = (rig to sensor)^-1 after world to camera).
  std::optional<Eigen::Matrix4d> rig_to_sensor;
  bool keypoints = true;          // write .kpt files (float32 x, y, scale, orientation)
  bool reconstruction = true;     // points3d.txt and observations.txt
  std::string keypoints_type = "sift";
};

// One kapture at `root` holding the images `keep` accepts (all when empty), named as in the scene,
// photos under sensors/records_data/ as `records_data` says (a symlink to it when given).
inline void write_kapture(const sfm::Scene& scene, const std::filesystem::path& root, const KaptureFixtureOptions& o,
                          const std::function<bool(const sfm::Image&)>& keep = {},
                          const std::filesystem::path& records_data = {}) {
  namespace fs = std::filesystem;
  const std::string header = o.version.empty() ? std::string() : "# kapture format: " + o.version + "\n";
  std::string sensors = header + "# sensor_id, name, sensor_type, [sensor_params]+\n";
  for (const auto& [id, camera] : scene.cameras) {
    sensors += "cam" + std::to_string(id) + ", camera " + std::to_string(id) + ", camera, " + camera.model_info().name +
               ", " + std::to_string(camera.width) + ", " + std::to_string(camera.height);
    for (double p : camera.params) sensors += ", " + g17(p);
    sensors += "\n";
  }
  write_file(root / "sensors" / "sensors.txt", sensors);
  if (o.rig_to_sensor) {
    std::string rigs = header + "# rig_device_id, sensor_device_id, qw, qx, qy, qz, tx, ty, tz\n";
    for (const auto& [id, camera] : scene.cameras) rigs += "rig, cam" + std::to_string(id) + ", " + kapture_pose(*o.rig_to_sensor) + "\n";
    write_file(root / "sensors" / "rigs.txt", rigs);
  }
  std::string trajectories = header + "# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n";
  std::string records = header + "# timestamp, device_id, image_path\n";
  std::vector<const sfm::Image*> kept;
  for (const auto& [id, image] : scene.images) {
    if (keep && !keep(image)) continue;
    kept.push_back(&image);
    const std::string ts = std::to_string(1000 + id);
    const std::string cam = "cam" + std::to_string(image.camera_id);
    if (o.rig_to_sensor) {
      trajectories += ts + ", rig, " + kapture_pose(o.rig_to_sensor->inverse() * world_to_camera(image)) + "\n";
    } else {
      trajectories += ts + ", " + cam + ", " + kapture_pose(world_to_camera(image)) + "\n";
    }
    records += ts + ", " + cam + ", " + image.name + "\n";
  }
  write_file(root / "sensors" / "trajectories.txt", trajectories);
  write_file(root / "sensors" / "records_camera.txt", records);
  if (!records_data.empty()) {
    fs::create_directories(root / "sensors");
    fs::create_directory_symlink(fs::absolute(records_data), root / "sensors" / "records_data");
  }
  if (!o.reconstruction) return;

  // Points in id order; a point's kapture id is its line.
  std::map<sfm::point3D_t, std::size_t> line_of;
  std::string points = header + "# X, Y, Z, R, G, B\n";
  for (const auto& [id, p] : scene.points3D) {
    line_of[id] = line_of.size();
    points += g17(p.xyz.x()) + ", " + g17(p.xyz.y()) + ", " + g17(p.xyz.z()) + ", " + std::to_string(p.rgb[0]) + ", " +
              std::to_string(p.rgb[1]) + ", " + std::to_string(p.rgb[2]) + "\n";
  }
  write_file(root / "reconstruction" / "points3d.txt", points);
  const bool typed = o.version != "1.0";
  const fs::path kp_dir = root / "reconstruction" / "keypoints" / (typed ? o.keypoints_type : std::string());
  if (o.keypoints) write_file(kp_dir / "keypoints.txt", header + "# name, dtype, dsize\nSIFT, float32, 4\n");
  std::map<std::size_t, std::string> obs_of_point;
  for (const sfm::Image* image : kept) {
    std::string kpt;
    for (std::size_t k = 0; k < image->points2D.size(); ++k) {
      const float row[4] = {static_cast<float>(image->points2D[k].xy.x()), static_cast<float>(image->points2D[k].xy.y()), 1.f, 0.f};
      kpt.append(reinterpret_cast<const char*>(row), sizeof row);
      if (image->points2D[k].has_point3D()) {
        obs_of_point[line_of.at(image->points2D[k].point3D_id)] += ", " + image->name + ", " + std::to_string(k);
      }
    }
    if (o.keypoints) write_file(kp_dir / (image->name + ".kpt"), kpt);
  }
  std::string observations =
      header + (typed ? "# point3d_id, keypoints_type, [image_path, feature_id]*\n" : "# point3d_id, [image_path, feature_id]*\n");
  for (const auto& [line, pairs] : obs_of_point) {
    observations += std::to_string(line) + (typed ? ", " + o.keypoints_type : std::string()) + pairs + "\n";
  }
  write_file(root / "reconstruction" / "observations.txt", observations);
}

}  // namespace geomloss::testing
