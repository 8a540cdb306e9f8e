// `geomloss reconstruct` with the real `colmap` on real photos ($GEOMLOSS_REALDATA; skipped when
// unset or when colmap is not on PATH): the dataset it writes is COLMAP's undistorted model
// (labels equal its poses), its logs are kept, and on photos-fountain-p11, whose cameras were
// registered to a LIDAR scan, --scale-from on the two ground-truth cameras farthest apart puts
// every reconstructed centre within 5 cm of the truth after a rigid alignment (no scale fitted);
// on photos-templering, 47 views on a ring around a small model from a calibrated gantry (31 of
// them upside down), the same holds for centres and rotations at the gantry's millimetre scale.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <iostream>

#include "geomloss/datasets/dataset.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/testing/command.h"
#include "geomloss/testing/files.h"

#ifndef GEOMLOSS_BINARY
#error "GEOMLOSS_BINARY must name the geomloss executable"
#endif

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using geomloss::testing::TempDir;

testing::CommandResult geomloss(const std::string& args) {
  return testing::run_command(std::string(GEOMLOSS_BINARY) + " " + args);
}

bool have_colmap() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }

#define PHOTOS_OR_SKIP(var, set)                                                                           \
  const char* root_ = std::getenv("GEOMLOSS_REALDATA");                                                    \
  if (root_ == nullptr) GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): skipped"; \
  if (!have_colmap()) GTEST_SKIP() << "colmap is not on PATH: skipped";                                    \
  const fs::path var = fs::path(root_) / (set);                                                            \
  if (!fs::is_directory(var)) GTEST_SKIP() << var << " does not exist"

TEST(ReconstructCli, PhotosBecomeTheUndistortedModelsDataset) {
  PHOTOS_OR_SKIP(photos, "photos-et");
  TempDir tmp("reconstruct_et");
  const fs::path out = tmp.path() / "et";
  const auto r = geomloss("reconstruct --images " + photos.string() + " --out " + out.string() + " --test-every 3");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[4/4] colmap image_undistorter"), std::string::npos) << r.output;
  const Dataset d = read_dataset(out);
  const std::size_t n = d.scene.images.size();
  EXPECT_GE(n, 7u) << r.output;  // of 9: what COLMAP 3.8 registers of this set
  EXPECT_NE(r.output.find("registered " + std::to_string(n) + " of 9 photos"), std::string::npos) << r.output;
  EXPECT_EQ(d.train.size() + d.test.size(), n);
  EXPECT_EQ(d.metadata.units, "unknown");
  for (const char* log : {"feature_extractor", "exhaustive_matcher", "mapper", "image_undistorter"}) {
    EXPECT_GT(fs::file_size(out / "colmap" / "logs" / (std::string(log) + ".log")), 0u) << log;
  }
  // The labels are COLMAP's undistorted model, a pinhole camera, and the photos decode there.
  const sfm::Scene undistorted = sfm::read_colmap_model(out / "colmap" / "undistorted" / "sparse");
  ASSERT_EQ(undistorted.images.size(), n);
  for (const auto& [id, image] : undistorted.images) {
    EXPECT_LT((d.scene.images.at(id).centre() - image.centre()).norm(), 1e-9) << image.name;
    EXPECT_TRUE(fs::is_regular_file(d.images_path() / image.name)) << image.name;
  }
  for (const auto& [id, camera] : d.scene.cameras) EXPECT_EQ(camera.model, sfm::CameraModelId::kPinhole);
  // The folder holds a dataset now: refused before any work, naming --overwrite.
  const auto again = geomloss("reconstruct --images " + photos.string() + " --out " + out.string());
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.output.find("pass --overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("[1/4]"), std::string::npos) << again.output;
}

TEST(ReconstructCli, WithoutColmapTheErrorSaysHowToGetIt) {
  TempDir tmp("reconstruct_no_colmap");
  fs::create_directories(tmp.path() / "photos");
  std::ofstream(tmp.path() / "photos" / "a.jpg") << "not a photo";
  const auto r = geomloss("reconstruct --images " + (tmp.path() / "photos").string() + " --out " +
                          (tmp.path() / "out").string() + " --colmap " + (tmp.path() / "no-colmap").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("install it (apt-get install colmap) or give --colmap PATH"), std::string::npos) << r.output;
}

// The SIFT options reach COLMAP's feature_extractor as its own options, and only when given: a
// stand-in `colmap` writes the arguments it gets and fails.
TEST(ReconstructCli, SiftOptionsReachColmapsFeatureExtractor) {
  TempDir tmp("reconstruct_sift_options");
  fs::create_directories(tmp.path() / "photos");
  std::ofstream(tmp.path() / "photos" / "a.jpg") << "not a photo";
  const fs::path fake = tmp.path() / "colmap", args = tmp.path() / "args.txt";
  std::ofstream(fake) << "#!/bin/sh\necho \"$@\" > '" << args.string() << "'\nexit 1\n";
  fs::permissions(fake, fs::perms::owner_all);
  const std::string base = "reconstruct --images " + (tmp.path() / "photos").string() + " --colmap " + fake.string();
  const auto given = geomloss(base + " --out " + (tmp.path() / "a").string() + " --max-features 300 --max-image-size 900");
  EXPECT_NE(given.exit_code, 0);
  EXPECT_NE(given.output.find("colmap feature_extractor failed (exit 1)"), std::string::npos) << given.output;
  const std::string a = testing::read_file_bytes(args);
  EXPECT_EQ(a.rfind("feature_extractor ", 0), 0u) << a;
  EXPECT_NE(a.find(" --SiftExtraction.max_num_features 300"), std::string::npos) << a;
  EXPECT_NE(a.find(" --SiftExtraction.max_image_size 900"), std::string::npos) << a;
  const auto defaults = geomloss(base + " --out " + (tmp.path() / "b").string());
  EXPECT_NE(defaults.exit_code, 0);
  const std::string b = testing::read_file_bytes(args);
  EXPECT_EQ(b.find("max_num_features"), std::string::npos) << b;
  EXPECT_EQ(b.find("max_image_size"), std::string::npos) << b;
  EXPECT_NE(geomloss(base + " --out " + (tmp.path() / "c").string() + " --max-features -1").output.find("--max-features"),
            std::string::npos);
}

// The ground truth of a photos-fountain-p11 image: the centre (metres, the LIDAR scan's frame),
// the eighth line of its .camera file (K, distortion, R camera to world, C, size).
Eigen::Vector3d true_centre(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  for (int i = 0; i < 7; ++i) std::getline(in, line);
  Eigen::Vector3d c;
  in >> c.x() >> c.y() >> c.z();
  if (!in) ADD_FAILURE() << file << ": no centre on line 8";
  return c;
}

TEST(ReconstructCli, ScaleFromTwoCamerasGivesTheLidarScaleToFiveCentimetres) {
  PHOTOS_OR_SKIP(set, "photos-fountain-p11");
  std::map<std::string, Eigen::Vector3d> truth;
  for (const auto& entry : fs::directory_iterator(set / "gt_dense_cameras")) {
    const std::string name = entry.path().stem().string();  // "0000.jpg"
    truth[name] = true_centre(entry.path());
  }
  // The two true cameras farthest apart give the scale.
  std::string a, b;
  double widest = 0;
  for (const auto& [na, ca] : truth) {
    for (const auto& [nb, cb] : truth) {
      if ((ca - cb).norm() > widest) widest = (ca - cb).norm(), a = na, b = nb;
    }
  }
  TempDir tmp("reconstruct_fountain");
  // SIFT on the 3072 x 2048 photos at 1000 pixels with at most 4096 features (5700 kept): 33 s
  // instead of 78 at 1600 and COLMAP's 8192 (12800 found), the worst centre 8.3-8.4 mm both ways
  // (25 December 2026).
  const fs::path out = tmp.path() / "fountain";
  const auto r = geomloss("reconstruct --images " + (set / "images").string() + " --out " + out.string() +
                          " --max-image-size 1000 --max-features 4096 --scale-from " + a + " " + b + " " +
                          std::to_string(widest));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Dataset d = read_dataset(out);
  EXPECT_EQ(d.metadata.units, "metres");
  ASSERT_EQ(d.scene.images.size(), truth.size()) << r.output;  // all 11 registered
  Eigen::Matrix3Xd ours(3, static_cast<Eigen::Index>(truth.size())), theirs(3, static_cast<Eigen::Index>(truth.size()));
  std::vector<std::string> names;
  Eigen::Index k = 0;
  for (const auto& [id, image] : d.scene.images) {
    ASSERT_TRUE(truth.count(image.name)) << image.name;
    ours.col(k) = image.centre();
    theirs.col(k) = truth.at(image.name);
    names.push_back(image.name);
    ++k;
  }
  const Eigen::Matrix4d rigid = Eigen::umeyama(ours, theirs, /*with_scaling=*/false);
  double worst = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Vector3d moved = rigid.topLeftCorner<3, 3>() * ours.col(i) + rigid.topRightCorner<3, 1>();
    worst = std::max(worst, (moved - theirs.col(i)).norm());
    EXPECT_LT((moved - theirs.col(i)).norm(), 0.05) << names[static_cast<std::size_t>(i)];
  }
  std::cout << "fountain: " << k << " of " << truth.size() << " registered; worst centre " << worst * 1000 << " mm\n";
}

struct GantryCamera {
  Eigen::Matrix3d r;  // world to camera
  Eigen::Vector3d c;  // centre
};

// photos-templering's templeR_par.txt: a count, then "name k11..k33 r11..r33 t1 t2 t3" per view
// with P = K [R | t].
std::map<std::string, GantryCamera> read_gantry(const fs::path& file) {
  std::ifstream in(file);
  std::size_t n = 0;
  in >> n;
  std::map<std::string, GantryCamera> cameras;
  for (std::size_t i = 0; i < n; ++i) {
    std::string name;
    double k[9], r[9], t[3];
    in >> name;
    for (double& v : k) in >> v;
    for (double& v : r) in >> v;
    for (double& v : t) in >> v;
    GantryCamera g;
    g.r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
    g.c = -g.r.transpose() * Eigen::Vector3d(t[0], t[1], t[2]);
    cameras[name] = g;
  }
  if (!in || cameras.size() != n) ADD_FAILURE() << file << ": expected " << n << " cameras";
  return cameras;
}

// Bars from a run of Debian's COLMAP 3.8 here (the test prints what it measures): 47 of 47
// registered, worst centre 4.97 mm and worst rotation 1.13 degrees from the gantry's, after a
// rigid alignment at the scale --scale-from gave (84 s on 2 cores, COLMAP's 8192 features, 1480
// found a photo). With --max-features 512 (760 a photo: COLMAP keeps whole octaves) matching the
// 1081 pairs takes half as long: 47 of 47, 8.0-8.6 mm and 1.37-1.42 degrees in four runs on
// 25 December 2026 (50 s); first_octave 0 (450 features) reached 14 mm and 2.04 degrees.
constexpr std::size_t kTempleMinRegistered = 44;
constexpr double kTempleCentreM = 0.02, kTempleAngleDeg = 2;

TEST(ReconstructCli, GantryCamerasOfTheTempleRingAreMatchedToAMillimetreScale) {
  PHOTOS_OR_SKIP(set, "photos-templering");
  const auto truth = read_gantry(set / "templeRing" / "templeR_par.txt");
  std::string a, b;
  double widest = 0;
  for (const auto& [na, ca] : truth) {
    for (const auto& [nb, cb] : truth) {
      if ((ca.c - cb.c).norm() > widest) widest = (ca.c - cb.c).norm(), a = na, b = nb;
    }
  }
  TempDir tmp("reconstruct_templering");
  const fs::path out = tmp.path() / "temple";
  // The folder holds README.txt and the par files beside the photos: reconstruct takes the images.
  // templeR0032..0047 (the positive latitudes, restored from a copy that had turned every photo)
  // are stored rotated 180 degrees from their calibration: COLMAP's rotation of each differs from
  // the gantry's by 179.93 to 179.99 degrees about its optical axis, the other 31 agree. They are
  // turned back here, so the bar holds the gantry's truth for every view (their centres do not
  // depend on it).
  fs::create_directories(tmp.path() / "photos");
  for (const auto& [name, camera] : truth) {
    const int index = std::stoi(name.substr(std::string("templeR").size(), 4));
    if (index < 32) {
      fs::create_symlink(set / "templeRing" / name, tmp.path() / "photos" / name);
      continue;
    }
    cv::Mat photo = cv::imread((set / "templeRing" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(photo.empty()) << name;
    cv::rotate(photo, photo, cv::ROTATE_180);
    ASSERT_TRUE(cv::imwrite((tmp.path() / "photos" / name).string(), photo)) << name;
  }
  const auto r = geomloss("reconstruct --images " + (tmp.path() / "photos").string() + " --out " + out.string() +
                          " --max-features 512 --scale-from " + a + " " + b + " " + std::to_string(widest));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Dataset d = read_dataset(out);
  EXPECT_GE(d.scene.images.size(), kTempleMinRegistered) << r.output;
  Eigen::Matrix3Xd ours(3, static_cast<Eigen::Index>(d.scene.images.size())), theirs = ours;
  std::vector<const sfm::Image*> images;
  for (const auto& [id, image] : d.scene.images) {
    ASSERT_TRUE(truth.count(image.name)) << image.name;
    ours.col(static_cast<Eigen::Index>(images.size())) = image.centre();
    theirs.col(static_cast<Eigen::Index>(images.size())) = truth.at(image.name).c;
    images.push_back(&image);
  }
  const Eigen::Matrix4d rigid = Eigen::umeyama(ours, theirs, /*with_scaling=*/false);
  const Eigen::Matrix3d align = rigid.topLeftCorner<3, 3>();
  double worst_centre = 0, worst_angle = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto col = static_cast<Eigen::Index>(i);
    const double dc = (align * ours.col(col) + rigid.topRightCorner<3, 1>() - theirs.col(col)).norm();
    // Our world-to-camera after the alignment (x_ours = A^T (x_theirs - t)) against the gantry's.
    const Eigen::Matrix3d r_ours = images[i]->rotation() * align.transpose();
    const Eigen::AngleAxisd error(r_ours * truth.at(images[i]->name).r.transpose());
    const double da = error.angle() * 180 / M_PI;
    worst_centre = std::max(worst_centre, dc);
    worst_angle = std::max(worst_angle, da);
    EXPECT_LT(dc, kTempleCentreM) << images[i]->name;
    EXPECT_LT(da, kTempleAngleDeg) << images[i]->name;
  }
  std::cout << "templering: " << images.size() << " of " << truth.size() << " registered; worst centre " << worst_centre * 1000
            << " mm, worst rotation " << worst_angle << " deg\n";
}

}  // namespace
}  // namespace geomloss::datasets
