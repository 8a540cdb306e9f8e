// The scene model every reader fills and every writer reads: cameras (intrinsics), images
// (poses and 2-D observations) and 3-D points with their tracks, keyed by id in std::map so
// that writers iterate in id order and their output is byte-stable.
//
// Conventions (docs/formats.md):
//   - Image::q is the Hamilton quaternion (w, x, y, z) rotating world into camera
//     coordinates and Image::t the translation, so a world point g is at camera
//     coordinates R(q) g + t, and the camera centre is c = -R(q)^T t (t = -R(q) c).
//     This is COLMAP's layout; readers of other formats convert into it.
//   - q is kept as read: neither normalised nor moved to w >= 0 (R(q) divides by |q|^2).
//   - The camera looks down +z, x right, y down; pixels as COLMAP (the centre of the
//     top-left pixel is (0.5, 0.5)).
//   - An observation with no 3-D point has point3D_id == kInvalidPoint3DId (uint64 max,
//     which COLMAP's text files write as -1).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/quaternion.h"
#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/errors.h"

namespace geomloss::sfm {

using camera_t = std::uint32_t;
using image_t = std::uint32_t;
using point2D_t = std::uint32_t;
using point3D_t = std::uint64_t;

inline constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();
// COLMAP reserves the maximum value of each id type as "invalid"; readers reject it as
// the id of a record.
inline constexpr camera_t kInvalidCameraId = std::numeric_limits<camera_t>::max();
inline constexpr image_t kInvalidImageId = std::numeric_limits<image_t>::max();

struct Camera {
  camera_t id = kInvalidCameraId;
  CameraModelId model = CameraModelId::kSimplePinhole;
  std::uint64_t width = 0;
  std::uint64_t height = 0;
  std::vector<double> params;  // layout: camera_model(model).params_info

  const CameraModel& model_info() const { return camera_model(model); }
  // Pixel of a camera-frame point; std::nullopt when it is not in front (Z <= 0). Throws
  // std::invalid_argument for a model without projection.
  std::optional<Eigen::Vector2d> camera_to_pixel(const Eigen::Vector3d& p_cam) const;
};

struct Point2D {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixels
  point3D_t point3D_id = kInvalidPoint3DId;

  bool has_point3D() const { return point3D_id != kInvalidPoint3DId; }
};

// geomloss::is_usable_quaternion (quaternion.h) of a stored q: readers reject others.
inline bool is_usable_quaternion(const std::array<double, 4>& q) { return geomloss::is_usable_quaternion(q.data()); }

struct Image {
  image_t id = kInvalidImageId;
  std::string name;
  camera_t camera_id = kInvalidCameraId;
  std::array<double, 4> q = {1, 0, 0, 0};         // world-to-camera (w, x, y, z)
  Eigen::Vector3d t = Eigen::Vector3d::Zero();    // world-to-camera translation, -R c
  std::vector<Point2D> points2D;

  // R(q / |q|), world to camera. Throws std::invalid_argument for a zero quaternion.
  Eigen::Matrix3d rotation() const;
  // The camera centre in world coordinates, c = -R^T t.
  Eigen::Vector3d centre() const;
  // Sets t = -R(q) c for the current q.
  void set_centre(const Eigen::Vector3d& c);
  // R g + t.
  Eigen::Vector3d world_to_camera(const Eigen::Vector3d& g) const;
  // The number of observations with a 3-D point.
  std::size_t num_points3D() const;
};

struct TrackElement {
  image_t image_id = kInvalidImageId;
  point2D_t point2D_idx = 0;  // index into Image::points2D

  friend bool operator==(const TrackElement& a, const TrackElement& b) {
    return a.image_id == b.image_id && a.point2D_idx == b.point2D_idx;
  }
};

struct Point3D {
  point3D_t id = kInvalidPoint3DId;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb = {0, 0, 0};
  double error = -1;  // mean reprojection error in pixels; COLMAP writes -1 when unknown
  std::vector<TrackElement> track;
};

// Where the records of one file came from: the file's path, whether it was binary, and
// each record's id and place in the order read. Writers use the order for
// IdOrder::kAsRead / kColmap; check_consistency() uses the places in its messages.
struct RecordSource {
  std::uint64_t id = 0;
  std::uint64_t position = 0;          // 1-based line (text) or byte offset (binary)
  std::uint64_t elements_position = 0; // the line / byte offset of the record's first
                                       // sub-element (observation, track element)
};

struct FileSource {
  std::string path;
  bool binary = false;
  std::uint64_t element_stride = 0;  // bytes between sub-elements (binary); 0 for text
  std::vector<RecordSource> records;

  bool empty() const { return path.empty() && records.empty(); }
  const RecordSource* find(std::uint64_t id) const;  // linear: for messages only
  FormatError::Where where() const {
    return binary ? FormatError::Where::kByteOffset : FormatError::Where::kLine;
  }
};

struct SceneSource {
  FileSource cameras, images, points3D;
};

struct Scene {
  std::map<camera_t, Camera> cameras;
  std::map<image_t, Image> images;
  std::map<point3D_t, Point3D> points3D;
  SceneSource source;  // filled by readers; empty for scenes built in memory

  // Observations with a 3-D point, summed over all images (COLMAP's
  // ComputeNumObservations, which its text headers use).
  std::size_t num_observations() const;
};

// The pixel of world point g in `image` seen by `camera`; std::nullopt when g is not in
// front of the camera. Throws std::invalid_argument when camera.id != image.camera_id or
// the model cannot project.
std::optional<Eigen::Vector2d> project(const Camera& camera, const Image& image,
                                       const Eigen::Vector3d& g);

// Cross-file checks, after all three parts are read: every image's camera exists; every
// track element names an existing image and an in-range observation that refers back to
// the point; no track lists one observation twice; every observation with a 3-D point
// names an existing point whose track lists it. Throws FormatError naming the file and
// the line / byte offset of the offending record (from scene.source) when known.
void check_consistency(const Scene& scene);

}  // namespace geomloss::sfm
