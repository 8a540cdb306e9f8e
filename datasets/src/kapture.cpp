// A kapture folder (or mapping/ + query/) into a scene: cameras from sensors.txt, images from
// records_camera.txt posed through trajectories.txt and rigs.txt, geometry from reconstruction/ or
// the depth maps (kapture.h).
#include "geomloss/datasets/kapture.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "depth_geometry.h"
#include "folder_metadata.h"
#include "geomloss/datasets/image_files.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/text_io.h"
#include "geomloss/util/text_files.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using sfm::FormatError;

template <typename Reader>
auto read_file(const fs::path& file, Reader reader) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FormatError(file.string(), "cannot open the file");
  return reader(in, file.string());
}

// One kapture's sensors/ files, read and cross-checked.
struct KaptureFiles {
  fs::path root;
  std::optional<std::string> version;
  std::vector<KaptureSensor> sensors;
  std::vector<KaptureRigSensor> rigs;
  std::vector<KaptureTrajectory> trajectories;
  std::vector<KaptureRecord> cameras, depths;

  fs::path sensors_file(const char* name) const { return root / "sensors" / name; }
  fs::path records_data() const { return root / "sensors" / "records_data"; }
  const KaptureSensor* sensor(const std::string& id) const {
    for (const KaptureSensor& s : sensors) {
      if (s.id == id) return &s;
    }
    return nullptr;
  }
};

bool is_kapture(const fs::path& dir) { return fs::is_regular_file(dir / "sensors" / "sensors.txt"); }

std::string first_line(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  return line;
}

// Records of sensors that sensors.txt lists with one of `types`.
void check_record_sensors(const KaptureFiles& k, const std::vector<KaptureRecord>& records, const char* file,
                          const std::set<std::string>& types, const char* expected) {
  for (const KaptureRecord& r : records) {
    const KaptureSensor* s = k.sensor(r.sensor_id);
    if (s == nullptr || types.count(s->type) == 0) {
      throw FormatError(k.sensors_file(file).string(), FormatError::Where::kLine, r.line,
                        "sensor " + sfm::quote_field(r.sensor_id) +
                            (s == nullptr ? std::string(" is not in sensors.txt")
                                          : " is a " + s->type + " sensor, expected " + expected));
    }
  }
}

KaptureFiles read_kapture_files(const fs::path& root) {
  KaptureFiles k;
  k.root = root;
  const fs::path sensors = k.sensors_file("sensors.txt");
  if (!fs::is_regular_file(sensors)) {
    throw FormatError(root.string(), "not a kapture: no sensors/sensors.txt (a kapture folder holds sensors/sensors.txt, "
                                     "or mapping/ and query/ kaptures)");
  }
  k.version = kapture_version(first_line(sensors), sensors.string());
  k.sensors = read_file(sensors, read_kapture_sensors);
  std::set<std::string> rig_ids;
  if (fs::exists(k.sensors_file("rigs.txt"))) {
    k.rigs = read_file(k.sensors_file("rigs.txt"), read_kapture_rigs);
    for (const KaptureRigSensor& r : k.rigs) {
      const std::string at = k.sensors_file("rigs.txt").string();
      if (k.sensor(r.rig_id) != nullptr) {
        throw FormatError(at, FormatError::Where::kLine, r.line, "rig id " + r.rig_id + " is also a sensor id");
      }
      if (k.sensor(r.sensor_id) == nullptr) {
        throw FormatError(at, FormatError::Where::kLine, r.line, "sensor " + r.sensor_id + " is not in sensors.txt");
      }
      rig_ids.insert(r.rig_id);
    }
  }
  if (fs::exists(k.sensors_file("trajectories.txt"))) {
    k.trajectories = read_file(k.sensors_file("trajectories.txt"), read_kapture_trajectories);
    for (const KaptureTrajectory& t : k.trajectories) {
      if (k.sensor(t.device_id) == nullptr && rig_ids.count(t.device_id) == 0) {
        throw FormatError(k.sensors_file("trajectories.txt").string(), FormatError::Where::kLine, t.line,
                          "device " + sfm::quote_field(t.device_id) + " is neither a sensor of sensors.txt nor a rig of rigs.txt");
      }
    }
  }
  if (!fs::exists(k.sensors_file("records_camera.txt"))) {
    throw FormatError(k.sensors_file("records_camera.txt").string(), "missing: a kapture to import needs camera records");
  }
  k.cameras = read_file(k.sensors_file("records_camera.txt"), read_kapture_records);
  check_record_sensors(k, k.cameras, "records_camera.txt", {"camera"}, "a camera");
  if (fs::exists(k.sensors_file("records_depth.txt"))) {
    k.depths = read_file(k.sensors_file("records_depth.txt"), read_kapture_records);
    check_record_sensors(k, k.depths, "records_depth.txt", {"depth", "camera"}, "a depth sensor");
  }
  return k;
}

// The camera of a camera or depth sensor's params (model, width, height, model params), or
// std::nullopt for UNKNOWN_CAMERA.
std::optional<sfm::Camera> sensor_camera(const KaptureFiles& k, const KaptureSensor& s) {
  const std::string at = k.sensors_file("sensors.txt").string();
  const auto fail = [&](const std::string& what) -> void {
    throw FormatError(at, FormatError::Where::kLine, s.line, "sensor " + s.id + ": " + what);
  };
  if (s.params.empty()) fail("a " + s.type + " sensor needs a model, its width and height and the model's parameters");
  if (s.params[0] == "UNKNOWN_CAMERA") return std::nullopt;
  const sfm::CameraModel* model = sfm::find_camera_model(s.params[0]);
  if (model == nullptr) fail("camera model " + sfm::quote_field(s.params[0]) + " is not one of COLMAP's");
  const std::size_t expected = 2 + static_cast<std::size_t>(model->num_params);
  if (s.params.size() - 1 != expected) {
    fail(fmt::format("{} takes width, height, {} ({} numbers), got {}", model->name, model->params_info, expected,
                     s.params.size() - 1));
  }
  std::vector<double> values;
  for (std::size_t i = 1; i < s.params.size(); ++i) {
    double v = 0;
    if (!sfm::parse_finite_double(s.params[i], &v)) fail("parameter " + sfm::quote_field(s.params[i]) + ": expected a finite number");
    values.push_back(v);
  }
  for (int side = 0; side < 2; ++side) {
    if (!(values[side] >= 1 && values[side] <= 1048576) || values[side] != std::floor(values[side])) {
      fail(fmt::format("{} {:g}: expected a whole number of pixels, 1 to 1048576", side == 0 ? "width" : "height", values[side]));
    }
  }
  sfm::Camera camera;
  camera.model = model->id;
  camera.width = static_cast<std::uint64_t>(values[0]);
  camera.height = static_cast<std::uint64_t>(values[1]);
  camera.params.assign(values.begin() + 2, values.end());
  return camera;
}

// World-to-sensor poses of one kapture at any timestamp: the sensor's own trajectory, else its
// rig's (the one rig holding it that has a pose then), composed with rig to sensor.
class PoseLookup {
 public:
  explicit PoseLookup(const KaptureFiles& k) : k_(&k) {
    for (const KaptureTrajectory& t : k.trajectories) poses_[{t.timestamp, t.device_id}] = &t;
  }

  std::optional<KapturePose> world_to_sensor(std::uint64_t timestamp, const std::string& sensor) const {
    if (const auto it = poses_.find({timestamp, sensor}); it != poses_.end()) return it->second->world_to_device;
    std::optional<KapturePose> found;
    std::string found_rig;
    for (const KaptureRigSensor& r : k_->rigs) {
      if (r.sensor_id != sensor) continue;
      const auto it = poses_.find({timestamp, r.rig_id});
      if (it == poses_.end()) continue;
      if (found) {
        throw FormatError(k_->sensors_file("trajectories.txt").string(), FormatError::Where::kLine, it->second->line,
                          fmt::format("sensor {} at timestamp {} is in rigs {} and {}, both posed: its pose is ambiguous",
                                      sensor, timestamp, found_rig, r.rig_id));
      }
      found = compose(r.rig_to_sensor, it->second->world_to_device);
      found_rig = r.rig_id;
    }
    return found;
  }

  // The rigs a sensor belongs to.
  std::set<std::string> rigs_of(const std::string& sensor) const {
    std::set<std::string> rigs;
    for (const KaptureRigSensor& r : k_->rigs) {
      if (r.sensor_id == sensor) rigs.insert(r.rig_id);
    }
    return rigs;
  }

  // b after a: x -> R_b (R_a x + t_a) + t_b.
  static KapturePose compose(const KapturePose& b, const KapturePose& a) {
    const Eigen::Quaterniond qa(a.q[0], a.q[1], a.q[2], a.q[3]), qb(b.q[0], b.q[1], b.q[2], b.q[3]);
    const Eigen::Quaterniond q = (qb * qa).normalized();
    KapturePose out;
    out.q = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    out.t = qb * a.t + b.t;
    return out;
  }

 private:
  const KaptureFiles* k_;
  std::map<std::pair<std::uint64_t, std::string>, const KaptureTrajectory*> poses_;
};

// An image of the import: which kapture (0 mapping or the only one, 1 query) and record.
struct ImportedImage {
  int part = 0;
  const KaptureRecord* record = nullptr;
  sfm::image_t id = sfm::kInvalidImageId;
};

struct SceneBuild {
  std::vector<const KaptureFiles*> parts;
  std::vector<ImportedImage> images;      // in id order
  std::map<std::string, std::size_t> by_name;
  std::vector<std::set<std::string>> unposed;  // per part: camera records without a pose (skipped)
};

// Cameras and posed images of every part into the scene; records without a pose or of an
// UNKNOWN_CAMERA sensor counted as skipped.
SceneBuild add_cameras_and_images(const std::vector<const KaptureFiles*>& parts, ImportedScene* out) {
  SceneBuild build;
  build.parts = parts;
  build.unposed.resize(parts.size());
  sfm::Scene& scene = out->scene;
  std::map<std::string, std::size_t> part_of_name;  // every record, posed or not
  // One camera per sensor: mapping's and query's sensor of one id and the same intrinsics are one.
  std::map<std::string, std::vector<sfm::camera_t>> by_sensor_id;
  const auto camera_of = [&](const KaptureFiles& k, const std::string& sensor_id) -> std::optional<sfm::camera_t> {
    std::optional<sfm::Camera> camera = sensor_camera(k, *k.sensor(sensor_id));
    if (!camera) return std::nullopt;
    for (sfm::camera_t id : by_sensor_id[sensor_id]) {
      const sfm::Camera& c = scene.cameras.at(id);
      if (c.model == camera->model && c.width == camera->width && c.height == camera->height && c.params == camera->params) {
        return id;
      }
    }
    camera->id = static_cast<sfm::camera_t>(scene.cameras.size() + 1);
    by_sensor_id[sensor_id].push_back(camera->id);
    scene.cameras[camera->id] = *camera;
    return camera->id;
  };
  for (std::size_t part = 0; part < parts.size(); ++part) {
    const KaptureFiles& k = *parts[part];
    const PoseLookup poses(k);
    std::map<std::string, std::optional<sfm::camera_t>> cameras;
    for (const KaptureRecord& r : k.cameras) {
      if (const auto [at, fresh] = part_of_name.emplace(r.path, part); !fresh && at->second != part) {
        throw FormatError(k.sensors_file("records_camera.txt").string(), FormatError::Where::kLine, r.line,
                          r.path + " is also an image of " + parts[at->second]->root.string() + ": names must be unique");
      }
      auto [it, added] = cameras.try_emplace(r.sensor_id);
      if (added) it->second = camera_of(k, r.sensor_id);
      if (!it->second) {
        ++out->metadata.skipped["image of an UNKNOWN_CAMERA sensor (no intrinsics)"];
        build.unposed[part].insert(r.path);
        continue;
      }
      const std::optional<KapturePose> pose = poses.world_to_sensor(r.timestamp, r.sensor_id);
      if (!pose) {
        ++out->metadata.skipped["image without a pose (no trajectory of its camera or rig at its timestamp)"];
        out->details.push_back(fmt::format("{}: line {}: {}: no pose at timestamp {}: skipped",
                                           k.sensors_file("records_camera.txt").string(), r.line, r.path, r.timestamp));
        build.unposed[part].insert(r.path);
        continue;
      }
      sfm::Image image;
      image.id = static_cast<sfm::image_t>(build.images.size() + 1);
      image.name = r.path;
      image.camera_id = *it->second;
      const double sign = pose->q[0] < 0 ? -1.0 : 1.0;  // labels on the w >= 0 hemisphere
      image.q = {sign * pose->q[0], sign * pose->q[1], sign * pose->q[2], sign * pose->q[3]};
      image.t = pose->t;
      build.by_name[r.path] = build.images.size();
      build.images.push_back({static_cast<int>(part), &r, image.id});
      scene.images[image.id] = std::move(image);
    }
  }
  return build;
}

// Keypoint pixels of one kapture's images, read on demand; std::nullopt where there are none.
class Keypoints {
 public:
  explicit Keypoints(const KaptureFiles& k) : k_(&k) {}

  // The keypoints directory of a type ("" in 1.0: reconstruction/keypoints itself).
  std::optional<Eigen::Vector2d> at(const std::string& type, const std::string& image, std::uint64_t keypoint,
                                    const std::string& at_file, std::uint64_t at_line) {
    const fs::path dir = k_->root / "reconstruction" / "keypoints" / type;
    auto [t, added] = types_.try_emplace(type);
    if (added && fs::is_regular_file(dir / "keypoints.txt")) t->second = read_file(dir / "keypoints.txt", read_kapture_keypoints_type);
    if (!t->second) return std::nullopt;
    const fs::path file = dir / (image + ".kpt");
    auto [kp, read] = keypoints_.try_emplace(file.string());
    if (read && fs::is_regular_file(file)) kp->second = read_kapture_keypoints(util::read_text(file), *t->second, file.string());
    if (!kp->second) return std::nullopt;
    if (keypoint >= kp->second->size()) {
      throw FormatError(at_file, FormatError::Where::kLine, at_line,
                        fmt::format("keypoint {} of {}: {} has {} keypoints", keypoint, image, file.string(), kp->second->size()));
    }
    return (*kp->second)[keypoint];
  }

 private:
  const KaptureFiles* k_;
  std::map<std::string, std::optional<KaptureKeypointsType>> types_;
  std::map<std::string, std::optional<std::vector<Eigen::Vector2d>>> keypoints_;
};

// reconstruction/points3d.txt and observations.txt of a kapture into the scene: points with ids
// 1.. in line order, observations at their keypoints (or, without keypoint files, at the point's
// projection); points no imported image observes are left out (counted).
void add_reconstruction(const KaptureFiles& k, const SceneBuild& build, ImportedScene* out) {
  const fs::path rec = k.root / "reconstruction";
  const std::vector<KapturePoint> points = read_file(rec / "points3d.txt", read_kapture_points3d);
  std::vector<KaptureObservation> observations;
  if (fs::exists(rec / "observations.txt")) {
    observations = read_file(rec / "observations.txt", [&](std::istream& in, const std::string& path) {
      return read_kapture_observations(in, path, k.version);
    });
  }
  sfm::Scene& scene = out->scene;
  DatasetMetadata& meta = out->metadata;
  std::map<sfm::point3D_t, sfm::Point3D> added;
  std::map<std::pair<std::uint64_t, sfm::image_t>, std::string> seen;
  Keypoints keypoints(k);
  std::uint64_t projected = 0;
  const std::string obs_file = (rec / "observations.txt").string();
  for (const KaptureObservation& o : observations) {
    if (o.point >= points.size()) {
      throw FormatError(obs_file, FormatError::Where::kLine, o.line,
                        fmt::format("point {}: points3d.txt has {} points", o.point, points.size()));
    }
    // The reconstruction is the first kapture's (mapping/'s): it observes that kapture's images.
    const auto image_it = build.by_name.find(o.image_path);
    if (image_it == build.by_name.end() || build.images[image_it->second].part != 0) {
      if (build.unposed[0].count(o.image_path) == 0) {
        throw FormatError(obs_file, FormatError::Where::kLine, o.line,
                          o.image_path + " is not an image of " + k.sensors_file("records_camera.txt").string());
      }
      ++meta.skipped["observation in an image without a pose"];
      continue;
    }
    sfm::Image& image = scene.images.at(build.images[image_it->second].id);
    // A point seen by an image through two keypoint types: the first type's observations only.
    const auto [type_it, first] = seen.try_emplace({o.point, image.id}, o.keypoints_type);
    if (!first && type_it->second != o.keypoints_type) {
      ++meta.skipped["observation of a point in an image through a second keypoints type"];
      continue;
    }
    const Eigen::Vector3d& xyz = points[o.point].xyz;
    std::optional<Eigen::Vector2d> xy = keypoints.at(o.keypoints_type, o.image_path, o.keypoint, obs_file, o.line);
    if (!xy) {
      const sfm::Camera& camera = scene.cameras.at(image.camera_id);
      if (!camera.model_info().can_project) {
        throw FormatError(obs_file, FormatError::Where::kLine, o.line,
                          fmt::format("{} has no keypoint file, and its {} camera cannot place the observation by "
                                      "projection (keypoints are needed for it)",
                                      o.image_path, camera.model_info().name));
      }
      xy = camera.camera_to_pixel(image.world_to_camera(xyz));
      if (!xy) {
        ++meta.skipped["observation behind its camera (no keypoint file to place it)"];
        continue;
      }
      ++projected;
    }
    const auto id = static_cast<sfm::point3D_t>(o.point + 1);
    sfm::Point3D& p = added[id];
    p.id = id;
    p.xyz = xyz;
    for (int c = 0; c < 3; ++c) p.rgb[static_cast<std::size_t>(c)] = points[o.point].rgb[c];
    p.track.push_back({image.id, static_cast<sfm::point2D_t>(image.points2D.size())});
    sfm::Point2D p2;
    p2.xy = *xy;
    p2.point3D_id = id;
    image.points2D.push_back(p2);
  }
  if (points.size() > added.size()) meta.skipped["3-D point observed by no imported image"] = points.size() - added.size();
  for (auto& [id, p] : added) scene.points3D[id] = std::move(p);
  meta.notes["geometry"] = fmt::format("{} points of {} observed by the imported images, from {}", scene.points3D.size(),
                                       points.size(), (rec / "points3d.txt").string());
  if (projected != 0) {
    meta.notes["observations"] =
        fmt::format("{} observations placed at the point's projection: no keypoint file for them", projected);
  }
}

// Depth maps of every part and which one each image sees with (kapture.h's rule).
struct DepthMaps {
  std::vector<detail::DepthMap> maps;
  std::vector<detail::DepthObserver> observers;  // every image, id order
  std::uint64_t unposed = 0;
};

// The pinhole of a camera or depth sensor whose projection the depth geometry uses; FormatError at
// the sensor's line of sensors.txt for a model without one or a focal that is not positive.
sfm::PinholeIntrinsics usable_pinhole(const KaptureFiles& k, const std::string& sensor_id, const sfm::Camera& camera) {
  const KaptureSensor& s = *k.sensor(sensor_id);
  const auto fail = [&](const std::string& what) {
    throw FormatError(k.sensors_file("sensors.txt").string(), FormatError::Where::kLine, s.line,
                      "sensor " + s.id + ": " + what + " (depth maps need a pinhole to back-project and project)");
  };
  if (!camera.model_info().can_project) fail(std::string("camera model ") + camera.model_info().name + " cannot project here");
  const sfm::PinholeIntrinsics pin = sfm::pinhole_intrinsics(camera);
  if (!(pin.fx > 0) || !(pin.fy > 0)) fail("focal lengths must be positive");
  return pin;
}

DepthMaps depth_maps(const SceneBuild& build, const sfm::Scene& scene, const KaptureOptions& options) {
  DepthMaps d;
  std::vector<PoseLookup> poses;
  for (const KaptureFiles* k : build.parts) poses.emplace_back(*k);
  // Per part: (timestamp, sensor) -> map index.
  std::vector<std::map<std::pair<std::uint64_t, std::string>, std::size_t>> by_record(build.parts.size());
  for (std::size_t part = 0; part < build.parts.size(); ++part) {
    const KaptureFiles& k = *build.parts[part];
    for (const KaptureRecord& r : k.depths) {
      const std::optional<KapturePose> pose = poses[part].world_to_sensor(r.timestamp, r.sensor_id);
      const std::optional<sfm::Camera> camera = sensor_camera(k, *k.sensor(r.sensor_id));
      if (!pose || !camera) {
        ++d.unposed;
        continue;
      }
      const sfm::PinholeIntrinsics pin = usable_pinhole(k, r.sensor_id, *camera);
      detail::DepthMap map;
      const Eigen::Quaterniond q(pose->q[0], pose->q[1], pose->q[2], pose->q[3]);
      map.rotation = q.toRotationMatrix();
      map.t = pose->t;
      map.fx = pin.fx;
      map.fy = pin.fy;
      map.cx = pin.cx;
      map.cy = pin.cy;
      map.width = static_cast<int>(camera->width);
      map.height = static_cast<int>(camera->height);
      const fs::path file = k.records_data() / r.path;
      const std::string at = k.sensors_file("records_depth.txt").string();
      const std::uint64_t line = r.line, w = camera->width, h = camera->height;
      map.read = [file, at, line, w, h] {
        if (!fs::is_regular_file(file)) {
          throw FormatError(at, FormatError::Where::kLine, line, "depth map " + file.string() + " does not exist");
        }
        const std::vector<float> depth = read_kapture_depth(util::read_text(file), w, h, file.string());
        cv::Mat metres(static_cast<int>(h), static_cast<int>(w), CV_64FC1);
        for (std::size_t i = 0; i < depth.size(); ++i) metres.ptr<double>()[i] = depth[i];
        return metres;
      };
      by_record[part][{r.timestamp, r.sensor_id}] = d.maps.size();
      d.maps.push_back(std::move(map));
    }
  }
  for (const ImportedImage& im : build.images) {
    const auto part = static_cast<std::size_t>(im.part);
    const KaptureFiles& k = *build.parts[part];
    const std::set<std::string> rigs = poses[part].rigs_of(im.record->sensor_id);
    std::vector<std::size_t> candidates;
    const auto& records = by_record[part];
    for (auto it = records.lower_bound({im.record->timestamp, std::string()});
         it != records.end() && it->first.first == im.record->timestamp; ++it) {
      const std::set<std::string> depth_rigs = poses[part].rigs_of(it->first.second);
      const bool shares_rig = std::any_of(rigs.begin(), rigs.end(), [&](const std::string& r) { return depth_rigs.count(r) != 0; });
      if (shares_rig || rigs.empty()) candidates.push_back(it->second);
    }
    detail::DepthObserver o;
    o.image_id = im.id;
    if (candidates.size() == 1 || (!rigs.empty() && !candidates.empty())) o.depth_map = candidates.front();
    const sfm::Camera& camera = scene.cameras.at(scene.images.at(im.id).camera_id);
    if (o.depth_map) (void)usable_pinhole(k, im.record->sensor_id, camera);
    if (o.depth_map && options.colour && !d.maps[*o.depth_map].read_colour) {
      const fs::path photo = k.records_data() / im.record->path;
      const ImageSize size{camera.width, camera.height};
      d.maps[*o.depth_map].read_colour = [photo, size] {
        return fs::exists(photo) ? decode_image(photo, ImageColour::kBgr, size) : cv::Mat();
      };
    }
    d.observers.push_back(o);
  }
  return d;
}

// Points and visibility from the depth maps of every frame_stride-th training image.
void add_depth_geometry(const SceneBuild& build, const std::set<std::string>& train, const KaptureOptions& options,
                        ImportedScene* out) {
  const DepthMaps d = depth_maps(build, out->scene, options);
  // A depth map two cameras of one rig see with enters the geometry once.
  std::vector<std::size_t> geometry;
  std::set<std::size_t> in_geometry;
  std::size_t train_index = 0;
  for (std::size_t i = 0; i < build.images.size(); ++i) {
    if (train.count(build.images[i].record->path) == 0 || !d.observers[i].depth_map) continue;
    if (train_index++ % options.frame_stride == 0 && in_geometry.insert(*d.observers[i].depth_map).second) {
      geometry.push_back(*d.observers[i].depth_map);
    }
  }
  const detail::DepthGeometryCounts counts = detail::add_depth_geometry(d.maps, geometry, d.observers, options, &out->scene);
  DatasetMetadata& meta = out->metadata;
  if (counts.unobserved != 0) meta.skipped["voxel point observed by no image"] = counts.unobserved;
  if (counts.sparse_cells != 0) meta.skipped["voxel with fewer samples than min_voxel_samples"] = counts.sparse_cells;
  if (d.unposed != 0) meta.skipped["depth map without a pose or intrinsics"] = d.unposed;
  const std::size_t without = static_cast<std::size_t>(
      std::count_if(d.observers.begin(), d.observers.end(), [](const auto& o) { return !o.depth_map; }));
  meta.notes["geometry"] = fmt::format(
      "depth maps of every {}th training image ({} maps), pixel stride {}, voxel {:g} m, min {} samples; visible: "
      "inside the image with |z - depth| <= {:g} m, at most {} observations per image (hash rank, seed {}), {} images "
      "capped, {} images without a depth map (no observations)",
      options.frame_stride, geometry.size(), options.pixel_stride, options.voxel_size, options.min_voxel_samples,
      options.depth_tolerance,
      options.max_observations_per_image == 0 ? std::string("all") : std::to_string(options.max_observations_per_image),
      options.seed, counts.capped_images, without);
}

}  // namespace

std::vector<KaptureRecord> read_kapture_camera_records(const fs::path& kapture) {
  return read_kapture_files(kapture).cameras;
}

ImportedScene read_kapture(const fs::path& folder, const KaptureOptions& options,
                           const std::function<SplitNames(const sfm::Scene&)>& split_single) {
  if (options.frame_stride == 0 || options.pixel_stride == 0 || !(options.voxel_size > 0) ||
      !(options.depth_tolerance >= 0)) {
    throw std::invalid_argument("kapture: frame and pixel strides must be positive, the voxel size positive and the "
                                "depth tolerance not negative");
  }
  const bool two = is_kapture(folder / "mapping") && is_kapture(folder / "query");
  if (!two && !is_kapture(folder) && (is_kapture(folder / "mapping") || is_kapture(folder / "query"))) {
    throw FormatError(folder.string(), std::string("has a ") + (is_kapture(folder / "mapping") ? "mapping" : "query") +
                                           " kapture but no " + (is_kapture(folder / "mapping") ? "query" : "mapping") +
                                           ": a split needs both (or give the one kapture's folder with --test-list)");
  }
  std::vector<KaptureFiles> files;
  if (two) {
    files.push_back(read_kapture_files(folder / "mapping"));
    files.push_back(read_kapture_files(folder / "query"));
  } else {
    files.push_back(read_kapture_files(folder));
  }
  std::vector<const KaptureFiles*> parts;
  for (const KaptureFiles& k : files) parts.push_back(&k);

  ImportedScene out;
  out.metadata = detail::metric_folder_metadata(SourceFormat::kKapture, folder, options.images_dir);
  const SceneBuild build = add_cameras_and_images(parts, &out);
  if (two) {
    for (const ImportedImage& im : build.images) (im.part == 0 ? out.split.train : out.split.test).push_back(im.record->path);
    out.metadata.notes["split"] = "mapping/ train, query/ test";
  } else {
    out.split = split_single(out.scene);
  }

  // Where the photos are: one records_data, or links to both.
  if (options.images_dir.empty()) {
    const fs::path mapping_data = fs::absolute(files[0].records_data()).lexically_normal();
    out.metadata.images_dir = mapping_data.string();
    std::error_code ec;
    if (two && !fs::equivalent(mapping_data, files[1].records_data(), ec)) {
      out.metadata.images_dir = "images";
      for (const ImportedImage& im : build.images) {
        out.image_links.emplace_back(im.record->path,
                                        fs::absolute(parts[static_cast<std::size_t>(im.part)]->records_data() / im.record->path)
                                            .lexically_normal());
      }
      out.metadata.notes["images_dir"] = "images/ links to the photos of mapping/ and query/ (two records_data folders)";
    }
  }

  const KaptureFiles& geometry_source = files[0];
  if (fs::is_regular_file(geometry_source.root / "reconstruction" / "points3d.txt")) {
    add_reconstruction(geometry_source, build, &out);
  } else if (std::any_of(files.begin(), files.end(), [](const KaptureFiles& k) { return !k.depths.empty(); })) {
    add_depth_geometry(build, std::set<std::string>(out.split.train.begin(), out.split.train.end()), options, &out);
  } else {
    out.metadata.notes["geometry"] = "none: no reconstruction/points3d.txt and no depth records (the reprojection loss "
                                     "and visibility need 3-D points)";
  }
  out.metadata.notes["labels"] = "trajectories.txt world to camera (through rigs.txt where the camera is in a rig), q "
                                 "with w >= 0; lengths taken as metres";
  out.metadata.notes["kapture_format"] = files[0].version.value_or("not stated (1.0/1.1 told by the observation lines)");
  sfm::check_consistency(out.scene);
  return out;
}

}  // namespace geomloss::datasets
