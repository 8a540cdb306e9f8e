// Bundler v0.3 bundle.out / list.txt reader. Layout and conversion: bundler_io.h and
// docs/formats.md.
#include "geomloss/sfm/bundler_io.h"

#include <cmath>
#include <fstream>
#include <istream>
#include <limits>
#include <string_view>

#include "geomloss/quaternion.h"
#include "geomloss/sfm/text_io.h"

namespace geomloss::sfm {
namespace {

// The shortest camera record (five lines "0 0 0\n") and point record ("0 0 0\n0 0 0\n0\n"):
// counts are checked against them before the records are read.
constexpr std::uint64_t kMinCameraBytes = 30;
constexpr std::uint64_t kMinPointBytes = 14;
constexpr double kRotationTolerance = 1e-3;
const char* const kHeader = "# Bundle file v0.3";

bool next_nonblank(LineReader& lines) {
  while (lines.next_line()) {
    if (!is_blank_line(lines.line())) return true;
  }
  return false;
}

struct ListFile {
  std::vector<BundlerListEntry> entries;
  std::uint64_t last_line = 0;  // the number of lines read
};

ListFile parse_list(std::istream& in, const std::string& path) {
  LineReader lines(in, path);
  ListFile list;
  while (next_nonblank(lines)) {
    const TextFields f(lines);
    BundlerListEntry entry;
    entry.line = lines.line_number();
    std::string_view name = trim_blanks(strip_utf8_bom(lines.line()));
    std::uint64_t zero = 0;
    double focal = 0;
    if (f.size() >= 3 && parse_uint64(f[f.size() - 2], &zero) &&
        parse_finite_double(f[f.size() - 1], &focal)) {
      const std::string& line = lines.line();
      name = trim_blanks(strip_utf8_bom(std::string_view(
          line.data(), static_cast<std::size_t>(f[f.size() - 2].data() - line.data()))));
      entry.focal = focal;
    }
    entry.name = std::string(name);
    list.entries.push_back(std::move(entry));
  }
  if (in.bad()) lines.fail("read error");
  list.last_line = lines.line_number();
  return list;
}

class BundlerParser {
 public:
  BundlerParser(std::istream& in, const std::string& path, const BundlerReadOptions& options)
      : in_(in), path_(path), options_(options), lines_(in, path) {}

  // `list` gives the names (from list.txt when `list_path` is not empty, else from the
  // caller); `by_index` names the images by their index instead.
  BundlerModel parse(ListFile list, const std::string& list_path, bool by_index) {
    read_header();
    const std::uint64_t num_cameras = counts_.first, num_points = counts_.second;
    by_index_ = by_index;
    if (!by_index) check_names(list, list_path, num_cameras);
    model_.list = std::move(list.entries);
    Scene& scene = model_.scene;
    scene.source.cameras.path = scene.source.images.path = scene.source.points3D.path = path_;

    for (std::uint64_t i = 0; i < num_cameras; ++i) read_camera(static_cast<std::uint32_t>(i));
    for (std::uint64_t j = 0; j < num_points; ++j) read_point(j + 1, num_cameras);
    if (next_nonblank(lines_)) {
      lines_.fail("expected the end of the file after point " + std::to_string(num_points) +
                  " (the header's point count), got more data");
    }
    if (in_.bad()) lines_.fail("read error");
    return std::move(model_);
  }

 private:
  [[noreturn]] void fail_at_end(const std::string& expected) const {
    throw FormatError(path_, FormatError::Where::kLine, lines_.line_number() + 1,
                      "expected " + expected + ", but the file ends (truncated file?)");
  }

  void read_header() {
      if (!lines_.next_line()) {
      throw FormatError(path_, FormatError::Where::kLine, 1,
                        std::string("expected the header '") + kHeader +
                            "', but the file is empty");
    }
    const std::string_view header = trim_blanks(strip_utf8_bom(lines_.line()));
    if (header != kHeader) {
      lines_.fail(std::string("expected the header '") + kHeader + "', got '" +
                  std::string(header.substr(0, 60)) + "'");
    }
    if (!next_nonblank(lines_)) fail_at_end("the counts 'num_cameras num_points'");
    const TextFields f(lines_);
    f.expect_size(2, "num_cameras num_points");
    const std::uint64_t num_cameras = f.to_uint64(0, "num_cameras");
    const std::uint64_t num_points = f.to_uint64(1, "num_points");
    if (num_cameras >= kInvalidImageId) {
      f.fail_field(0, "a camera count below 4294967295 (the image ids available)");
    }
    if (num_points == kInvalidPoint3DId) f.fail_field(1, "a point count below 2^64 - 1");
    if (const std::optional<std::uint64_t> left = stream_bytes_left(in_)) {
      const std::uint64_t camera_bytes = num_cameras * kMinCameraBytes;  // < 2^38: no overflow
      if (camera_bytes > *left || num_points > (*left - camera_bytes) / kMinPointBytes) {
        lines_.fail(std::to_string(num_cameras) + " cameras and " + std::to_string(num_points) +
                    " points need at least " + std::to_string(kMinCameraBytes) +
                    " bytes per camera and " + std::to_string(kMinPointBytes) +
                    " per point, but only " + std::to_string(*left) + " bytes are left");
      }
    }
    counts_ = {num_cameras, num_points};
  }

  void check_names(const ListFile& list, const std::string& list_path,
                   std::uint64_t num_cameras) const {
    const std::uint64_t n = list.entries.size();
    if (n == num_cameras) return;
    const std::string counts = " (" + path_ + " has " + std::to_string(num_cameras) +
                               " cameras, the list " + std::to_string(n) + " names)";
    if (list_path.empty()) {
      throw std::invalid_argument("read_bundler: " + std::to_string(n) +
                                  " image names given for the " + std::to_string(num_cameras) +
                                  " cameras of " + path_);
    }
    if (n < num_cameras) {
      throw FormatError(list_path, FormatError::Where::kLine, list.last_line + 1,
                        "expected the name of camera " + std::to_string(n) +
                            " (0-based), but the list ends" + counts);
    }
    throw FormatError(list_path, FormatError::Where::kLine,
                      list.entries[static_cast<std::size_t>(num_cameras)].line,
                      "expected the end of the list after " + std::to_string(num_cameras) +
                          " names, got more" + counts);
  }

  // One line of exactly 3 finite numbers.
  void read_three(const char* what, const char* const names[3], double out[3],
                  const std::string& record) {
    if (!next_nonblank(lines_)) fail_at_end(std::string(what) + " of " + record);
    const TextFields f(lines_);
    if (f.size() != 3) {
      f.fail("expected " + std::string(what) + " of " + record + ": 3 numbers, got " +
             std::to_string(f.size()) + " fields");
    }
    for (int i = 0; i < 3; ++i) out[i] = f.to_finite_double(static_cast<std::size_t>(i), names[i]);
  }

  void read_camera(std::uint32_t index) {
    const std::string record = "camera " + std::to_string(index) + " (0-based)";
    static const char* const kIntr[3] = {"f", "k1", "k2"};
    static const char* const kRow[3][3] = {
        {"R11", "R12", "R13"}, {"R21", "R22", "R23"}, {"R31", "R32", "R33"}};
    static const char* const kT[3] = {"tx", "ty", "tz"};
    double intr[3], R[9], t[3];
    read_three("the line 'f k1 k2'", kIntr, intr, record);
    const std::uint64_t first_line = lines_.line_number();
    read_three("row 1 of R", kRow[0], R, record);
    read_three("row 2 of R", kRow[1], R + 3, record);
    read_three("row 3 of R", kRow[2], R + 6, record);
    read_three("the translation 'tx ty tz'", kT, t, record);
    const std::uint64_t last_line = lines_.line_number();
    if (by_index_) model_.list.push_back({std::to_string(index), {}, 0});
    registered_.push_back(false);

    bool all_zero = true;
    for (double v : intr) all_zero = all_zero && v == 0;
    for (double v : R) all_zero = all_zero && v == 0;
    for (double v : t) all_zero = all_zero && v == 0;
    const std::string& name = model_.list[index].name;
    if (all_zero) {
      model_.unregistered.push_back({index, name});
      return;
    }
    auto fail_record = [&](std::uint64_t line, const std::string& what) {
      throw FormatError(path_, FormatError::Where::kLine, line, record + ": " + what);
    };
    if (!(intr[0] > 0)) {
      fail_record(first_line, "expected a positive focal length f (a camera whose 15 numbers "
                              "are all 0 is unregistered), got " + format_double_g17(intr[0]));
    }
    // R R^T = I and det R > 0, to the tolerance of the printed digits.
    double worst = 0;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        double dot = 0;
        for (int c = 0; c < 3; ++c) dot += R[3 * a + c] * R[3 * b + c];
        worst = std::max(worst, std::abs(dot - (a == b ? 1.0 : 0.0)));
      }
    }
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (!(worst <= kRotationTolerance) || !(det > 0)) {
      fail_record(first_line + 1,
                  "expected R (lines " + std::to_string(first_line + 1) + " to " +
                      std::to_string(last_line - 1) + ") to be a rotation: max |R R^T - I| = " +
                      format_double_g17(worst) + ", det R = " + format_double_g17(det) +
                      " (tolerance " + format_double_g17(kRotationTolerance) + ", det > 0)");
    }
    // COLMAP's frame: negate rows 2 and 3 of R and t_y, t_z.
    for (int c = 0; c < 3; ++c) {
      R[3 + c] = -R[3 + c];
      R[6 + c] = -R[6 + c];
    }
    const image_t id = index + 1;
    Image image;
    image.id = id;
    image.camera_id = id;
    image.name = name;
    rotation_matrix_to_quaternion(R, image.q.data());
    image.t = Eigen::Vector3d(t[0], -t[1], -t[2]);

    Camera camera;
    camera.id = id;
    camera.model = CameraModelId::kRadial;
    double cx = 0, cy = 0;
    const auto size = options_.image_sizes.find(name);
    if (size != options_.image_sizes.end()) {
      camera.width = size->second.first;
      camera.height = size->second.second;
      cx = 0.5 * static_cast<double>(camera.width);
      cy = 0.5 * static_cast<double>(camera.height);
    } else {
      model_.images_without_principal_point.push_back(id);
    }
    camera.params = {intr[0], cx, cy, intr[1], intr[2]};

    Scene& scene = model_.scene;
    scene.source.cameras.records.push_back({id, first_line, first_line});
    scene.source.images.records.push_back({id, first_line, first_line});
    scene.cameras.emplace(id, std::move(camera));
    scene.images.emplace(id, std::move(image));
    model_.keys[id];
    registered_.back() = true;
  }

  void read_point(point3D_t id, std::uint64_t num_cameras) {
    const std::string record = "point " + std::to_string(id - 1) + " (0-based)";
    static const char* const kX[3] = {"x", "y", "z"};
    Point3D point;
    point.id = id;
    point.error = -1;
    double xyz[3];
    read_three("the position 'x y z'", kX, xyz, record);
    const std::uint64_t first_line = lines_.line_number();
    point.xyz = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);

    if (!next_nonblank(lines_)) fail_at_end("the colour 'r g b' of " + record);
    {
      const TextFields f(lines_);
      if (f.size() != 3) {
        f.fail("expected the colour 'r g b' of " + record + ": 3 integers, got " +
               std::to_string(f.size()) + " fields");
      }
      static const char* const kRgb[3] = {"r", "g", "b"};
      for (int i = 0; i < 3; ++i) point.rgb[i] = f.to_uint8(static_cast<std::size_t>(i), kRgb[i]);
    }

    static const char* const kLayout = "n (camera key x y)*n";
    if (!next_nonblank(lines_)) fail_at_end("the view list '" + std::string(kLayout) + "' of " + record);
    const TextFields f(lines_);
    const std::uint64_t n = f.to_uint64(0, "the view count n");
    const std::size_t rest = f.size() - 1;
    if (n > rest / 4 || rest != 4 * n) {
      f.fail("expected the view list '" + std::string(kLayout) + "' of " + record +
             " with n = " + std::to_string(n) + ": 1 + 4n fields, got " + std::to_string(f.size()));
    }
    Scene& scene = model_.scene;
    point.track.reserve(static_cast<std::size_t>(n));  // bounded by the fields on the line
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t b = 1 + 4 * m;
      const std::uint64_t cam = f.to_uint64(b, "a camera index");
      if (cam >= num_cameras) {
        f.fail_field(b, "a camera index below " + std::to_string(num_cameras) +
                            " (0-based; the file has " + std::to_string(num_cameras) + " cameras)");
      }
      if (!registered_[static_cast<std::size_t>(cam)]) {
        f.fail_field(b, "a registered camera (camera " + std::to_string(cam) +
                            " is unregistered: all its numbers are 0)");
      }
      const std::uint64_t key = f.to_uint64(b + 1, "a key (feature index)");
      const double x = f.to_finite_double(b + 2, "x");
      const double y = f.to_finite_double(b + 3, "y");
      const image_t image_id = static_cast<image_t>(cam + 1);
      Image& image = scene.images.at(image_id);
      const std::vector<double>& params = scene.cameras.at(image_id).params;
      if (image.points2D.size() >= std::numeric_limits<point2D_t>::max()) {
        f.fail_field(b, "at most 2^32 - 1 observations per image");
      }
      Point2D p;
      p.xy = Eigen::Vector2d(params[1] + x, params[2] - y);  // centred, y up -> COLMAP pixels
      p.point3D_id = id;
      point.track.push_back({image_id, static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p);
      model_.keys[image_id].push_back(key);
    }
    scene.source.points3D.records.push_back({id, first_line, lines_.line_number()});
    scene.points3D.emplace(id, std::move(point));
  }

  std::istream& in_;
  std::string path_;
  const BundlerReadOptions& options_;
  LineReader lines_;
  bool by_index_ = false;
  std::pair<std::uint64_t, std::uint64_t> counts_{0, 0};
  std::vector<bool> registered_;
  BundlerModel model_;
};

}  // namespace

std::vector<BundlerListEntry> read_bundler_list(std::istream& in, const std::string& path) {
  return parse_list(in, path).entries;
}

BundlerModel read_bundler(std::istream& bundle, const std::string& bundle_path, std::istream& list,
                          const std::string& list_path, const BundlerReadOptions& options) {
  ListFile names = parse_list(list, list_path);
  BundlerParser parser(bundle, bundle_path, options);
  return parser.parse(std::move(names), list_path.empty() ? std::string("<list>") : list_path,
                      /*by_index=*/false);
}

BundlerModel read_bundler(std::istream& bundle, const std::string& bundle_path,
                          const std::vector<std::string>& names,
                          const BundlerReadOptions& options) {
  BundlerParser parser(bundle, bundle_path, options);
  ListFile list;
  for (const std::string& name : names) list.entries.push_back({name, {}, 0});
  return parser.parse(std::move(list), std::string(), /*by_index=*/names.empty());
}

BundlerModel read_bundler(const std::filesystem::path& bundle_out,
                          const std::filesystem::path& list_txt,
                          const BundlerReadOptions& options) {
  std::ifstream bundle(bundle_out, std::ios::binary);
  if (!bundle) throw FormatError(bundle_out.string(), "cannot open the file");
  if (list_txt.empty()) return read_bundler(bundle, bundle_out.string(), {}, options);
  std::ifstream list(list_txt, std::ios::binary);
  if (!list) throw FormatError(list_txt.string(), "cannot open the file");
  return read_bundler(bundle, bundle_out.string(), list, list_txt.string(), options);
}

}  // namespace geomloss::sfm
