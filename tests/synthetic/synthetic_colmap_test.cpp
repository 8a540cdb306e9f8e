// The renders are geometrically real: the real `colmap` 3.8 binary (feature_extractor,
// exhaustive_matcher, mapper, all on the CPU) reconstructs a 40-image walk of the street
// preset written by the dataset writer at 640 x 480, registering >= 80 % of the images; after
// a similarity alignment of COLMAP's camera centres to ours (Eigen::umeyama) they agree to
// within 2 % of the extent of the walk (far tighter than 2 % of the 100 m square), and
// COLMAP's refined focal length agrees with ours. Skips when `colmap` is not on PATH.
// Labels "colmap;slow" (about 2-4 minutes on 2 cores).
// GEOMLOSS_KEEP_COLMAP_DIR=1 keeps the working folder (printed) for a look.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/synthetic/presets.h"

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

// Runs `colmap ARGS` with its output in LOG; the last lines of the log on failure.
void colmap(const std::string& args, const fs::path& log) {
  const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap " + args + " > '" + log.string() + "' 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "colmap " << args.substr(0, args.find(' ')) << ": " << s << " s\n";
  if (rc != 0) {
    const std::string text = read_text(log);
    FAIL() << cmd << " exited with " << rc << "\n" << text.substr(text.size() > 4000 ? text.size() - 4000 : 0);
  }
}

TEST(SyntheticColmap, ColmapReconstructsAStreetWalkAndItsCentresAlignWithOurs) {
  if (!on_path("colmap")) GTEST_SKIP() << "`colmap` is not on PATH: the COLMAP reconstruction test is skipped";
  const auto t_start = std::chrono::steady_clock::now();
  const fs::path dir = fs::temp_directory_path() / ("geomloss_synth_colmap_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);

  // One walk along y = -14.3: 300 frames over its 88 m (about 0.3 m apart); 40 consecutive ones.
  gs::PresetOptions po;
  po.seed = 1;
  po.train_sequences = 1;
  po.train_frames = 300;
  po.test_frames = 0;
  gs::SyntheticDataset ds = gs::make_street(po);
  auto& frames = ds.sequences.at(0).frames;
  ASSERT_EQ(frames.size(), 300u);
  constexpr std::size_t kFirst = 60;
  frames.erase(frames.begin() + kFirst + kImages, frames.end());
  frames.erase(frames.begin(), frames.begin() + kFirst);
  ds.sequences.resize(1);

  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(kWidth, kHeight, 60);  // all nuisances on
  const auto t_render = std::chrono::steady_clock::now();
  gs::write_synthetic_dataset(dir / "ds", ds, wo);
  std::cout << "rendered " << kImages << " images at " << kWidth << "x" << kHeight << " in "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t_render).count() << " s\n";
  const datasets::Dataset ours = datasets::read_dataset(dir / "ds");

  // COLMAP from the images alone; the intrinsics are given as the starting value only (the
  // focal length is refined by the bundle adjustment). 2048 features: with 1024, frames where
  // the panning camera looks along the street registered 40 of 40 in two runs on a quiet
  // machine but 18 of 40 in one CI run beside other tests (COLMAP's mapper is not deterministic);
  // with 2048, 40 of 40 in two runs side by side.
  const fs::path db = dir / "database.db", images = ours.images_path(), sparse = dir / "sparse";
  fs::create_directories(sparse);
  const gs::Camera& cam = wo.camera;
  std::ostringstream params;
  params.precision(17);
  params << cam.fx << "," << cam.fy << "," << cam.cx << "," << cam.cy;
  colmap("feature_extractor --database_path '" + db.string() + "' --image_path '" + images.string() +
             "' --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 --ImageReader.camera_params " +
             params.str() +
             " --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads 2 --SiftExtraction.max_num_features 2048",
         dir / "extract.log");
  if (HasFatalFailure()) return;
  colmap("exhaustive_matcher --database_path '" + db.string() +
             "' --SiftMatching.use_gpu 0 --SiftMatching.num_threads 2",
         dir / "match.log");
  if (HasFatalFailure()) return;
  colmap("mapper --database_path '" + db.string() + "' --image_path '" + images.string() + "' --output_path '" +
             sparse.string() + "' --Mapper.num_threads 2 --Mapper.ba_global_max_num_iterations 30",
         dir / "mapper.log");
  if (HasFatalFailure()) return;

  // The largest model COLMAP made.
  sfm::Scene best;
  for (const auto& e : fs::directory_iterator(sparse)) {
    if (!e.is_directory()) continue;
    sfm::Scene s = sfm::read_colmap_model(e.path());
    if (s.images.size() > best.images.size()) best = std::move(s);
  }
  const double registered = static_cast<double>(best.images.size()) / kImages;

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
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  double worst = 0, sq = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = (T * src.col(i).homogeneous()).hnormalized();
    const double e = (p - dst.col(i)).norm();
    worst = std::max(worst, e);
    sq += e * e;
  }
  const double rms = std::sqrt(sq / static_cast<double>(n));
  Eigen::Vector3d lo = dst.col(0), hi = dst.col(0);
  for (Eigen::Index i = 0; i < n; ++i) {
    lo = lo.cwiseMin(dst.col(i));
    hi = hi.cwiseMax(dst.col(i));
  }
  const double walk_extent = (hi - lo).norm();
  const double scene_extent = (ds.scene.bounds_max() - ds.scene.bounds_min()).norm();
  const sfm::Camera& theirs = best.cameras.begin()->second;
  const double focal_error = std::abs(theirs.params[0] / cam.fx - 1);

  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::cout << "COLMAP registered " << best.images.size() << "/" << kImages << " images (" << 100 * registered
            << " %), " << best.points3D.size() << " points; centre error after similarity alignment: max " << worst
            << " m, rms " << rms << " m = " << 100 * worst / walk_extent << " % of the walk's extent ("
            << walk_extent << " m), " << 100 * worst / scene_extent << " % of the scene's (" << scene_extent
            << " m); focal " << theirs.params[0] << " vs " << cam.fx << " (" << 100 * focal_error
            << " %); total " << total_s << " s\n";
  EXPECT_GE(registered, 0.8);
  EXPECT_LT(worst, 0.02 * walk_extent);
  EXPECT_LT(focal_error, 0.02);

  if (std::getenv("GEOMLOSS_KEEP_COLMAP_DIR") != nullptr) {
    std::cout << "kept " << dir << "\n";
  } else if (!HasFailure()) {
    fs::remove_all(dir);
  }
}

}  // namespace
