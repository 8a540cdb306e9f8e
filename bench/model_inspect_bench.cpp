// `geomloss inspect` against `colmap model_analyzer` on a Cambridge-sized model: 8,000 images, 2,000,000 points, 10,000,000 observations, written once as a
// COLMAP binary model (sfm::write_colmap_model) and as an NVM file of the same model (a small
// writer below; sfm/ has no NVM writer), into a temporary folder under $TMPDIR (/tmp) that
// is removed at the end.
//
//   model_inspect_bench [--benchmark_filter=...]
//
// Cases, in this order:
//   BM_GeomlossInspectBin    `geomloss inspect DIR` (a child process; wall time, child peak RSS)
//   BM_ColmapModelAnalyzer   `colmap model_analyzer --path DIR` (QT_QPA_PLATFORM=offscreen)
//   BM_GeomlossInspectNvm    `geomloss inspect FILE.nvm`; bytes_per_second = the NVM file size
//   BM_ReadColmapBinary      sfm::read_colmap_model in this process; bytes = the three .bin files
//   BM_ReadNvm               sfm::read_nvm in this process; bytes = the NVM file
// then a summary: times, peak memory, colmap/geomloss ratios (target: >= 3x faster, less peak
// memory) and NVM MB/s (target: >= 300 MB/s, for the parse: `geomloss inspect FILE.nvm`, which
// streams; read_nvm also stores every observation in a Scene and is shown beside it).
//
// Peak memory is the child's ru_maxrss from wait4(). Linux carries the forking process's
// high-water RSS into a child's ru_maxrss, so this process stays small until every child has
// run: the model is generated in a forked child, and the in-process cases come last.
//
// Environment: GEOMLOSS_INSPECT_BENCH_SCALE (default 1: multiplies images, points and
// observations, e.g. 0.05 for a quick run or for callgrind), GEOMLOSS_INSPECT_BENCH_KEEP=1
// (keep the folder and print its path), GEOMLOSS_COLMAP (the colmap executable; default
// `colmap` on PATH), TMPDIR.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/scene.h"

namespace fs = std::filesystem;
namespace sfm = geomloss::sfm;

namespace {

// ---- configuration ----------------------------------------------------------------------

struct Sizes {
  std::size_t images = 8000;
  std::size_t points = 2000000;
  std::size_t observations = 10000000;  // exactly; mean track length 5
};

double scale() {
  const char* s = std::getenv("GEOMLOSS_INSPECT_BENCH_SCALE");
  if (s == nullptr || *s == '\0') return 1.0;
  const double v = std::atof(s);
  return v > 0 ? v : 1.0;
}

Sizes sizes() {
  Sizes s;
  const double k = scale();
  s.images = std::max<std::size_t>(16, static_cast<std::size_t>(std::llround(8000 * k)));
  s.points = std::max<std::size_t>(100, static_cast<std::size_t>(std::llround(2000000 * k)));
  s.observations = 5 * s.points;
  return s;
}

std::string colmap_executable() {
  const char* c = std::getenv("GEOMLOSS_COLMAP");
  return (c != nullptr && *c != '\0') ? c : "colmap";
}

// ---- the model ----------------------------------------------------------------------------

// A street-side capture: 8,000 frames along a 4 km path (0.5 m apart, gently curving,
// camera height varying), in 8 sequences of 1,000 frames, 4 PINHOLE cameras of 1920 x 1080
// (one per pair of sequences), looking sideways (+z) at facade points 8-25 m away, with small
// random yaw/pitch/roll. A point is seen by 2-8 (mean 5) frames around the one opposite it,
// 1-3 frames apart; its observations are its projections plus 0.3 px noise, appended to each
// image in point order. Deterministic (fixed seed).
sfm::Scene make_model(const Sizes& n) {
  std::mt19937_64 rng(20170721);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.3);
  sfm::Scene scene;
  const int num_cameras = 4;
  for (int c = 1; c <= num_cameras; ++c) {
    sfm::Camera cam;
    cam.id = static_cast<sfm::camera_t>(c);
    cam.model = sfm::CameraModelId::kPinhole;
    cam.width = 1920;
    cam.height = 1080;
    const double f = 1650 + 30 * c;
    cam.params = {f, f, 960 + 2.5 * c, 540 - 1.5 * c};
    scene.cameras.emplace(cam.id, cam);
  }
  const double spacing = 0.5;
  std::vector<Eigen::Matrix3d> rotations(n.images);
  std::vector<Eigen::Vector3d> centres(n.images);
  const std::size_t per_sequence = std::max<std::size_t>(1, n.images / 8);
  for (std::size_t j = 0; j < n.images; ++j) {
    sfm::Image im;
    im.id = static_cast<sfm::image_t>(j + 1);
    const std::size_t seq = j / per_sequence;
    im.camera_id = static_cast<sfm::camera_t>(1 + (seq / 2) % num_cameras);
    char name[64];
    std::snprintf(name, sizeof name, "seq%zu/frame%05zu.png", seq + 1, j % per_sequence + 1);
    im.name = name;
    const double s = static_cast<double>(j);
    const Eigen::Vector3d c(spacing * s, 1.5 * std::sin(s / 400.0) + 0.05 * (unit(rng) - 0.5),
                            0.3 * std::sin(s / 90.0));
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(0.04 * (unit(rng) - 0.5), Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(0.10 * (unit(rng) - 0.5) + 0.05 * std::sin(s / 300.0),
                           Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.02 * (unit(rng) - 0.5), Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    Eigen::Quaterniond q(R);
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    im.q = {q.w(), q.x(), q.y(), q.z()};
    im.set_centre(c);
    rotations[j] = im.rotation();
    centres[j] = c;
    scene.images.emplace(im.id, std::move(im));
  }

  // Track lengths 2..8, adjusted so that they add up to n.observations exactly.
  std::vector<std::uint8_t> length(n.points);
  std::uniform_int_distribution<int> len_dist(2, 8);
  std::int64_t total = 0;
  for (auto& l : length) {
    l = static_cast<std::uint8_t>(len_dist(rng));
    total += l;
  }
  std::uniform_int_distribution<std::size_t> pick(0, n.points - 1);
  while (total != static_cast<std::int64_t>(n.observations)) {
    std::uint8_t& l = length[pick(rng)];
    if (total < static_cast<std::int64_t>(n.observations) && l < 8) {
      ++l;
      ++total;
    } else if (total > static_cast<std::int64_t>(n.observations) && l > 2) {
      --l;
      --total;
    }
  }

  std::vector<sfm::Image*> by_index(n.images);
  for (auto& [id, im] : scene.images) by_index[id - 1] = &im;
  const double x_max = spacing * static_cast<double>(n.images - 1);
  for (std::size_t i = 0; i < n.points; ++i) {
    sfm::Point3D pt;
    pt.id = static_cast<sfm::point3D_t>(i + 1);
    pt.xyz = Eigen::Vector3d(-2 + (x_max + 4) * unit(rng), -4 + 9 * unit(rng), 8 + 17 * unit(rng));
    for (auto& c : pt.rgb) c = static_cast<std::uint8_t>(rng() & 0xff);
    pt.error = 0.3 + 2.2 * unit(rng);
    const int L = length[i];
    const int stride = 1 + static_cast<int>(rng() % 3);
    const std::int64_t home = std::llround(pt.xyz.x() / spacing);
    std::int64_t first = home - (L / 2) * stride;
    const std::int64_t span = static_cast<std::int64_t>(L - 1) * stride;
    first = std::clamp<std::int64_t>(first, 0, static_cast<std::int64_t>(n.images) - 1 - span);
    pt.track.reserve(static_cast<std::size_t>(L));
    for (int k = 0; k < L; ++k) {
      const std::size_t j = static_cast<std::size_t>(first + k * stride);
      sfm::Image& im = *by_index[j];
      const sfm::Camera& cam = scene.cameras.at(im.camera_id);
      const Eigen::Vector3d p = rotations[j] * (pt.xyz - centres[j]);
      const double z = std::max(p.z(), 0.5);
      sfm::Point2D obs;
      obs.xy = Eigen::Vector2d(cam.params[0] * p.x() / z + cam.params[2] + noise(rng),
                               cam.params[1] * p.y() / z + cam.params[3] + noise(rng));
      obs.point3D_id = pt.id;
      pt.track.push_back({im.id, static_cast<sfm::point2D_t>(im.points2D.size())});
      im.points2D.push_back(obs);
    }
    scene.points3D.emplace(pt.id, std::move(pt));
  }
  return scene;
}

// ---- a minimal NVM_V3 writer (measurements relative to the principal point) --------------

class TextOut {
 public:
  explicit TextOut(const fs::path& path) : out_(path, std::ios::binary | std::ios::trunc) {
    buf_.reserve(1 << 20);
  }
  void str(std::string_view s) { buf_.append(s); maybe_flush(); }
  void ch(char c) { buf_.push_back(c); }
  void u(std::uint64_t v) {
    char b[24];
    buf_.append(b, static_cast<std::size_t>(std::to_chars(b, b + sizeof b, v).ptr - b));
  }
  // "%.Ng" as an ostream with precision N writes it (VisualSFM writes 6-10 digits).
  void g(double v, int digits) {
    char b[64];
    const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, digits);
    buf_.append(b, static_cast<std::size_t>(r.ptr - b));
  }
  void close() {
    flush();
    out_.close();
    if (!out_) throw std::runtime_error("NVM write failed");
  }

 private:
  void maybe_flush() {
    if (buf_.size() > (1 << 20)) flush();
  }
  void flush() {
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
  }
  std::ofstream out_;
  std::string buf_;
};

void write_nvm(const sfm::Scene& scene, const fs::path& path) {
  TextOut out(path);
  out.str("NVM_V3\n\n");
  out.u(scene.images.size());
  out.ch('\n');
  std::map<sfm::image_t, std::uint64_t> index;  // image id -> 0-based camera line
  for (const auto& [id, im] : scene.images) {
    const sfm::Camera& cam = scene.cameras.at(im.camera_id);
    index[id] = index.size();
    out.str(im.name);
    out.ch(' ');
    out.g(cam.params[0], 10);
    for (double v : im.q) {
      out.ch(' ');
      out.g(v, 10);
    }
    const Eigen::Vector3d c = im.centre();
    for (int k = 0; k < 3; ++k) {
      out.ch(' ');
      out.g(c[k], 10);
    }
    out.str(" 0 0\n");
  }
  out.ch('\n');
  out.u(scene.points3D.size());
  out.ch('\n');
  for (const auto& [id, pt] : scene.points3D) {
    for (int k = 0; k < 3; ++k) {
      out.g(pt.xyz[k], 9);
      out.ch(' ');
    }
    for (int k = 0; k < 3; ++k) {
      out.u(pt.rgb[k]);
      out.ch(' ');
    }
    out.u(pt.track.size());
    for (const sfm::TrackElement& el : pt.track) {
      const sfm::Image& im = scene.images.at(el.image_id);
      const sfm::Camera& cam = scene.cameras.at(im.camera_id);
      const Eigen::Vector2d& xy = im.points2D[el.point2D_idx].xy;
      out.ch(' ');
      out.u(index.at(el.image_id));
      out.ch(' ');
      out.u(el.point2D_idx);
      out.ch(' ');
      out.g(xy.x() - cam.params[2], 6);
      out.ch(' ');
      out.g(xy.y() - cam.params[3], 6);
    }
    out.str("\n");
  }
  out.str("\n0\n");
  out.close();
}

// ---- the files, generated once ----------------------------------------------------------

struct Files {
  fs::path dir;       // the temporary folder
  fs::path model;     // dir/model (cameras.bin, images.bin, points3D.bin)
  fs::path nvm;       // dir/model.nvm
  std::uint64_t bin_bytes = 0;
  std::uint64_t nvm_bytes = 0;
  Sizes sizes;
  double generate_seconds = 0;
};

Files* g_files = nullptr;

std::uint64_t size_of(const fs::path& p) { return static_cast<std::uint64_t>(fs::file_size(p)); }

// Generates the model in a forked child (so this process stays small; see the top).
Files make_files() {
  Files f;
  f.sizes = sizes();
  const char* tmp = std::getenv("TMPDIR");
  std::string templ = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                      "/geomloss-inspect-bench-XXXXXX";
  if (mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  f.dir = templ;
  f.model = f.dir / "model";
  f.nvm = f.dir / "model.nvm";
  const auto t0 = std::chrono::steady_clock::now();
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    try {
      const sfm::Scene scene = make_model(f.sizes);
      sfm::write_colmap_model(scene, f.model, sfm::ColmapFormat::kBinary);
      write_nvm(scene, f.nvm);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "model generation failed: %s\n", e.what());
      _exit(1);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove_all(f.dir);
    throw std::runtime_error("model generation failed");
  }
  f.generate_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const char* part : {"cameras.bin", "images.bin", "points3D.bin"}) {
    f.bin_bytes += size_of(f.model / part);
  }
  f.nvm_bytes = size_of(f.nvm);
  return f;
}

// ---- children ---------------------------------------------------------------------------

struct ChildRun {
  double seconds = 0;
  double peak_mb = 0;  // ru_maxrss
  bool ok = false;
  std::string output;  // stdout + stderr
};

ChildRun run_child(const std::vector<std::string>& args, const fs::path& output_file) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) return {};
  if (pid == 0) {
    const int fd = open(output_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    setenv("QT_QPA_PLATFORM", "offscreen", 1);
    execvp(argv[0], argv.data());
    std::perror("execvp");
    _exit(127);
  }
  int status = 0;
  struct rusage ru {};
  wait4(pid, &status, 0, &ru);
  ChildRun r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  std::ifstream in(output_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

// The value after "label" on its line, e.g. line_value(out, "Points:") -> "2000000".
std::string line_value(const std::string& text, const std::string& label) {
  const std::size_t at = text.find(label);
  if (at == std::string::npos) return "?";
  std::size_t b = at + label.size();
  while (b < text.size() && text[b] == ' ') ++b;
  std::size_t e = text.find('\n', b);
  return text.substr(b, e == std::string::npos ? std::string::npos : e - b);
}

struct Result {
  double seconds = 0;  // mean over iterations
  double peak_mb = 0;  // max over iterations
  std::string output;
  bool ran = false;
};
std::map<std::string, Result> g_results;

void run_child_case(benchmark::State& state, const std::string& key,
                    const std::vector<std::string>& args, std::uint64_t bytes) {
  if (g_files == nullptr) {
    state.SkipWithError("no model files");
    return;
  }
  Result res;
  double total = 0;
  int n = 0;
  for (auto _ : state) {
    const ChildRun r = run_child(args, g_files->dir / (key + ".out"));
    if (!r.ok) {
      state.SkipWithError((args[0] + " failed: " + r.output.substr(0, 300)).c_str());
      break;
    }
    state.SetIterationTime(r.seconds);
    total += r.seconds;
    ++n;
    res.peak_mb = std::max(res.peak_mb, r.peak_mb);
    res.output = r.output;
  }
  if (n == 0) return;
  res.seconds = total / n;
  res.ran = true;
  state.counters["peak_rss_MB"] = res.peak_mb;
  if (bytes > 0) state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
  g_results[key] = res;
}

void BM_GeomlossInspectBin(benchmark::State& state) {
  run_child_case(state, "geomloss_bin", {GEOMLOSS_BINARY, "inspect", g_files ? g_files->model.string() : ""},
                 0);
}
BENCHMARK(BM_GeomlossInspectBin)->UseManualTime()->Iterations(2)->Unit(benchmark::kMillisecond);

void BM_ColmapModelAnalyzer(benchmark::State& state) {
  run_child_case(state, "colmap",
                 {colmap_executable(), "model_analyzer", "--path", g_files ? g_files->model.string() : ""}, 0);
}
BENCHMARK(BM_ColmapModelAnalyzer)->UseManualTime()->Iterations(2)->Unit(benchmark::kMillisecond);

void BM_GeomlossInspectNvm(benchmark::State& state) {
  run_child_case(state, "geomloss_nvm", {GEOMLOSS_BINARY, "inspect", g_files ? g_files->nvm.string() : ""},
                 g_files ? g_files->nvm_bytes : 0);
}
BENCHMARK(BM_GeomlossInspectNvm)->UseManualTime()->Iterations(2)->Unit(benchmark::kMillisecond);

// ---- in-process readers (last: they raise this process's RSS) -----------------------------

void BM_ReadColmapBinary(benchmark::State& state) {
  if (g_files == nullptr) return state.SkipWithError("no model files");
  double total = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sfm::Scene scene = sfm::read_colmap_model(g_files->model, sfm::ColmapFormat::kBinary);
    benchmark::DoNotOptimize(scene.points3D.size());
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.PauseTiming();
    { sfm::Scene gone = std::move(scene); }  // freeing is not reading
    state.ResumeTiming();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(g_files->bin_bytes) * state.iterations());
  g_results["read_bin"] = {total / static_cast<double>(state.iterations()), 0, "", true};
}
BENCHMARK(BM_ReadColmapBinary)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadNvm(benchmark::State& state) {
  if (g_files == nullptr) return state.SkipWithError("no model files");
  double total = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sfm::NvmFile file = sfm::read_nvm(g_files->nvm);
    benchmark::DoNotOptimize(file.models.size());
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.PauseTiming();
    { sfm::NvmFile gone = std::move(file); }
    state.ResumeTiming();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(g_files->nvm_bytes) * state.iterations());
  g_results["read_nvm"] = {total / static_cast<double>(state.iterations()), 0, "", true};
}
BENCHMARK(BM_ReadNvm)->Iterations(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---- summary ------------------------------------------------------------------------------

void print_summary(const Files& f) {
  const double mb = 1e6;
  std::printf("\n== model_inspect_bench summary ==\n");
  std::printf("model: %zu images, %zu points, %zu observations (4 PINHOLE cameras); generated in %.1f s\n",
              f.sizes.images, f.sizes.points, f.sizes.observations, f.generate_seconds);
  std::printf("files: COLMAP binary %.1f MB, NVM %.1f MB (%s)\n", f.bin_bytes / mb, f.nvm_bytes / mb,
              f.dir.c_str());
  auto get = [](const char* k) -> const Result* {
    const auto it = g_results.find(k);
    return it == g_results.end() || !it->second.ran ? nullptr : &it->second;
  };
  const Result* ours = get("geomloss_bin");
  const Result* colmap = get("colmap");
  const Result* nvm = get("geomloss_nvm");
  const Result* read_bin = get("read_bin");
  const Result* read_nvm = get("read_nvm");
  if (ours) std::printf("geomloss inspect (binary):   %7.3f s  peak %7.1f MB\n", ours->seconds, ours->peak_mb);
  if (colmap) std::printf("colmap model_analyzer:       %7.3f s  peak %7.1f MB\n", colmap->seconds, colmap->peak_mb);
  if (nvm) {
    const double rate = f.nvm_bytes / mb / nvm->seconds;
    std::printf("geomloss inspect (NVM):      %7.3f s  peak %7.1f MB  %.0f MB/s end to end, process start "
                "included (target >= 300 MB/s: %s)\n",
                nvm->seconds, nvm->peak_mb, rate, rate >= 300 ? "met" : "NOT met");
  }
  if (read_bin) {
    std::printf("read_colmap_model (in-process): %7.3f s  %.0f MB/s\n", read_bin->seconds,
                f.bin_bytes / mb / read_bin->seconds);
  }
  if (read_nvm) {
    std::printf("read_nvm (in-process):          %7.3f s  %.0f MB/s (the same parse, building the whole Scene)\n",
                read_nvm->seconds, f.nvm_bytes / mb / read_nvm->seconds);
  }
  if (ours && colmap) {
    const double speed = colmap->seconds / ours->seconds;
    const double memory = colmap->peak_mb / ours->peak_mb;
    std::printf("ratio time colmap/geomloss:  %.2fx (target >= 3x: %s)\n", speed,
                speed >= 3 ? "met" : "NOT met");
    std::printf("ratio peak colmap/geomloss:  %.2fx (target > 1x: %s)\n", memory,
                memory > 1 ? "met" : "NOT met");
    for (const char* label : {"Cameras:", "Images:", "Registered images:", "Points:", "Observations:",
                              "Mean track length:", "Mean observations per image:",
                              "Mean reprojection error:"}) {
      const std::string a = line_value(ours->output, label), b = line_value(colmap->output, label);
      if (a != b) std::printf("  differs: %s geomloss '%s', colmap '%s'\n", label, a.c_str(), b.c_str());
    }
    std::printf("  geomloss: Points %s, Observations %s; colmap: Points %s, Observations %s\n",
                line_value(ours->output, "Points:").c_str(),
                line_value(ours->output, "Observations:").c_str(),
                line_value(colmap->output, "Points:").c_str(),
                line_value(colmap->output, "Observations:").c_str());
  }
  if (nvm) {
    std::printf("  geomloss (NVM): Points %s, Observations %s\n", line_value(nvm->output, "Points:").c_str(),
                line_value(nvm->output, "Observations:").c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Files files;
  try {
    files = make_files();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "model_inspect_bench: %s\n", e.what());
    return 1;
  }
  g_files = &files;
  std::printf("model written to %s in %.1f s (binary %.1f MB, NVM %.1f MB)\n", files.dir.c_str(),
              files.generate_seconds, files.bin_bytes / 1e6, files.nvm_bytes / 1e6);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_summary(files);
  const char* keep = std::getenv("GEOMLOSS_INSPECT_BENCH_KEEP");
  if (keep != nullptr && std::string(keep) == "1") {
    std::printf("kept %s\n", files.dir.c_str());
  } else {
    std::error_code ec;
    fs::remove_all(files.dir, ec);
  }
  return 0;
}
