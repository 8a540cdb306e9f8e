// The street is a scene a real SfM pipeline rebuilds, as Cambridge's walks are: the real
// `colmap` 3.8 binary (feature_extractor, exhaustive_matcher, mapper, all on the CPU, COLMAP's
// default options but at most 1024 SIFT features per image) reconstructs 40 renders spread over
// the preset's default training walks, as
// `geomloss synth --preset street --seed S --train 40 --test 0 --width 640 --height 480` writes
// them, registering >= 80 % of them in one model, on scene seeds 1, 2 and 3 (one ctest entry
// each). Registered means in its place too: after a similarity alignment of COLMAP's camera
// centres to ours (Eigen::umeyama) within 2 % of the training cameras' extent of its true
// centre; the median centre error is under 1 % of it, and COLMAP's refined focal length agrees
// with ours. Skips when `colmap` is not on PATH. Labels "colmap;slow" (about a minute per seed
// on 2 cores). GEOMLOSS_KEEP_COLMAP_DIR=1 keeps the working folder (printed) for a look.
//
// Why 1024 features: COLMAP 3.8's CPU matcher builds and searches FLANN trees for every pair
// (perf: 56 % of its time), so matching costs about features x pairs: 41 s of the 60 a seed
// takes alone (the cap keeps whole octaves: about 1400 features an image). COLMAP's matching and
// mapping with 2 threads are not deterministic, so the bar needs margin. Measured on 22 December
// 2026, seeds 1-3 with COLMAP's --random_seed 0-3 (12 runs): 36-39 of 40 placed, median centre
// error 0.11-0.19 % of the extent, focal within 0.4 %. Fewer features lose that margin: with
// first_octave 0 (825 features) seed 3 registered 22; a cap of 512 (730 features, the largest
// scales) 25 on seed 1; on 25 December upright features above a peak threshold of 0.013 (890
// features, matching 28-32 s) placed 36-39 in five runs and then 24 of seed 2, and 0.02 (670)
// registered 15. The default 8192 once put 36 in one model but only 8 in their places (CI, seed 1).
// Matching options do not help: without the cross check (SiftMatching.cross_check 0) matching
// took 79-82 s against 41-45 (every seed placed 37-40: more putative matches to verify), and
// max_num_trials 1000 instead of 10000 40 s against 45 on seed 1 (the FLANN search dominates).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"
#include "geomloss/util/subprocess.h"

namespace gs = geomloss::synthetic;
namespace sfm = geomloss::sfm;
namespace datasets = geomloss::datasets;
namespace fs = std::filesystem;

namespace {

constexpr int kImages = 40;
constexpr int kWidth = 640, kHeight = 480;

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `colmap ARGS` with its output in LOG; the last lines of the log on failure. A matcher that
// printed its closing "Elapsed time:" line and then hangs (COLMAP 3.8 now and then never joins a
// worker thread at its end) is stopped after 30 s, its matches kept, as `geomloss reconstruct`
// does.
void colmap(std::vector<std::string> args, const fs::path& log) {
  setenv("QT_QPA_PLATFORM", "offscreen", 1);
  args.insert(args.begin(), "colmap");
  geomloss::util::ProcessOptions po;
  po.output = log;
  po.null_stdin = true;
  po.search_path = true;
  if (args[1].find("_matcher") != std::string::npos) po.finished_marker = "Elapsed time:";
  const auto t0 = std::chrono::steady_clock::now();
  const geomloss::util::ProcessResult r = geomloss::util::run_process(args, po);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "colmap " << args[1] << ": " << s << " s" << (r.killed_after_finishing ? " (stopped after it finished)" : "")
            << "\n";
  if (!r.killed_after_finishing && r.shell_status() != 0) {
    const std::string text = read_text(log);
    FAIL() << "colmap " << args[1] << " exited with " << r.shell_status() << "\n"
           << text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
  }
}

class SyntheticColmap : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(SyntheticColmap, ColmapRegistersFortySpreadRendersInOneModelAndItsCentresAlignWithOurs) {
  if (!on_path("colmap")) GTEST_SKIP() << "`colmap` is not on PATH: the COLMAP reconstruction test is skipped";
  const std::uint64_t seed = GetParam();
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path dir = fs::temp_directory_path() /
                       ("geomloss_synth_colmap_" + std::to_string(seed) + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  // 40 training frames spread over the default walks (7, 7, 7, 7 along the street, 6 and 6 across).
  gs::PresetOptions po;
  po.seed = seed;
  po.train_frames = kImages;
  po.test_frames = 0;
  const gs::SyntheticDataset ds = gs::make_street(po);

  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(kWidth, kHeight, ds.camera.hfov_deg());  // the preset's lens; all nuisances on
  wo.render.seed = seed;                                                     // as `geomloss synth` sets it
  const auto t_render = std::chrono::steady_clock::now();
  gs::write_synthetic_dataset(dir / "ds", ds, wo);
  std::cout << "rendered " << kImages << " images at " << kWidth << "x" << kHeight << " in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t_render).count() << " s\n";
  const datasets::Dataset ours = datasets::read_dataset(dir / "ds");

  // COLMAP from the images alone; the intrinsics are given as the starting value only (the
  // focal length is refined by the bundle adjustment).
  const fs::path db = dir / "database.db", images = ours.images_path(), sparse = dir / "sparse";
  fs::create_directories(sparse);
  const gs::Camera& cam = wo.camera;
  std::ostringstream params;
  params.precision(17);
  params << cam.fx << "," << cam.fy << "," << cam.cx << "," << cam.cy;
  colmap({"feature_extractor", "--database_path", db.string(), "--image_path", images.string(),
          "--ImageReader.camera_model", "PINHOLE", "--ImageReader.single_camera", "1", "--ImageReader.camera_params",
          params.str(), "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", "2",
          "--SiftExtraction.max_num_features", "1024"},
         dir / "extract.log");
  if (HasFatalFailure()) return;
  colmap({"exhaustive_matcher", "--database_path", db.string(), "--SiftMatching.use_gpu", "0",
          "--SiftMatching.num_threads", "2"},
         dir / "match.log");
  if (HasFatalFailure()) return;
  colmap({"mapper", "--database_path", db.string(), "--image_path", images.string(), "--output_path", sparse.string(),
          "--Mapper.num_threads", "2"},
         dir / "mapper.log");
  if (HasFatalFailure()) return;

  // The largest model COLMAP made.
  sfm::Scene best;
  for (const auto& e : fs::directory_iterator(sparse)) {
    if (!e.is_directory()) continue;
    sfm::Scene s = sfm::read_colmap_model(e.path());
    if (s.images.size() > best.images.size()) best = std::move(s);
  }

  // Centres matched by image name.
  std::map<std::string, Eigen::Vector3d> truth;
  for (const auto& [id, im] : ours.scene.images) truth[im.name] = im.centre();
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(best.images.size())), dst = src;
  Eigen::Index n = 0;
  for (const auto& [id, im] : best.images) {
    const auto it = truth.find(im.name);
    ASSERT_NE(it, truth.end()) << "COLMAP registered an image we did not write: " << im.name;
    src.col(n) = im.centre();
    dst.col(n) = it->second;
    ++n;
  }
  ASSERT_GE(n, 3);
  // The extent of all 40 true training centres: the scale of the tolerances.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& [name, c] : truth) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  const double extent = (hi - lo).norm();
  // Similarity alignment, then again without the gross misfits (beyond 5 % of the extent), so
  // one image COLMAP put in a wrong place does not drag the others off theirs.
  std::vector<double> errors(static_cast<std::size_t>(n));
  const auto align = [&](const std::vector<bool>& use) {
    Eigen::Matrix3Xd a(3, n), b(3, n);
    Eigen::Index m = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!use[static_cast<std::size_t>(i)]) continue;
      a.col(m) = src.col(i);
      b.col(m) = dst.col(i);
      ++m;
    }
    const Eigen::Matrix4d T = Eigen::umeyama(a.leftCols(m), b.leftCols(m), true);
    for (Eigen::Index i = 0; i < n; ++i) {
      errors[static_cast<std::size_t>(i)] = ((T * src.col(i).homogeneous()).hnormalized() - dst.col(i)).norm();
    }
  };
  align(std::vector<bool>(static_cast<std::size_t>(n), true));
  std::vector<bool> fit(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < fit.size(); ++i) fit[i] = errors[i] < 0.05 * extent;
  ASSERT_GE(std::count(fit.begin(), fit.end(), true), 3);
  align(fit);
  // Registered and in its place: within 2 % of the extent of its true centre.
  const auto placed = std::count_if(errors.begin(), errors.end(), [&](double e) { return e < 0.02 * extent; });
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], worst = sorted.back();
  const sfm::Camera& theirs = best.cameras.begin()->second;
  const double focal_error = std::abs(theirs.params[0] / cam.fx - 1);

  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "seed " << seed << ": COLMAP registered " << best.images.size() << "/" << kImages << " images in its largest model, "
            << placed << " within 2 % of the training cameras' extent (" << extent << " m) of their true centres after a similarity alignment; "
            << best.points3D.size() << " points; centre error median " << median << " m (" << 100 * median / extent
            << " %), max " << worst << " m; focal " << theirs.params[0] << " vs " << cam.fx << " (" << 100 * focal_error
            << " %); total " << total_s << " s\n";
  EXPECT_GE(placed, static_cast<std::ptrdiff_t>(0.8 * kImages)) << "at least 80 % registered, each in its place";
  EXPECT_LT(median, 0.01 * extent);
  EXPECT_LT(focal_error, 0.02);

  if (std::getenv("GEOMLOSS_KEEP_COLMAP_DIR") != nullptr) {
    std::cout << "kept " << dir << "\n";
  } else if (!HasFailure()) {
    fs::remove_all(dir);
  }
}

INSTANTIATE_TEST_SUITE_P(SceneSeeds, SyntheticColmap, ::testing::Values(1u, 2u, 3u),
                         [](const ::testing::TestParamInfo<std::uint64_t>& info) {
                           return "seed" + std::to_string(info.param);
                         });

}  // namespace
