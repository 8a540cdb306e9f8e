// COLMAP 3.8 text files: cameras.txt, images.txt, points3D.txt.
#include <istream>
#include <ostream>

#include "colmap_internal.h"
#include "geomloss/sfm/text_io.h"

namespace geomloss::sfm {
namespace {

std::string model_names() {
  std::string s;
  for (const CameraModel& m : camera_models()) {
    if (!s.empty()) s += ", ";
    s += m.name;
  }
  return s;
}

template <typename Map>
void check_duplicate(const Map& records, std::uint64_t id, const FileSource& source,
                     const LineReader& lines, const char* what) {
  if (records.count(static_cast<typename Map::key_type>(id)) != 0) {
    const RecordSource* first = source.find(id);
    lines.fail(std::string("duplicate ") + what + " id " + std::to_string(id) +
               (first ? " (first at line " + std::to_string(first->position) + ")" : ""));
  }
}

FileSource text_source(const std::string& path) {
  FileSource s;
  s.path = path;
  s.binary = false;
  return s;
}

// The loop of every reader below: one record per data line (images: two lines), made by
// parse(lines, records so far, source so far), which also checks the id is new; each record is
// kept with the lines it spans, and the file's records then replace the scene's.
template <typename Id, typename Record, typename Parse>
void read_records(std::istream& in, const std::string& path, std::map<Id, Record>* out, FileSource* out_source,
                  Parse parse) {
  LineReader lines(in, path);
  std::map<Id, Record> records;
  FileSource source = text_source(path);
  while (lines.next_data_line()) {
    const std::uint64_t first_line = lines.line_number();
    Record record = parse(lines, records, source);
    source.records.push_back({record.id, first_line, lines.line_number()});
    const Id id = record.id;
    records.emplace(id, std::move(record));
  }
  if (in.bad()) lines.fail("read error");
  *out = std::move(records);
  *out_source = std::move(source);
}

}  // namespace

void read_colmap_cameras_text(std::istream& in, const std::string& path, Scene& scene) {
  read_records(in, path, &scene.cameras, &scene.source.cameras, [](LineReader& lines, const auto& cameras,
                                                                   const FileSource& source) {
    const TextFields f(lines);
    f.expect_at_least(4, "CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    Camera cam;
    cam.id = f.to_uint32(0, "CAMERA_ID");
    if (cam.id == kInvalidCameraId) f.fail_field(0, "a CAMERA_ID below 4294967295 (reserved)");
    check_duplicate(cameras, cam.id, source, lines, "camera");
    const CameraModel* model = find_camera_model(f[1]);
    if (model == nullptr) f.fail_field(1, "a camera model name (one of " + model_names() + ")");
    cam.model = model->id;
    cam.width = f.to_uint64(2, "WIDTH");
    cam.height = f.to_uint64(3, "HEIGHT");
    const std::size_t n = f.size() - 4;
    if (n != static_cast<std::size_t>(model->num_params)) {
      f.fail("camera model " + std::string(model->name) + " takes " +
             std::to_string(model->num_params) + " parameters (" + model->params_info +
             "), got " + std::to_string(n));
    }
    cam.params.resize(n);
    for (std::size_t i = 0; i < n; ++i) cam.params[i] = f.to_finite_double(4 + i, "a camera parameter");
    return cam;
  });
}

void read_colmap_images_text(std::istream& in, const std::string& path, Scene& scene) {
  static const char* const kLayout = "IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME";
  read_records(in, path, &scene.images, &scene.source.images, [&path](LineReader& lines, const auto& images,
                                                                      const FileSource& source) {
    const TextFields f(lines);
    if (f.size() > 10) {
      f.fail("expected 10 fields (" + std::string(kLayout) + "), got " + std::to_string(f.size()) +
             " (image names with blanks cannot be stored in images.txt)");
    }
    f.expect_size(10, kLayout);
    Image image;
    image.id = f.to_uint32(0, "IMAGE_ID");
    if (image.id == kInvalidImageId) f.fail_field(0, "an IMAGE_ID below 4294967295 (reserved)");
    check_duplicate(images, image.id, source, lines, "image");
    static const char* const kQ[4] = {"QW", "QX", "QY", "QZ"};
    for (int i = 0; i < 4; ++i) image.q[i] = f.to_finite_double(1 + i, kQ[i]);
    if (!is_usable_quaternion(image.q)) {
      f.fail("quaternion QW QX QY QZ is zero, or too small or too large to normalise; expected a rotation");
    }
    static const char* const kT[3] = {"TX", "TY", "TZ"};
    for (int i = 0; i < 3; ++i) image.t[i] = f.to_finite_double(5 + i, kT[i]);
    image.camera_id = f.to_uint32(8, "CAMERA_ID");
    image.name = std::string(f[9]);
    const std::uint64_t header_line = lines.line_number();

    if (!lines.next_line()) {
      throw FormatError(path, FormatError::Where::kLine, header_line + 1,
                        "expected the POINTS2D line (X Y POINT3D_ID ...) of image " +
                            std::to_string(image.id) + ", but the file ends (truncated file?)");
    }
    const TextFields p(lines);
    if (p.size() % 3 != 0) {
      p.fail("expected POINTS2D[] as (X, Y, POINT3D_ID) triples, got " + std::to_string(p.size()) +
             " fields, not a multiple of 3");
    }
    image.points2D.resize(p.size() / 3);
    for (std::size_t k = 0; k < image.points2D.size(); ++k) {
      Point2D& pt = image.points2D[k];
      pt.xy.x() = p.to_finite_double(3 * k, "X");
      pt.xy.y() = p.to_finite_double(3 * k + 1, "Y");
      if (p[3 * k + 2] == "-1") {
        pt.point3D_id = kInvalidPoint3DId;
      } else {
        pt.point3D_id = p.to_uint64(3 * k + 2, "POINT3D_ID (or -1 for none)");
      }
    }
    return image;
  });
}

void read_colmap_points3D_text(std::istream& in, const std::string& path, Scene& scene) {
  static const char* const kLayout = "POINT3D_ID X Y Z R G B ERROR TRACK[]";
  read_records(in, path, &scene.points3D, &scene.source.points3D, [](LineReader& lines, const auto& points,
                                                                     const FileSource& source) {
    const TextFields f(lines);
    f.expect_at_least(8, kLayout);
    if ((f.size() - 8) % 2 != 0) {
      f.fail("expected TRACK[] as (IMAGE_ID, POINT2D_IDX) pairs after the first 8 fields, got " +
             std::to_string(f.size() - 8) + " fields, an odd number");
    }
    Point3D pt;
    pt.id = f.to_uint64(0, "POINT3D_ID");
    if (pt.id == kInvalidPoint3DId) {
      f.fail_field(0, "a POINT3D_ID below 18446744073709551615 (reserved)");
    }
    check_duplicate(points, pt.id, source, lines, "point3D");
    static const char* const kX[3] = {"X", "Y", "Z"};
    for (int i = 0; i < 3; ++i) pt.xyz[i] = f.to_finite_double(1 + i, kX[i]);
    static const char* const kC[3] = {"R", "G", "B"};
    for (int i = 0; i < 3; ++i) pt.rgb[i] = f.to_uint8(4 + i, kC[i]);
    pt.error = f.to_finite_double(7, "ERROR");
    pt.track.resize((f.size() - 8) / 2);
    for (std::size_t k = 0; k < pt.track.size(); ++k) {
      pt.track[k].image_id = f.to_uint32(8 + 2 * k, "IMAGE_ID");
      pt.track[k].point2D_idx = f.to_uint32(9 + 2 * k, "POINT2D_IDX");
    }
    return pt;
  });
}

// ---- writers: COLMAP 3.8's layout, header comments and number format ----

void write_colmap_cameras_text(const Scene& scene, std::ostream& out, const std::string& path,
                               const WriteOptions& options) {
  std::string s;
  s += "# Camera list with one line of data per camera:\n";
  s += "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  s += "# Number of cameras: " + std::to_string(scene.cameras.size()) + "\n";
  for (camera_t id : detail::ordered_ids(scene.cameras, scene.source.cameras, options.order)) {
    const Camera& cam = scene.cameras.at(id);
    detail::check_writable(cam);
    s += std::to_string(id);
    s += ' ';
    s += cam.model_info().name;
    s += ' ' + std::to_string(cam.width) + ' ' + std::to_string(cam.height);
    for (double p : cam.params) {
      s += ' ';
      append_double_g17(&s, p);
    }
    s += '\n';
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
  detail::check_stream(out, path);
}

void write_colmap_images_text(const Scene& scene, std::ostream& out, const std::string& path,
                              const WriteOptions& options) {
  std::string s;
  const double mean_obs =
      scene.images.empty()
          ? 0.0
          : static_cast<double>(scene.num_observations()) / static_cast<double>(scene.images.size());
  s += "# Image list with two lines of data per image:\n";
  s += "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n";
  s += "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  s += "# Number of images: " + std::to_string(scene.images.size()) +
       ", mean observations per image: " + format_double_g17(mean_obs) + "\n";
  for (image_t id : detail::ordered_ids(scene.images, scene.source.images, options.order)) {
    const Image& image = scene.images.at(id);
    detail::check_writable(image);
    if (image.name.empty() || image.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw std::invalid_argument("cannot write image " + std::to_string(id) + " to " + path +
                                  ": its name '" + image.name +
                                  "' is empty or holds a blank or line break, which images.txt "
                                  "cannot store (use the binary format)");
    }
    s += std::to_string(id);
    for (double v : image.q) {
      s += ' ';
      append_double_g17(&s, v);
    }
    for (int i = 0; i < 3; ++i) {
      s += ' ';
      append_double_g17(&s, image.t[i]);
    }
    s += ' ' + std::to_string(image.camera_id) + ' ' + image.name + '\n';
    bool first = true;
    for (const Point2D& p : image.points2D) {
      if (!first) s += ' ';
      first = false;
      append_double_g17(&s, p.xy.x());
      s += ' ';
      append_double_g17(&s, p.xy.y());
      s += ' ';
      s += p.has_point3D() ? std::to_string(p.point3D_id) : std::string("-1");
    }
    s += '\n';
    if (s.size() > (1u << 20)) {
      out.write(s.data(), static_cast<std::streamsize>(s.size()));
      s.clear();
    }
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
  detail::check_stream(out, path);
}

void write_colmap_points3D_text(const Scene& scene, std::ostream& out, const std::string& path,
                                const WriteOptions& options) {
  std::string s;
  const double mean_track =
      scene.points3D.empty() ? 0.0
                             : static_cast<double>(scene.num_observations()) /
                                   static_cast<double>(scene.points3D.size());
  s += "# 3D point list with one line of data per point:\n";
  s += "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  s += "# Number of points: " + std::to_string(scene.points3D.size()) +
       ", mean track length: " + format_double_g17(mean_track) + "\n";
  for (point3D_t id : detail::ordered_ids(scene.points3D, scene.source.points3D, options.order)) {
    const Point3D& pt = scene.points3D.at(id);
    detail::check_writable(pt);
    s += std::to_string(id);
    for (int i = 0; i < 3; ++i) {
      s += ' ';
      append_double_g17(&s, pt.xyz[i]);
    }
    for (int i = 0; i < 3; ++i) s += ' ' + std::to_string(static_cast<int>(pt.rgb[i]));
    s += ' ';
    append_double_g17(&s, pt.error);
    for (const TrackElement& el : pt.track) {
      s += ' ' + std::to_string(el.image_id) + ' ' + std::to_string(el.point2D_idx);
    }
    s += '\n';
    if (s.size() > (1u << 20)) {
      out.write(s.data(), static_cast<std::streamsize>(s.size()));
      s.clear();
    }
  }
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
  detail::check_stream(out, path);
}

}  // namespace geomloss::sfm
