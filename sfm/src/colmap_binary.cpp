// COLMAP 3.8 binary files (little-endian):
//   cameras.bin  : u64 n; n x { u32 camera_id, i32 model_id, u64 width, u64 height,
//                               f64 params[num_params(model_id)] }
//   images.bin   : u64 n; n x { u32 image_id, f64 qw qx qy qz, f64 tx ty tz, u32 camera_id,
//                               name bytes + '\0', u64 m, m x { f64 x, f64 y, u64 point3D_id } }
//   points3D.bin : u64 n; n x { u64 point3D_id, f64 x y z, u8 r g b, f64 error, u64 m,
//                               m x { u32 image_id, u32 point2D_idx } }
#include <istream>
#include <map>
#include <ostream>
#include <tuple>
#include <utility>

#include "colmap_binary_records.h"
#include "colmap_internal.h"
#include "geomloss/sfm/binary_io.h"

namespace geomloss::sfm {
namespace {

// The Sink (colmap_binary_records.h) that fills a std::map and the file's FileSource.
// Records in ascending id order (as sorted writers emit them) are appended at the end of
// the map in constant time; any other order costs a normal map insertion.
template <typename Record>
class MapSink {
 public:
  using Map = std::map<decltype(Record::id), Record>;

  MapSink(const BinaryReader& r, const char* what, std::uint64_t element_stride)
      : r_(r), what_(what) {
    source_.path = r.path();
    source_.binary = true;
    source_.element_stride = element_stride;
  }

  void reserve(std::uint64_t n) { source_.records.reserve(static_cast<std::size_t>(n)); }

  Record& claim(typename Map::key_type id, std::uint64_t at) {
    const std::size_t before = records_.size();
    const auto it = records_.emplace_hint(records_.end(), std::piecewise_construct,
                                          std::forward_as_tuple(id), std::forward_as_tuple());
    if (records_.size() == before) {
      const RecordSource* first = source_.find(id);
      r_.fail(at, std::string("duplicate ") + what_ + " id " + std::to_string(id) +
                      (first ? " (first at byte offset " + std::to_string(first->position) + ")"
                             : ""));
    }
    return it->second;
  }

  void done(const Record& record, std::uint64_t at, std::uint64_t elements_at) {
    source_.records.push_back({record.id, at, elements_at});
  }

  Map& records() { return records_; }
  FileSource& source() { return source_; }

 private:
  const BinaryReader& r_;
  const char* what_;
  Map records_;
  FileSource source_;
};

}  // namespace

void read_colmap_cameras_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  MapSink<Camera> sink(r, "camera", 0);
  detail::parse_cameras_binary(r, sink);
  scene.cameras = std::move(sink.records());
  scene.source.cameras = std::move(sink.source());
}

void read_colmap_images_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  MapSink<Image> sink(r, "image", detail::kPoint2DBytes);
  detail::parse_images_binary(r, sink);
  scene.images = std::move(sink.records());
  scene.source.images = std::move(sink.source());
}

void read_colmap_points3D_binary(std::istream& in, const std::string& path, Scene& scene) {
  BinaryReader r(in, path);
  MapSink<Point3D> sink(r, "point3D", detail::kTrackElementBytes);
  detail::parse_points3D_binary(r, sink);
  scene.points3D = std::move(sink.records());
  scene.source.points3D = std::move(sink.source());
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
