// The record parsers of COLMAP's binary files (layouts: colmap_binary.cpp), shared by the
// Scene readers (colmap_binary.cpp) and the streaming statistics (scene_statistics.cpp), so
// that both accept exactly the same files and reject bad ones with the same checks. Not
// installed.
//
// Each parser reads the count and the records of one file from `r` and hands each record to
// a Sink:
//   void reserve(std::uint64_t n)      the count, already checked against the bytes left
//   Record& claim(id, std::uint64_t at) right after the id was read (at: the record's
//                                       offset); returns the object to fill (a map node, or
//                                       one reused for every record); may reject the id
//   void done(Record&, at, elements_at) after the record was read (elements_at: the offset
//                                       of its first observation / track element)
// A claimed record has every field overwritten, so a Sink may hand out the same one again.
#pragma once

#include <cstdint>
#include <string>

#include "geomloss/sfm/binary_io.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::sfm::detail {

// The smallest record of each file, for checking counts against the bytes left.
inline constexpr std::uint64_t kMinCameraBytes = 4 + 4 + 8 + 8 + 8 * 3;        // SIMPLE_PINHOLE
inline constexpr std::uint64_t kMinImageBytes = 4 + 8 * 4 + 8 * 3 + 4 + 1 + 8;  // empty name
inline constexpr std::uint64_t kPoint2DBytes = 8 + 8 + 8;
inline constexpr std::uint64_t kMinPoint3DBytes = 8 + 8 * 3 + 3 + 8 + 8;
inline constexpr std::uint64_t kTrackElementBytes = 4 + 4;

template <typename Sink>
void parse_cameras_binary(BinaryReader& r, Sink& sink) {
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of cameras (u64)");
  r.check_count(n, kMinCameraBytes, "cameras", count_at);
  sink.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    const camera_t id = r.read<std::uint32_t>("a camera id (u32)");
    if (id == kInvalidCameraId) r.fail(at, "camera id 4294967295 is reserved (invalid id)");
    Camera& cam = sink.claim(id, at);
    cam.id = id;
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
    sink.done(cam, at, at);
  }
  r.expect_end();
}

template <typename Sink>
void parse_images_binary(BinaryReader& r, Sink& sink) {
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of images (u64)");
  r.check_count(n, kMinImageBytes, "images", count_at);
  sink.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    const image_t id = r.read<std::uint32_t>("an image id (u32)");
    if (id == kInvalidImageId) r.fail(at, "image id 4294967295 is reserved (invalid id)");
    Image& image = sink.claim(id, at);
    image.id = id;
    const std::uint64_t q_at = r.offset();
    for (double& v : image.q) v = r.read_finite_double("a quaternion component (f64)");
    if (!is_usable_quaternion(image.q)) {
      r.fail(q_at, "the quaternion of image " + std::to_string(image.id) +
                       " is zero, or too small or too large to normalise; expected a rotation");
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
    sink.done(image, at, elements_at);
  }
  r.expect_end();
}

template <typename Sink>
void parse_points3D_binary(BinaryReader& r, Sink& sink) {
  const std::uint64_t count_at = r.offset();
  const std::uint64_t n = r.read<std::uint64_t>("the number of points3D (u64)");
  r.check_count(n, kMinPoint3DBytes, "points3D", count_at);
  sink.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = r.offset();
    const point3D_t id = r.read<std::uint64_t>("a point3D id (u64)");
    if (id == kInvalidPoint3DId) {
      r.fail(at, "point3D id 18446744073709551615 is reserved (invalid id)");
    }
    Point3D& pt = sink.claim(id, at);
    pt.id = id;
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
    sink.done(pt, at, elements_at);
  }
  r.expect_end();
}

}  // namespace geomloss::sfm::detail
