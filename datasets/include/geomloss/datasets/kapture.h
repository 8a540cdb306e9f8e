// NAVER's kapture format, 1.0 and 1.1 (docs/formats.md, "kapture"): the format the
// visual-localization benchmarks are distributed in. Text files of comma-separated fields (blanks
// around a comma ignored), '#' comment lines and blank lines skipped; the first line of
// sensors/sensors.txt may say "# kapture format: 1.0" or "1.1".
//
//   sensors/sensors.txt          sensor_id, name, sensor_type, [params]+; a camera or depth
//                                sensor's params: model (COLMAP's names), width, height, model params
//   sensors/rigs.txt             rig_id, sensor_id, qw, qx, qy, qz, tx, ty, tz   (rig to sensor)
//   sensors/trajectories.txt     timestamp, device_id, qw, qx, qy, qz, tx, ty, tz (world to device:
//                                a sensor, or a rig: world to sensor = rig to sensor after world to rig)
//   sensors/records_camera.txt   timestamp, sensor_id, image_path (under sensors/records_data/)
//   sensors/records_depth.txt    timestamp, sensor_id, depth_path: float32 little-endian metres,
//                                width x height of the depth sensor, row by row from the top left
//   reconstruction/points3d.txt  X, Y, Z[, R, G, B]; a point's id is its 0-based line among the data
//   reconstruction/observations.txt
//                                1.0: point_id, [image_path, keypoint_id]*
//                                1.1: point_id, keypoints_type, [image_path, keypoint_id]*
//   reconstruction/keypoints/[TYPE/]keypoints.txt  name, dtype, dsize; keypoints of an image in
//                                [TYPE/]IMAGE_PATH.kpt: dsize numbers (dtype) per keypoint, x y first
//
// Import (read_kapture): a folder holding mapping/ and query/ (each a kapture) gives the split,
// mapping train and query test; a folder that is one kapture has no split (the caller splits it).
// Every camera record with a pose becomes an image named by its image_path; its pose is the
// camera's own trajectory at that timestamp, else its rig's composed with rigs.txt. Geometry comes
// from reconstruction/ when it has points3d.txt, else from the depth maps (depth_geometry: a camera
// image's depth map is the depth record of the same timestamp in the same rig, or, for a camera in
// no rig, the only depth record of that timestamp), else there is none.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/depth_options.h"

namespace geomloss::datasets {

// "1.0" or "1.1" from a first line "# kapture format: X"; std::nullopt for a first line that does
// not say; FormatError(path, line 1) for another version.
std::optional<std::string> kapture_version(const std::string& first_line, const std::string& path);

struct KaptureSensor {
  std::string id, name, type;          // type: camera, depth, gnss, lidar, wifi, ...
  std::vector<std::string> params;     // as written, after the type
  std::uint64_t line = 0;
};

// A pose as kapture writes it: q (w, x, y, z, normalised here) and t, from `from` to `to`.
struct KapturePose {
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct KaptureRigSensor {
  std::string rig_id, sensor_id;
  KapturePose rig_to_sensor;
  std::uint64_t line = 0;
};

struct KaptureTrajectory {
  std::uint64_t timestamp = 0;
  std::string device_id;
  KapturePose world_to_device;
  std::uint64_t line = 0;
};

struct KaptureRecord {
  std::uint64_t timestamp = 0;
  std::string sensor_id, path;
  std::uint64_t line = 0;
};

struct KapturePoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::uint8_t rgb[3] = {0, 0, 0};
};

struct KaptureObservation {
  std::uint64_t point = 0;
  std::string keypoints_type;  // empty in 1.0
  std::string image_path;
  std::uint64_t keypoint = 0;
  std::uint64_t line = 0;
};

struct KaptureKeypointsType {
  std::string name, dtype;  // dtype: float16|float32|float64|int8..int64|uint8..uint64 (numpy's names)
  std::uint64_t dsize = 0;  // numbers per keypoint, >= 2
};

// The readers of each file. FormatError naming the file, the line and the field for a wrong
// number of fields, a number that does not parse, a zero or non-finite quaternion, an empty id or
// path, a (timestamp, device) or sensor listed twice. `version` is kapture_version's (nullopt: the
// observations' layout is told by the field count of each line).
std::vector<KaptureSensor> read_kapture_sensors(std::istream& in, const std::string& path);
std::vector<KaptureRigSensor> read_kapture_rigs(std::istream& in, const std::string& path);
std::vector<KaptureTrajectory> read_kapture_trajectories(std::istream& in, const std::string& path);
std::vector<KaptureRecord> read_kapture_records(std::istream& in, const std::string& path);
std::vector<KapturePoint> read_kapture_points3d(std::istream& in, const std::string& path);
std::vector<KaptureObservation> read_kapture_observations(std::istream& in, const std::string& path,
                                                          const std::optional<std::string>& version);
KaptureKeypointsType read_kapture_keypoints_type(std::istream& in, const std::string& path);
// The x, y of every keypoint of a .kpt file's bytes. FormatError(path) when the size is not a
// multiple of the keypoint's size or a coordinate is not finite.
std::vector<Eigen::Vector2d> read_kapture_keypoints(const std::string& bytes, const KaptureKeypointsType& type,
                                                    const std::string& path);
// A .depth file's bytes as width x height metres (row-major). FormatError(path) for another size.
std::vector<float> read_kapture_depth(const std::string& bytes, std::uint64_t width, std::uint64_t height,
                                      const std::string& path);

// The camera records of a kapture folder (DIR/sensors/records_camera.txt), for posing them.
std::vector<KaptureRecord> read_kapture_camera_records(const std::filesystem::path& kapture);

// Geometry from depth maps (records_depth.txt, when reconstruction/ has no points3d.txt) takes
// 7-Scenes' options: every frame_stride-th training image with a depth map, pixel_stride,
// voxel_size, ... (depth_options.h).
struct KaptureOptions : DepthGeometryOptions {
  std::string images_dir;  // metadata.images_dir; empty: records_data (see read_kapture)
};

// The kapture at `folder` (mapping/ + query/, or one kapture), lengths taken as metres. Images whose
// camera has no pose at their timestamp, and camera records of UNKNOWN_CAMERA sensors, are counted
// in metadata.skipped. With mapping/ and query/ the split is theirs; one kapture is split by
// `split_single` (before the depth geometry, which comes from training images only). images_dir:
// options.images_dir, else the records_data folder; when mapping's and query's records_data are
// different folders, "images" with every image in image_links (for the caller to link there).
// FormatError naming the file and line for every inconsistency: a record, rig or trajectory naming
// an unknown sensor, a record of a sensor of another type, an observation of an unknown image or
// point, a keypoint index past its file, a name in both mapping and query.
ImportedScene read_kapture(const std::filesystem::path& folder, const KaptureOptions& options,
                           const std::function<SplitNames(const sfm::Scene&)>& split_single);

// Writes kapture trajectories.txt lines ("timestamp, device_id, qw, qx, qy, qz, tx, ty, tz", world
// to device, %.17g) with the 1.1 header. std::runtime_error when the file cannot be written.
void write_kapture_trajectories(const std::filesystem::path& file, const std::vector<KaptureTrajectory>& trajectories);

}  // namespace geomloss::datasets
