// COLMAP 3.8 binary files (little-endian):
//   cameras.bin  : u64 n; n x { u32 camera_id, i32 model_id, u64 width, u64 height,
//                               f64 params[num_params(model_id)] }
//   images.bin   : u64 n; n x { u32 image_id, f64 qw qx qy qz, f64 tx ty tz, u32 camera_id,
//                               name bytes + '\0', u64 m, m x { f64 x, f64 y, u64 point3D_id } }
//   points3D.bin : u64 n; n x { u64 point3D_id, f64 x y z, u8 r g b, f64 error, u64 m,
//                               m x { u32 image_id, u32 point2D_idx } }
#include <istream>
#include <ostream>

#include "colmap_internal.h"
#include "geomloss/sfm/binary_io.h"

namespace geomloss::sfm {
namespace {

// The smallest record of each file, for checking counts against the bytes left.
constexpr std::uint64_t kMinCameraBytes = 4 + 4 + 8 + 8 + 8 * 3;             // SIMPLE_PINHOLE
constexpr std::uint64_t kMinImageBytes = 4 + 8 * 4 + 8 * 3 + 4 + 1 + 8;       // empty name
constexpr std::uint64_t kPoint2DBytes = 8 + 8 + 8;
constexpr std::uint64_t kMinPoint3DBytes = 8 + 8 * 3 + 3 + 8 + 8;
constexpr std::uint64_t kTrackElementBytes = 4 + 4;

template <typename Map>
void check_duplicate(const Map& records, std::uint64_t id, const FileSource& source,
                     const BinaryReader& r, std::uint64_t at, const char* what) {
  if (records.count(static_cast<typename Map::key_type>(id)) != 0) {
    const RecordSource* first = source.find(id);
    r.fail(at, std::string("duplicate ") + what + " id " + std::to_string(id) +
                   (first ? " (first at byte offset " + std::to_string(first->position) + ")"
                          : ""));
  }
}

FileSource binary_source(const std::string& path, std::uint64_t stride) {
  FileSource s;
  s.path = path;
  s.binary = true;
  s.element_stride = stride;
  return s;
}

}  // namespace

void read_colmap_cameras_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  std::map<camera_t, Camera> cameras;
  FileSource source = binary_source(path, 0);
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of cameras (u64)");
  r.check_count(n, kMinCameraBytes, "cameras", count_at);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    Camera cam;
    cam.id = r.read<std::uint32_t>("a camera id (u32)");
    if (cam.id == kInvalidCameraId) r.fail(at, "camera id 4294967295 is reserved (invalid id)");
    check_duplicate(cameras, cam.id, source, r, at, "camera");
    const std::uint64_t model_at = r.offset();
    const std::int32_t model_id = r.read<std::int32_t>("a camera model id (i32)");
    const CameraModel* model = find_camera_model(model_id);
    if (model == nullptr) {
      r.fail(model_at, "unknown camera model id " + std::to_string(model_id) + " of camera " +
                           std::to_string(cam.id) + "; expected 0 to " +
                           std::to_string(kNumCameraModels - 1));
    }
    cam.model = model->id;
    cam.width = r.read<std::uint64_t>("the camera width (u64)");
    cam.height = r.read<std::uint64_t>("the camera height (u64)");
    cam.params.resize(static_cast<std::size_t>(model->num_params));
    for (double& p : cam.params) p = r.read_finite_double("a camera parameter (f64)");
    source.records.push_back({cam.id, at, at});
    cameras.emplace(cam.id, std::move(cam));
  }
  r.expect_end();
  scene.cameras = std::move(cameras);
  scene.source.cameras = std::move(source);
}

void read_colmap_images_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  std::map<image_t, Image> images;
  FileSource source = binary_source(path, kPoint2DBytes);
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of images (u64)");
  r.check_count(n, kMinImageBytes, "images", count_at);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    Image image;
    image.id = r.read<std::uint32_t>("an image id (u32)");
    if (image.id == kInvalidImageId) r.fail(at, "image id 4294967295 is reserved (invalid id)");
    check_duplicate(images, image.id, source, r, at, "image");
    const std::uint64_t q_at = r.offset();
    for (double& v : image.q) v = r.read_finite_double("a quaternion component (f64)");
    if (image.q[0] == 0 && image.q[1] == 0 && image.q[2] == 0 && image.q[3] == 0) {
      r.fail(q_at, "the quaternion of image " + std::to_string(image.id) +
                       " is zero; expected a rotation");
    }
    for (int k = 0; k < 3; ++k) image.t[k] = r.read_finite_double("a translation component (f64)");
    image.camera_id = r.read<std::uint32_t>("a camera id (u32)");
    image.name = r.read_c_string("the image name");
    const std::uint64_t m_at = r.offset();
    const std::uint64_t m = r.read<std::uint64_t>("the number of points2D (u64)");
    r.check_count(m, kPoint2DBytes, "points2D", m_at);
    image.points2D.resize(static_cast<std::size_t>(m));
    const std::uint64_t elements_at = r.offset();
    for (Point2D& p : image.points2D) {
      p.xy.x() = r.read_finite_double("a point2D x (f64)");
      p.xy.y() = r.read_finite_double("a point2D y (f64)");
      p.point3D_id = r.read<std::uint64_t>("a point3D id (u64)");
    }
    source.records.push_back({image.id, at, elements_at});
    images.emplace(image.id, std::move(image));
  }
  r.expect_end();
  scene.images = std::move(images);
  scene.source.images = std::move(source);
}

void read_colmap_points3D_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  std::map<point3D_t, Point3D> points;
  FileSource source = binary_source(path, kTrackElementBytes);
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of points3D (u64)");
  r.check_count(n, kMinPoint3DBytes, "points3D", count_at);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    Point3D pt;
    pt.id = r.read<std::uint64_t>("a point3D id (u64)");
    if (pt.id == kInvalidPoint3DId) {
      r.fail(at, "point3D id 18446744073709551615 is reserved (invalid id)");
    }
    check_duplicate(points, pt.id, source, r, at, "point3D");
    for (int k = 0; k < 3; ++k) pt.xyz[k] = r.read_finite_double("a point3D coordinate (f64)");
    for (int k = 0; k < 3; ++k) pt.rgb[k] = r.read<std::uint8_t>("a colour component (u8)");
    pt.error = r.read_finite_double("the point3D error (f64)");
    const std::uint64_t m_at = r.offset();
    const std::uint64_t m = r.read<std::uint64_t>("the track length (u64)");
    r.check_count(m, kTrackElementBytes, "track elements", m_at);
    pt.track.resize(static_cast<std::size_t>(m));
    const std::uint64_t elements_at = r.offset();
    for (TrackElement& el : pt.track) {
      el.image_id = r.read<std::uint32_t>("a track image id (u32)");
      el.point2D_idx = r.read<std::uint32_t>("a track point2D index (u32)");
    }
    source.records.push_back({pt.id, at, elements_at});
    points.emplace(pt.id, std::move(pt));
  }
  r.expect_end();
  scene.points3D = std::move(points);
  scene.source.points3D = std::move(source);
}

// ---- writers ----

void write_colmap_cameras_binary(const Scene& scene, std::ostream& out, const std::string& path,
                                 const WriteOptions& options) {
  write_little_endian<std::uint64_t>(out, scene.cameras.size());
  for (camera_t id : detail::ordered_ids(scene.cameras, scene.source.cameras, options.order)) {
    const Camera& cam = scene.cameras.at(id);
    detail::check_writable(cam);
    write_little_endian<std::uint32_t>(out, id);
    write_little_endian<std::int32_t>(out, static_cast<std::int32_t>(cam.model));
    write_little_endian<std::uint64_t>(out, cam.width);
    write_little_endian<std::uint64_t>(out, cam.height);
    for (double p : cam.params) write_little_endian<double>(out, p);
  }
  detail::check_stream(out, path);
}

void write_colmap_images_binary(const Scene& scene, std::ostream& out, const std::string& path,
                                const WriteOptions& options) {
  write_little_endian<std::uint64_t>(out, scene.images.size());
  for (image_t id : detail::ordered_ids(scene.images, scene.source.images, options.order)) {
    const Image& image = scene.images.at(id);
    detail::check_writable(image);
    if (image.name.find('\0') != std::string::npos) {
      throw std::invalid_argument("cannot write image " + std::to_string(id) + " to " + path +
                                  ": its name holds a '\\0', which images.bin uses as terminator");
    }
    write_little_endian<std::uint32_t>(out, id);
    for (double v : image.q) write_little_endian<double>(out, v);
    for (int k = 0; k < 3; ++k) write_little_endian<double>(out, image.t[k]);
    write_little_endian<std::uint32_t>(out, image.camera_id);
    out.write(image.name.c_str(), static_cast<std::streamsize>(image.name.size() + 1));
    write_little_endian<std::uint64_t>(out, image.points2D.size());
    for (const Point2D& p : image.points2D) {
      write_little_endian<double>(out, p.xy.x());
      write_little_endian<double>(out, p.xy.y());
      write_little_endian<std::uint64_t>(out, p.point3D_id);
    }
  }
  detail::check_stream(out, path);
}

void write_colmap_points3D_binary(const Scene& scene, std::ostream& out,
                                  const std::string& path, const WriteOptions& options) {
  write_little_endian<std::uint64_t>(out, scene.points3D.size());
  for (point3D_t id : detail::ordered_ids(scene.points3D, scene.source.points3D, options.order)) {
    const Point3D& pt = scene.points3D.at(id);
    detail::check_writable(pt);
    write_little_endian<std::uint64_t>(out, id);
    for (int k = 0; k < 3; ++k) write_little_endian<double>(out, pt.xyz[k]);
    for (int k = 0; k < 3; ++k) write_little_endian<std::uint8_t>(out, pt.rgb[k]);
    write_little_endian<double>(out, pt.error);
    write_little_endian<std::uint64_t>(out, pt.track.size());
    for (const TrackElement& el : pt.track) {
      write_little_endian<std::uint32_t>(out, el.image_id);
      write_little_endian<std::uint32_t>(out, el.point2D_idx);
    }
  }
  detail::check_stream(out, path);
}

}  // namespace geomloss::sfm
