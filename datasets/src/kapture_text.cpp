// The kapture text and binary files, one reader each (kapture.h); assembling them into a scene is
// kapture.cpp's.
#include <cmath>
#include <cstring>
#include <istream>
#include <set>
#include <utility>

#include <fmt/format.h>

#include "geomloss/datasets/kapture.h"
#include "geomloss/sfm/text_io.h"
#include "geomloss/util/text_files.h"

namespace geomloss::datasets {
namespace {

using sfm::FormatError;
using sfm::LineReader;

// The comma-separated fields of the reader's line, blanks around each removed.
class CsvFields {
 public:
  CsvFields(const LineReader& reader, std::string_view line) : reader_(&reader) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      fields_.push_back(sfm::trim_blanks(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  }
  std::size_t size() const { return fields_.size(); }
  std::string_view operator[](std::size_t i) const { return fields_[i]; }

  void expect_size(std::size_t n, const char* layout) const {
    if (fields_.size() != n) fail(fmt::format("expected {} fields ({}), got {}", n, layout, fields_.size()));
  }
  void expect_at_least(std::size_t n, const char* layout) const {
    if (fields_.size() < n) fail(fmt::format("expected at least {} fields ({}), got {}", n, layout, fields_.size()));
  }
  std::string text(std::size_t i, const char* what) const {
    if (fields_[i].empty()) fail_field(i, std::string("a non-empty ") + what);
    return std::string(fields_[i]);
  }
  std::uint64_t uint(std::size_t i, const char* what) const {
    std::uint64_t v = 0;
    if (!sfm::parse_uint64(fields_[i], &v)) fail_field(i, std::string("a non-negative integer (") + what + ")");
    return v;
  }
  double number(std::size_t i, const char* what) const {
    double v = 0;
    if (!sfm::parse_finite_double(fields_[i], &v)) fail_field(i, std::string("a finite number (") + what + ")");
    return v;
  }
  // A whole number written as an integer or a real ("640", "640.0"), in [lo, hi].
  std::uint64_t whole(std::size_t i, double lo, double hi, const char* what) const {
    const double v = number(i, what);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      fail_field(i, fmt::format("a whole number in [{:g}, {:g}] ({})", lo, hi, what));
    }
    return static_cast<std::uint64_t>(v);
  }
  // q (4 fields from i, normalised, non-zero) and t (3 fields after it).
  KapturePose pose(std::size_t i) const {
    KapturePose p;
    static const char* kQ[] = {"qw", "qx", "qy", "qz"};
    static const char* kT[] = {"tx", "ty", "tz"};
    for (int k = 0; k < 4; ++k) p.q[k] = number(i + static_cast<std::size_t>(k), kQ[k]);
    for (int k = 0; k < 3; ++k) p.t[k] = number(i + 4 + static_cast<std::size_t>(k), kT[k]);
    const double n = p.q.norm();
    if (!(n > 0) || !std::isfinite(n)) fail("the quaternion (qw, qx, qy, qz) cannot be normalised (zero or too large)");
    p.q /= n;
    return p;
  }
  [[noreturn]] void fail_field(std::size_t i, const std::string& expected) const {
    fail(fmt::format("field {} {}: expected {}", i + 1, sfm::quote_field(fields_[i]), expected));
  }
  [[noreturn]] void fail(const std::string& what) const { reader_->fail(what); }

 private:
  const LineReader* reader_;
  std::vector<std::string_view> fields_;
};

// Calls row(fields) for every data line of a kapture text file: blank lines and '#' comments are
// skipped, the first line's UTF-8 byte order mark (Windows editors write one) included.
template <typename Row>
void for_each_row(std::istream& in, const std::string& path, Row row) {
  LineReader reader(in, path);
  while (reader.next_line()) {
    std::string_view line = reader.line();
    if (reader.line_number() == 1) line = sfm::strip_utf8_bom(line);
    if (sfm::is_blank_line(line) || sfm::is_comment_line(line)) continue;
    const CsvFields fields(reader, line);
    row(fields, reader.line_number());
  }
}

// A path under records_data: relative, '/'-separated, no empty, "." or ".." component (a record
// must not name a file outside the kapture, which import would link and predict would read).
bool is_records_path(const std::string& path) {
  if (path.front() == '/' || path.find('\\') != std::string::npos) return false;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = path.find('/', start);
    const std::string_view part = std::string_view(path).substr(start, slash == std::string::npos ? path.npos : slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

}  // namespace

std::optional<std::string> kapture_version(const std::string& first_line, const std::string& path) {
  std::string_view line = sfm::trim_blanks(sfm::strip_utf8_bom(first_line));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  constexpr std::string_view kTag = "kapture format:";
  if (line.empty() || line.front() != '#') return std::nullopt;
  line = sfm::trim_blanks(line.substr(1));
  if (line.substr(0, kTag.size()) != kTag) return std::nullopt;
  const std::string version(sfm::trim_blanks(line.substr(kTag.size())));
  if (version != "1.0" && version != "1.1") {
    throw FormatError(path, FormatError::Where::kLine, 1,
                      "kapture format " + sfm::quote_field(version) + ": expected 1.0 or 1.1");
  }
  return version;
}

std::vector<KaptureSensor> read_kapture_sensors(std::istream& in, const std::string& path) {
  std::vector<KaptureSensor> sensors;
  std::set<std::string> ids;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t line) {
    f.expect_at_least(3, "sensor_id, name, sensor_type, [params]+");
    KaptureSensor s;
    s.id = f.text(0, "sensor id");
    s.name = std::string(f[1]);
    s.type = f.text(2, "sensor type");
    for (std::size_t i = 3; i < f.size(); ++i) s.params.emplace_back(f[i]);
    s.line = line;
    if (!ids.insert(s.id).second) f.fail_field(0, "a sensor id not listed before");
    sensors.push_back(std::move(s));
  });
  return sensors;
}

std::vector<KaptureRigSensor> read_kapture_rigs(std::istream& in, const std::string& path) {
  std::vector<KaptureRigSensor> rigs;
  std::set<std::pair<std::string, std::string>> seen;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t line) {
    f.expect_size(9, "rig_id, sensor_id, qw, qx, qy, qz, tx, ty, tz");
    KaptureRigSensor r;
    r.rig_id = f.text(0, "rig id");
    r.sensor_id = f.text(1, "sensor id");
    r.rig_to_sensor = f.pose(2);
    r.line = line;
    if (!seen.insert({r.rig_id, r.sensor_id}).second) f.fail("sensor " + r.sensor_id + " listed twice in rig " + r.rig_id);
    rigs.push_back(std::move(r));
  });
  return rigs;
}

std::vector<KaptureTrajectory> read_kapture_trajectories(std::istream& in, const std::string& path) {
  std::vector<KaptureTrajectory> poses;
  std::set<std::pair<std::uint64_t, std::string>> seen;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t line) {
    f.expect_size(9, "timestamp, device_id, qw, qx, qy, qz, tx, ty, tz");
    KaptureTrajectory p;
    p.timestamp = f.uint(0, "timestamp");
    p.device_id = f.text(1, "device id");
    p.world_to_device = f.pose(2);
    p.line = line;
    if (!seen.insert({p.timestamp, p.device_id}).second) {
      f.fail(fmt::format("device {} has a second pose at timestamp {}", p.device_id, p.timestamp));
    }
    poses.push_back(std::move(p));
  });
  return poses;
}

std::vector<KaptureRecord> read_kapture_records(std::istream& in, const std::string& path) {
  std::vector<KaptureRecord> records;
  std::set<std::string> paths;
  std::set<std::pair<std::uint64_t, std::string>> keys;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t line) {
    f.expect_size(3, "timestamp, sensor_id, path");
    KaptureRecord r;
    r.timestamp = f.uint(0, "timestamp");
    r.sensor_id = f.text(1, "sensor id");
    r.path = f.text(2, "path under records_data");
    r.line = line;
    if (!is_records_path(r.path)) {
      f.fail_field(2, "a path relative to records_data, with '/' separators and no empty, '.' or '..' part");
    }
    if (!paths.insert(r.path).second) f.fail_field(2, "a path not recorded before");
    if (!keys.insert({r.timestamp, r.sensor_id}).second) {
      f.fail(fmt::format("sensor {} has a second record at timestamp {}", r.sensor_id, r.timestamp));
    }
    records.push_back(std::move(r));
  });
  return records;
}

std::vector<KapturePoint> read_kapture_points3d(std::istream& in, const std::string& path) {
  std::vector<KapturePoint> points;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t) {
    if (f.size() != 3 && f.size() != 6) f.fail(fmt::format("expected 3 or 6 fields (X, Y, Z[, R, G, B]), got {}", f.size()));
    KapturePoint p;
    static const char* kXyz[] = {"X", "Y", "Z"};
    static const char* kRgb[] = {"R", "G", "B"};
    for (std::size_t k = 0; k < 3; ++k) p.xyz[static_cast<Eigen::Index>(k)] = f.number(k, kXyz[k]);
    if (f.size() == 6) {
      for (std::size_t k = 0; k < 3; ++k) p.rgb[k] = static_cast<std::uint8_t>(f.whole(3 + k, 0, 255, kRgb[k]));
    }
    points.push_back(p);
  });
  return points;
}

std::vector<KaptureObservation> read_kapture_observations(std::istream& in, const std::string& path,
                                                          const std::optional<std::string>& version) {
  std::vector<KaptureObservation> observations;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t line) {
    // 1.0: point, (image, keypoint)*; 1.1: point, type, (image, keypoint)*. Without a version the
    // parity of the field count tells them apart.
    const bool typed = version ? *version == "1.1" : f.size() % 2 == 0;
    const std::size_t first = typed ? 2 : 1;
    const char* layout = typed ? "point3d_id, keypoints_type, [image_path, feature_id]*" : "point3d_id, [image_path, feature_id]*";
    f.expect_at_least(first, layout);
    if ((f.size() - first) % 2 != 0) f.fail(std::string("expected pairs of image_path, feature_id after ") + layout);
    const std::uint64_t point = f.uint(0, "point3d_id: 0-based line of points3d.txt");
    const std::string type = typed ? f.text(1, "keypoints type") : std::string();
    for (std::size_t i = first; i < f.size(); i += 2) {
      KaptureObservation o;
      o.point = point;
      o.keypoints_type = type;
      o.image_path = f.text(i, "image path");
      o.keypoint = f.uint(i + 1, "feature_id: 0-based keypoint of the image");
      o.line = line;
      observations.push_back(std::move(o));
    }
  });
  return observations;
}

namespace {

// Bytes per number of a numpy dtype name; 0 for names not read here.
std::size_t dtype_bytes(const std::string& dtype) {
  static const std::pair<const char*, std::size_t> kTypes[] = {
      {"float16", 2}, {"float32", 4}, {"float64", 8}, {"float", 8}, {"int8", 1},  {"int16", 2},  {"int32", 4},
      {"int64", 8},   {"int", 8},     {"uint8", 1},   {"uint16", 2}, {"uint32", 4}, {"uint64", 8}};
  for (const auto& [name, bytes] : kTypes) {
    if (dtype == name) return bytes;
  }
  return 0;
}

float half_to_float(std::uint16_t h) {
  const int exponent = (h >> 10) & 0x1f, mantissa = h & 0x3ff;
  const float sign = (h & 0x8000) ? -1.0f : 1.0f;
  if (exponent == 0) return sign * std::ldexp(static_cast<float>(mantissa), -24);
  if (exponent == 31) return mantissa == 0 ? sign * INFINITY : NAN;
  return sign * std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
}

// The number at `p` (little-endian, as kapture writes on every platform it runs on) as a double.
double number_at(const char* p, const std::string& dtype) {
  const auto load = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  if (dtype == "float16") return half_to_float(load(std::uint16_t{}));
  if (dtype == "float32") return load(float{});
  if (dtype == "float64" || dtype == "float") return load(double{});
  if (dtype == "int8") return load(std::int8_t{});
  if (dtype == "int16") return load(std::int16_t{});
  if (dtype == "int32") return load(std::int32_t{});
  if (dtype == "int64" || dtype == "int") return static_cast<double>(load(std::int64_t{}));
  if (dtype == "uint8") return load(std::uint8_t{});
  if (dtype == "uint16") return load(std::uint16_t{});
  if (dtype == "uint32") return load(std::uint32_t{});
  return static_cast<double>(load(std::uint64_t{}));
}

}  // namespace

KaptureKeypointsType read_kapture_keypoints_type(std::istream& in, const std::string& path) {
  std::optional<KaptureKeypointsType> type;
  for_each_row(in, path, [&](const CsvFields& f, std::uint64_t) {
    if (type) f.fail("a second keypoints type: keypoints.txt holds one line (name, dtype, dsize)");
    f.expect_size(3, "name, dtype, dsize");
    KaptureKeypointsType t;
    t.name = std::string(f[0]);
    t.dtype = f.text(1, "dtype");
    if (dtype_bytes(t.dtype) == 0) {
      f.fail_field(1, "a numpy dtype: float16, float32, float64, int8 .. int64 or uint8 .. uint64");
    }
    t.dsize = f.uint(2, "numbers per keypoint");
    if (t.dsize < 2 || t.dsize > 4096) f.fail_field(2, "2 to 4096 numbers per keypoint (x, y first)");
    type = t;
  });
  if (!type) throw FormatError(path, "no keypoints type line (name, dtype, dsize)");
  return *type;
}

std::vector<Eigen::Vector2d> read_kapture_keypoints(const std::string& bytes, const KaptureKeypointsType& type,
                                                    const std::string& path) {
  const std::size_t number = dtype_bytes(type.dtype);
  if (number == 0 || type.dsize < 2) throw std::invalid_argument("read_kapture_keypoints: invalid keypoints type");
  const std::size_t row = number * type.dsize;
  if (bytes.size() % row != 0) {
    throw FormatError(path, fmt::format("{} bytes is not a whole number of keypoints of {} {} ({} bytes each)",
                                        bytes.size(), type.dsize, type.dtype, row));
  }
  std::vector<Eigen::Vector2d> xy(bytes.size() / row);
  for (std::size_t k = 0; k < xy.size(); ++k) {
    const char* p = bytes.data() + k * row;
    xy[k] = Eigen::Vector2d(number_at(p, type.dtype), number_at(p + number, type.dtype));
    if (!xy[k].allFinite()) {
      throw FormatError(path, FormatError::Where::kByteOffset, k * row, fmt::format("keypoint {}: x, y not finite", k));
    }
  }
  return xy;
}

std::vector<float> read_kapture_depth(const std::string& bytes, std::uint64_t width, std::uint64_t height,
                                      const std::string& path) {
  constexpr std::uint64_t kMaxSide = std::uint64_t{1} << 20;
  if (width == 0 || height == 0 || width > kMaxSide || height > kMaxSide || bytes.size() != 4 * width * height) {
    throw FormatError(path, fmt::format("{} bytes: expected {} x {} float32 depths ({} bytes), the depth sensor's size",
                                        bytes.size(), width, height, 4 * width * height));
  }
  std::vector<float> depth(width * height);
  std::memcpy(depth.data(), bytes.data(), bytes.size());
  return depth;
}

void write_kapture_trajectories(const std::filesystem::path& file, const std::vector<KaptureTrajectory>& trajectories) {
  std::string text = "# kapture format: 1.1\n# timestamp, device_id, qw, qx, qy, qz, tx, ty, tz\n";
  for (const KaptureTrajectory& p : trajectories) {
    if (p.device_id.empty() || p.device_id.find_first_of(",\n\r") != std::string::npos) {
      throw std::invalid_argument("write_kapture_trajectories: device id " + sfm::quote_field(p.device_id) +
                                  " cannot be written (empty, a comma or a line break)");
    }
    text += std::to_string(p.timestamp) + ", " + p.device_id;
    for (int k = 0; k < 4; ++k) text += ", " + sfm::format_double_g17(p.world_to_device.q[k]);
    for (int k = 0; k < 3; ++k) text += ", " + sfm::format_double_g17(p.world_to_device.t[k]);
    text += "\n";
  }
  util::write_text(file, text);
}

}  // namespace geomloss::datasets
