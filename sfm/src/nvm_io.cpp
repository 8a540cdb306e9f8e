// VisualSFM NVM_V3 reader. Layout and conversion: nvm_io.h and docs/formats.md.
#include "geomloss/sfm/nvm_io.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <fstream>
#include <istream>
#include <limits>
#include <string_view>

#include "geomloss/sfm/text_io.h"

namespace geomloss::sfm {
namespace {

std::atomic<bool> g_point_fast_path{true};  // set_nvm_point_fast_path

// One camera line, checked (finite numbers, f > 0, a usable q).
struct CameraLine {
  std::string_view name;
  double focal = 0;
  std::array<double, 4> q;  // w, x, y, z (world to camera)
  Eigen::Vector3d centre;
  double r = 0;
};

// One measurement of a point line, checked (camera index in range).
struct Measurement {
  std::uint32_t camera = 0;  // 0-based camera line
  std::uint64_t feature = 0;
  Eigen::Vector2d xy;        // (mx, my) as written
};

// What the parser hands on, record by record, once each record has passed every check: the
// Scene builder of read_nvm, or the counters of compute_nvm_statistics. Both see the same
// parse, so they accept and reject the same files.
class NvmSink {
 public:
  virtual ~NvmSink() = default;
  virtual void begin_model(std::size_t index, std::uint64_t line) = 0;
  virtual void camera(image_t id, const CameraLine& c, std::uint64_t line) = 0;
  virtual void point(point3D_t id, const Eigen::Vector3d& xyz, const std::array<std::uint8_t, 3>& rgb,
                     const std::vector<Measurement>& measurements, std::uint64_t line) = 0;
  virtual void end_model() = 0;
};

// The shortest camera line ("a" and ten 1-character numbers, blank-separated, "\n") and the
// shortest point line ("0 0 0 0 0 0 0\n"): a count is checked against them before the list
// is read, so a header claiming 10^12 records in a small file fails at once.
constexpr std::uint64_t kMinCameraLineBytes = 22;
constexpr std::uint64_t kMinPointLineBytes = 14;

class NvmParser {
 public:
  // Header, end marker and PLY list go to `file` (its models are the sink's business).
  NvmParser(std::istream& in, const std::string& path, NvmFile& file, NvmSink& sink)
      : in_(in), path_(path), lines_(in, path), line_fields_(lines_), file_(file), sink_(sink) {}

  std::size_t models() const { return models_; }

  void parse() {
    read_header();
    for (;;) {
      if (!next_line_skipping(/*comments=*/true)) break;  // COLMAP ends after the last model
      const TextFields f(lines_);
      if (f.size() != 1) {
        f.fail("expected the camera count of model " + std::to_string(models_) +
               " (one integer; 0 ends the models), got " + std::to_string(f.size()) + " fields");
      }
      const std::uint64_t num_cameras = f.to_uint64(0, "the camera count (0 ends the models)");
      if (num_cameras == 0) {
        file_.has_end_marker = true;
        read_ply_section();
        break;
      }
      read_model(num_cameras);
    }
    if (in_.bad()) lines_.fail("read error");
  }

 private:
  // Advances to the next line that is not blank (nor a '#' comment when `comments`).
  bool next_line_skipping(bool comments) {
    while (lines_.next_line()) {
      if (is_blank_line(lines_.line())) continue;
      if (comments && is_comment_line(lines_.line())) continue;
      return true;
    }
    return false;
  }

  [[noreturn]] void fail_at_end(const std::string& expected) const {
    throw FormatError(path_, FormatError::Where::kLine, lines_.line_number() + 1,
                      "expected " + expected + ", but the file ends (truncated file?)");
  }

  void check_count(std::uint64_t count, std::uint64_t min_bytes, const std::string& what) {
    const std::optional<std::uint64_t> left = stream_bytes_left(in_);
    if (!left) return;
    if (count > *left / min_bytes) {
      lines_.fail(what + " count " + std::to_string(count) + " needs at least " +
                  std::to_string(min_bytes) + " bytes per line, but only " +
                  std::to_string(*left) + " bytes are left (at most " +
                  std::to_string(*left / min_bytes) + " lines)");
    }
  }

  void read_header() {
    if (!lines_.next_line()) {
      throw FormatError(path_, FormatError::Where::kLine, 1,
                        "expected the header 'NVM_V3', but the file is empty");
    }
    std::string_view line = lines_.line();
    if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 byte order mark
    const std::string header(trim_blanks(line));
    const TextFields f(lines_);
    std::string_view first = f.size() == 0 ? std::string_view() : f[0];
    if (first.substr(0, 3) == "\xEF\xBB\xBF") first.remove_prefix(3);
    if (first == "NVM_V3_R9T") {
      lines_.fail("NVM_V3_R9T (rotation-matrix cameras) is not supported; expected 'NVM_V3'");
    }
    if (first != "NVM_V3") {
      lines_.fail("expected the header 'NVM_V3' (optionally followed by FixedK fx cx fy cy), got '" +
                  header.substr(0, 60) + "'");
    }
    if (f.size() == 1) return;
    if (f[1] != "FixedK" || (f.size() != 6 && f.size() != 7)) {
      lines_.fail("expected 'NVM_V3' or 'NVM_V3 FixedK fx cx fy cy [r]' on the header line, got '" +
                  header.substr(0, 60) + "'");
    }
    NvmFixedK k;
    k.fx = f.to_finite_double(2, "FixedK fx");
    k.cx = f.to_finite_double(3, "FixedK cx");
    k.fy = f.to_finite_double(4, "FixedK fy");
    k.cy = f.to_finite_double(5, "FixedK cy");
    if (!(k.fx > 0)) f.fail_field(2, "a positive focal length fx");
    if (!(k.fy > 0)) f.fail_field(4, "a positive focal length fy");
    if (f.size() == 7) k.r = f.to_finite_double(6, "FixedK r");
    file_.fixed_k = k;
  }

  void read_model(std::uint64_t num_cameras) {
    const std::size_t model_index = models_;
    const std::string model_name = "model " + std::to_string(model_index);
    check_count(num_cameras, kMinCameraLineBytes, model_name + ": camera");
    if (num_cameras >= kInvalidImageId) {
      lines_.fail(model_name + ": camera count " + std::to_string(num_cameras) +
                  " exceeds the image ids available (below 4294967295)");
    }
    sink_.begin_model(model_index, lines_.line_number());
    observations_.clear();  // not reserved: on a pipe the count is unchecked

    for (std::uint64_t i = 0; i < num_cameras; ++i) {
      if (!next_line_skipping(/*comments=*/false)) {
        fail_at_end("camera line " + std::to_string(i + 1) + " of " + std::to_string(num_cameras) +
                    " of " + model_name + " (name f qw qx qy qz cx cy cz r 0)");
      }
      read_camera(static_cast<image_t>(i + 1));
    }

    if (!next_line_skipping(/*comments=*/true)) {
      fail_at_end("the point count of " + model_name);
    }
    const TextFields f(lines_);
    if (f.size() != 1) {
      f.fail("expected the point count of " + model_name + " (one integer), got " +
             std::to_string(f.size()) + " fields");
    }
    const std::uint64_t num_points = f.to_uint64(0, "the point count");
    if (num_points == kInvalidPoint3DId) f.fail_field(0, "a point count below 2^64 - 1");
    check_count(num_points, kMinPointLineBytes, model_name + ": point");
    for (std::uint64_t j = 0; j < num_points; ++j) {
      if (!next_line_skipping(/*comments=*/false)) {
        fail_at_end("point line " + std::to_string(j + 1) + " of " + std::to_string(num_points) +
                    " of " + model_name + " (x y z r g b n (img feat mx my)*n)");
      }
      read_point(j + 1, num_cameras);
    }
    sink_.end_model();
    ++models_;
  }

  void read_camera(image_t id) {
    static const char* const kLayout = "name f qw qx qy qz cx cy cz r 0";
    line_fields_.reload();
    const TextFields& f = line_fields_;
    if (f.size() < 11) {
      f.fail("expected a camera line (" + std::string(kLayout) + "): at least 11 fields, got " +
             std::to_string(f.size()));
    }
    const std::size_t n0 = f.size() - 10;  // the first of the ten numbers
    const std::string& line = lines_.line();
    std::string_view name(line.data(), static_cast<std::size_t>(f[n0].data() - line.data()));
    if (name.substr(0, 3) == "\xEF\xBB\xBF") name.remove_prefix(3);
    CameraLine c;
    c.name = trim_blanks(name);
    c.focal = f.to_finite_double(n0, "the focal length f");
    if (!(c.focal > 0)) f.fail_field(n0, "a positive focal length f");
    static const char* const kQ[4] = {"qw", "qx", "qy", "qz"};
    for (int i = 0; i < 4; ++i) c.q[i] = f.to_finite_double(n0 + 1 + i, kQ[i]);
    if (!is_usable_quaternion(c.q)) {
      f.fail("quaternion qw qx qy qz is zero, or too small or too large to normalise; expected a rotation");
    }
    static const char* const kC[3] = {"the centre cx", "the centre cy", "the centre cz"};
    for (int i = 0; i < 3; ++i) c.centre[i] = f.to_finite_double(n0 + 5 + i, kC[i]);
    c.r = f.to_finite_double(n0 + 8, "the radial distortion r");
    f.to_finite_double(n0 + 9, "the number 0 that ends a camera line");
    observations_.push_back(0);
    sink_.camera(id, c, lines_.line_number());
  }

  void read_point(point3D_t id, std::uint64_t num_cameras) {
    if (g_point_fast_path.load(std::memory_order_relaxed) && read_point_fast(id, num_cameras)) return;
    static const char* const kLayout = "x y z r g b n (img feat mx my)*n";
    line_fields_.reload();
    const TextFields& f = line_fields_;
    f.expect_at_least(7, kLayout);
    const std::uint64_t n = f.to_uint64(6, "the measurement count n");
    const std::size_t rest = f.size() - 7;
    if (n > rest / 4 || rest != 4 * n) {
      f.fail("expected " + std::string(kLayout) + " with n = " + std::to_string(n) +
             ": 7 + 4n fields, got " + std::to_string(f.size()));
    }
    Eigen::Vector3d xyz;
    static const char* const kX[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) xyz[i] = f.to_finite_double(i, kX[i]);
    std::array<std::uint8_t, 3> rgb;
    static const char* const kRgb[3] = {"r", "g", "b"};
    for (int i = 0; i < 3; ++i) rgb[i] = f.to_uint8(3 + i, kRgb[i]);

    measurements_.resize(static_cast<std::size_t>(n));  // bounded by the fields on the line
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t b = 7 + 4 * m;
      Measurement& meas = measurements_[m];
      const std::uint64_t cam = f.to_uint64(b, "a camera index (img)");
      if (cam >= num_cameras) {
        f.fail_field(b, "a camera index below " + std::to_string(num_cameras) +
                            " (0-based; the model has " + std::to_string(num_cameras) +
                            " cameras)");
      }
      meas.camera = static_cast<std::uint32_t>(cam);
      meas.feature = f.to_uint64(b + 1, "a feature index (feat)");
      meas.xy = Eigen::Vector2d(f.to_finite_double(b + 2, "mx"), f.to_finite_double(b + 3, "my"));
      std::uint64_t& seen = observations_[static_cast<std::size_t>(cam)];
      if (seen >= std::numeric_limits<point2D_t>::max()) {
        f.fail_field(b, "at most 2^32 - 1 observations per image");
      }
      ++seen;
    }
    sink_.point(id, xyz, rgb, measurements_, lines_.line_number());
  }

  // One pass over a point line of plain numbers, without splitting it into fields first (the
  // split and the per-field calls were half of the parse). At the first thing it does not
  // take as it is (an exponent, a '+', too many digits, a value out of range, a field too
  // many or too few) it returns false before anything is handed on, and read_point parses the
  // line field by field, which accepts or rejects it with its own errors.
  bool read_point_fast(point3D_t id, std::uint64_t num_cameras) {
    const std::string& line = lines_.line();
    const char* p = line.data();
    const char* const end = p + line.size();
    auto skip_blanks = [&] {
      while (p != end && (*p == ' ' || *p == '\t')) ++p;
    };
    auto decimal = [&](double* out) {
      skip_blanks();
      p = scan_plain_decimal(p, end, out);
      return p != nullptr;
    };
    auto uint = [&](std::uint64_t* out) {
      skip_blanks();
      p = scan_small_uint(p, end, out);
      return p != nullptr;
    };
    Eigen::Vector3d xyz;
    for (int i = 0; i < 3; ++i) {
      if (!decimal(&xyz[i])) return false;
    }
    std::array<std::uint8_t, 3> rgb;
    for (int i = 0; i < 3; ++i) {
      std::uint64_t v = 0;
      if (!uint(&v) || v > 255) return false;
      rgb[i] = static_cast<std::uint8_t>(v);
    }
    std::uint64_t n = 0;
    if (!uint(&n) || n > line.size() / 8) return false;  // a measurement takes >= 8 characters
    measurements_.resize(static_cast<std::size_t>(n));
    for (Measurement& m : measurements_) {
      std::uint64_t camera = 0;
      if (!uint(&camera) || camera >= num_cameras || !uint(&m.feature) || !decimal(&m.xy.x()) || !decimal(&m.xy.y())) {
        return false;
      }
      m.camera = static_cast<std::uint32_t>(camera);
    }
    skip_blanks();
    if (p != end) return false;
    for (std::size_t k = 0; k < measurements_.size(); ++k) {
      std::uint64_t& seen = observations_[measurements_[k].camera];
      if (seen >= std::numeric_limits<point2D_t>::max()) {  // undo; the slow path names it
        for (std::size_t j = 0; j < k; ++j) --observations_[measurements_[j].camera];
        return false;
      }
      ++seen;
    }
    sink_.point(id, xyz, rgb, measurements_, lines_.line_number());
    return true;
  }

  // After the "0" that ends the models: '#' comments, then "K i1 .. iK" (model indices).
  void read_ply_section() {
    if (!next_line_skipping(/*comments=*/true)) return;
    const TextFields f(lines_);
    const std::uint64_t k = f.to_uint64(0, "the number of PLY files");
    if (k != f.size() - 1) {
      f.fail("expected the PLY list 'K i1 .. iK' with K = " + std::to_string(k) + ": " +
             std::to_string(k + 1) + " fields, got " + std::to_string(f.size()));
    }
    for (std::size_t i = 1; i < f.size(); ++i) {
      const std::uint64_t m = f.to_uint64(i, "a model index");
      if (m >= models_) {
        f.fail_field(i, "a model index below " + std::to_string(models_) +
                            " (the file has " + std::to_string(models_) + " models)");
      }
      file_.ply_models.push_back(static_cast<std::size_t>(m));
    }
    if (next_line_skipping(/*comments=*/true)) {
      lines_.fail("expected the end of the file after the PLY list, got more data");
    }
  }

  std::istream& in_;
  std::string path_;
  LineReader lines_;
  TextFields line_fields_;  // the fields of camera and point lines, storage reused
  NvmFile& file_;
  NvmSink& sink_;
  std::size_t models_ = 0;                   // models read so far
  std::vector<std::uint64_t> observations_;  // per camera line of the current model
  std::vector<Measurement> measurements_;    // of the current point line, storage reused
};

// read_nvm's sink: each model becomes a Scene in COLMAP's conventions (nvm_io.h).
class SceneBuilder final : public NvmSink {
 public:
  SceneBuilder(NvmFile& file, const std::string& path, const NvmReadOptions& options)
      : file_(file), path_(path), options_(options) {}

  void begin_model(std::size_t, std::uint64_t line) override {
    model_ = NvmModel();
    model_.line = line;
    Scene& scene = model_.scene;
    scene.source.cameras.path = scene.source.images.path = scene.source.points3D.path = path_;
    cameras_.clear();
  }

  void camera(image_t id, const CameraLine& c, std::uint64_t here) override {
    Image image;
    image.id = id;
    image.camera_id = id;
    image.name = std::string(c.name);
    image.q = c.q;
    image.set_centre(c.centre);

    Camera camera;
    camera.id = id;
    const auto size = options_.image_sizes.find(image.name);
    if (size != options_.image_sizes.end()) {
      camera.width = size->second.first;
      camera.height = size->second.second;
    }
    double cx = 0, cy = 0;
    if (file_.fixed_k) {
      cx = file_.fixed_k->cx;
      cy = file_.fixed_k->cy;
    } else if (size != options_.image_sizes.end()) {
      cx = 0.5 * static_cast<double>(camera.width);
      cy = 0.5 * static_cast<double>(camera.height);
    } else {
      model_.images_without_principal_point.push_back(id);
    }
    const double k = -c.r;
    if (file_.fixed_k && file_.fixed_k->fx != file_.fixed_k->fy) {
      camera.model = CameraModelId::kOpenCV;
      camera.params = {file_.fixed_k->fx, file_.fixed_k->fy, cx, cy, k, 0, 0, 0};
    } else {
      camera.model = CameraModelId::kSimpleRadial;
      camera.params = {file_.fixed_k ? file_.fixed_k->fx : c.focal, cx, cy, k};
    }

    Scene& scene = model_.scene;
    scene.source.cameras.records.push_back({id, here, here});
    scene.source.images.records.push_back({id, here, here});
    // Ids are 1, 2, ...: each record goes at the end of its map.
    scene.cameras.emplace_hint(scene.cameras.end(), id, std::move(camera));
    Image& stored = scene.images.emplace_hint(scene.images.end(), id, std::move(image))->second;
    std::vector<std::uint64_t>& features =
        model_.feature_indices.emplace_hint(model_.feature_indices.end(), id,
                                            std::vector<std::uint64_t>())->second;
    cameras_.push_back({&stored, &features, Eigen::Vector2d(cx, cy)});
  }

  void point(point3D_t id, const Eigen::Vector3d& xyz, const std::array<std::uint8_t, 3>& rgb,
             const std::vector<Measurement>& measurements, std::uint64_t here) override {
    Point3D point;
    point.id = id;
    point.xyz = xyz;
    for (int i = 0; i < 3; ++i) point.rgb[i] = rgb[i];
    point.error = -1;
    point.track.reserve(measurements.size());
    const bool relative = options_.measurement_origin == NvmMeasurementOrigin::kPrincipalPoint;
    for (const Measurement& m : measurements) {
      const CameraEntry& camera = cameras_[m.camera];
      Image& image = *camera.image;
      Point2D p;
      p.xy = relative ? Eigen::Vector2d(m.xy + camera.principal_point) : m.xy;
      p.point3D_id = id;
      point.track.push_back({static_cast<image_t>(m.camera + 1), static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p);
      camera.features->push_back(m.feature);
    }
    Scene& scene = model_.scene;
    scene.source.points3D.records.push_back({id, here, here});
    scene.points3D.emplace_hint(scene.points3D.end(), id, std::move(point));  // ids ascend
  }

  void end_model() override { file_.models.push_back(std::move(model_)); }

 private:
  NvmFile& file_;
  const std::string& path_;
  const NvmReadOptions& options_;
  NvmModel model_;
  // The camera lines of the model being read, by 0-based index: a point's measurements
  // reach their image through this table rather than through three std::map lookups each.
  struct CameraEntry {
    Image* image;                          // in model_.scene.images (map nodes do not move)
    std::vector<std::uint64_t>* features;  // in model_.feature_indices
    Eigen::Vector2d principal_point;
  };
  std::vector<CameraEntry> cameras_;
};

// compute_nvm_statistics' sink: compute_statistics' numbers for one model, from counters.
class StatisticsCounter final : public NvmSink {
 public:
  explicit StatisticsCounter(std::size_t wanted) : wanted_(wanted) {}

  void begin_model(std::size_t index, std::uint64_t) override { active_ = index == wanted_; }

  void camera(image_t, const CameraLine& c, std::uint64_t) override {
    if (!active_) return;
    // The centre as a Scene gives it back (through t = -R c), to the last bit.
    Image image;
    image.q = c.q;
    image.set_centre(c.centre);
    s_.centre_extent.add(image.centre());
    visible_.push_back(0);
  }

  void point(point3D_t, const Eigen::Vector3d& xyz, const std::array<std::uint8_t, 3>&,
             const std::vector<Measurement>& measurements, std::uint64_t) override {
    if (!active_) return;
    ++s_.points;
    s_.point_extent.add(xyz);
    track_sum_ += measurements.size();
    for (const Measurement& m : measurements) ++visible_[m.camera];
  }

  void end_model() override {
    if (!active_) return;
    found_ = true;
    s_.cameras = s_.images = s_.registered_images = visible_.size();
    for (const std::size_t n : visible_) s_.observations += n;
    // NVM points have no error (-1): no error sum, the mean stays 0.
    finish_statistics(s_, track_sum_, 0, 0, std::move(visible_));
    active_ = false;
  }

  bool found() const { return found_; }
  const SceneStatistics& statistics() const { return s_; }

 private:
  std::size_t wanted_;
  bool active_ = false;
  bool found_ = false;
  SceneStatistics s_;
  std::size_t track_sum_ = 0;
  std::vector<std::size_t> visible_;  // observations per camera line
};

}  // namespace

void set_nvm_point_fast_path(bool enabled) { g_point_fast_path = enabled; }

std::optional<std::size_t> NvmFile::largest_model() const {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (!best || models[i].scene.images.size() > models[*best].scene.images.size()) best = i;
  }
  return best;
}

NvmFile read_nvm(std::istream& in, const std::string& path, const NvmReadOptions& options) {
  NvmFile file;
  SceneBuilder builder(file, path, options);
  NvmParser(in, path, file, builder).parse();
  return file;
}

NvmFile read_nvm(const std::filesystem::path& path, const NvmReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path.string(), "cannot open the file");
  return read_nvm(in, path.string(), options);
}

namespace {
[[noreturn]] void fail_no_model(const std::string& path, std::size_t models, std::size_t index) {
  throw FormatError(path, "has " + std::to_string(models) + " models; model " + std::to_string(index) +
                              " was asked for");
}
}  // namespace

NvmModel read_nvm_model(const std::filesystem::path& path, const NvmReadOptions& options,
                        std::size_t index) {
  NvmFile file = read_nvm(path, options);
  if (index >= file.models.size()) fail_no_model(path.string(), file.models.size(), index);
  return std::move(file.models[index]);
}

SceneStatistics compute_nvm_statistics(std::istream& in, const std::string& path, std::size_t index) {
  NvmFile file;  // header and PLY list only: no model is kept
  StatisticsCounter counter(index);
  NvmParser parser(in, path, file, counter);
  parser.parse();
  if (!counter.found()) fail_no_model(path, parser.models(), index);
  return counter.statistics();
}

SceneStatistics compute_nvm_statistics(const std::filesystem::path& path, std::size_t index) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path.string(), "cannot open the file");
  return compute_nvm_statistics(in, path.string(), index);
}

}  // namespace geomloss::sfm
