// 7-Scenes (seven_scenes.h) on a tiny fake scene made here: 2 sequences x 3 frames of
// 64 x 48 looking at the plane Z = 2.025 m, with exact depth maps, an occluder, invalid depth
// and known poses. Checks poses, splits, back-projected geometry and visibility.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/seven_scenes.h"
#include "geomloss/datasets/visibility.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::datasets {
namespace {

using namespace geomloss::sfm;

namespace fs = std::filesystem;

using geomloss::testing::TempDir;

void write_text(const fs::path& p, const std::string& s) { geomloss::testing::write_file(p, s); }

constexpr int kW = 64, kH = 48;
constexpr double kF = 50, kCx = 32, kCy = 24;
constexpr double kPlaneZ = 2.025;  // mid-voxel for 5 cm voxels: floor(Z / 0.05) = 40 robustly

SevenScenesOptions small_options() {
  SevenScenesOptions o;
  o.fx = o.fy = kF;
  o.cx = kCx;
  o.cy = kCy;
  o.width = kW;
  o.height = kH;
  o.frame_stride = 1;
  o.pixel_stride = 1;
  o.max_observations_per_image = 0;
  return o;
}

struct FakeFrame {
  Eigen::Matrix3d r_wc;
  Eigen::Vector3d centre;
  int seq, index;
  bool occluder_left = false;  // depth 1.0 m on the left half (an object not in the map)
  bool invalid_block = false;  // 0 and 65535 in the top rows
};

Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// Depth (mm) of the plane Z = kPlaneZ seen through pixel centre (u + 0.5, v + 0.5).
cv::Mat plane_depth(const FakeFrame& f) {
  cv::Mat d(kH, kW, CV_16UC1);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d ray((u + 0.5 - kCx) / kF, (v + 0.5 - kCy) / kF, 1);
      const Eigen::Vector3d dir = f.r_wc * ray;
      const double z = (kPlaneZ - f.centre.z()) / dir.z();  // camera depth (ray has z = 1)
      std::uint16_t mm = static_cast<std::uint16_t>(std::lround(z * 1000));
      if (f.occluder_left && u < kW / 2) mm = 1000;
      if (f.invalid_block && v < 8) mm = (u % 2 == 0) ? 0 : 65535;
      d.at<std::uint16_t>(v, u) = mm;
    }
  }
  return d;
}

std::string pose_text(const FakeFrame& f) {
  std::ostringstream s;
  s.precision(17);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s << f.r_wc(r, c) << "\t";
    s << f.centre[r] << " \t\n";
  }
  s << "0 0 0 1\n";
  return s.str();
}

std::vector<FakeFrame> fake_frames() {
  const Eigen::Vector3d z(0, 0, 1), x(1, 0, 0);
  std::vector<FakeFrame> f;
  f.push_back({Eigen::Matrix3d::Identity(), {0, 0, 0}, 1, 0});
  f.push_back({rot(0.3, z), {0.2, -0.1, 0.1}, 1, 1});
  f.push_back({rot(M_PI, z), {-0.2, 0.1, 0}, 1, 2});  // q with w = 0 -> a 180-degree turn
  f.push_back({Eigen::Matrix3d::Identity(), {0.3, 0, 0}, 2, 0});
  f.back().occluder_left = true;
  f.push_back({rot(-0.2, z), {0, 0.2, 0.05}, 2, 1});
  f.back().invalid_block = true;
  f.push_back({rot(0.15, x), {0.1, 0, 0}, 2, 2});  // tilted: depth varies over the image
  return f;
}

fs::path make_fake_scene(const fs::path& root) {
  const fs::path dir = root / "chess";
  write_text(dir / "TrainSplit.txt", "sequence1\n");
  write_text(dir / "TestSplit.txt", "\r\n Sequence2 \r\n");
  for (const FakeFrame& f : fake_frames()) {
    char stem[64];
    std::snprintf(stem, sizeof stem, "seq-%02d/frame-%06d", f.seq, f.index);
    write_text(dir / (std::string(stem) + ".pose.txt"), pose_text(f));
    const cv::Mat colour(kH, kW, CV_8UC3, cv::Scalar(10 * f.index + 1, 20, 30 * f.seq));  // B, G, R
    EXPECT_TRUE(cv::imwrite((dir / (std::string(stem) + ".color.png")).string(), colour));
    EXPECT_TRUE(cv::imwrite((dir / (std::string(stem) + ".depth.png")).string(), plane_depth(f)));
  }
  return dir;
}

TEST(sfm_sevenscenes, PosesAndSplits) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  const ImportedScene s = read_seven_scenes(dir, small_options());
  EXPECT_EQ(s.metadata.source_format, geomloss::datasets::SourceFormat::kSevenScenes);
  EXPECT_EQ(s.metadata.units, "metres");
  EXPECT_EQ(s.split.train, (std::vector<std::string>{"seq-01/frame-000000.color.png", "seq-01/frame-000001.color.png",
                                                     "seq-01/frame-000002.color.png"}));
  EXPECT_EQ(s.split.test, (std::vector<std::string>{"seq-02/frame-000000.color.png", "seq-02/frame-000001.color.png",
                                                    "seq-02/frame-000002.color.png"}));
  ASSERT_EQ(s.scene.images.size(), 6u);
  const auto frames = fake_frames();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Image& im = s.scene.images.at(static_cast<image_t>(i + 1));
    EXPECT_GE(im.q[0], 0.0);
    const double norm = std::sqrt(im.q[0] * im.q[0] + im.q[1] * im.q[1] + im.q[2] * im.q[2] + im.q[3] * im.q[3]);
    EXPECT_NEAR(norm, 1.0, 1e-12);
    EXPECT_TRUE(im.rotation().isApprox(frames[i].r_wc.transpose(), 1e-12)) << i;  // world to camera
    EXPECT_LT((im.centre() - frames[i].centre).norm(), 1e-12) << i;
  }
  // Known quaternion: rotation by 0.3 about z camera-to-world -> world-to-camera -0.3 about z.
  const Image& second = s.scene.images.at(2);
  EXPECT_NEAR(second.q[0], std::cos(0.15), 1e-12);
  EXPECT_NEAR(second.q[3], -std::sin(0.15), 1e-12);
  const Camera& cam = s.scene.cameras.at(1);
  EXPECT_EQ(cam.model, CameraModelId::kPinhole);
  EXPECT_EQ(cam.params, (std::vector<double>{kF, kF, kCx, kCy}));
  EXPECT_EQ(cam.width, 64u);
}

TEST(sfm_sevenscenes, GeometryFromOneFrameIsTheVoxelisedPlane) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  SevenScenesOptions o = small_options();
  o.frame_stride = 3;  // only frame 0 of seq-01: identity pose at the origin
  const ImportedScene s = read_seven_scenes(dir, o);
  // Pixel centres at x = (u + 0.5 - 32) / 50 * 2.025 span cells -26..25 (52) and y cells
  // -20..19 (40); the pixel spacing 4.05 cm < 5 cm hits every cell.
  EXPECT_EQ(s.scene.points3D.size(), 52u * 40u);
  std::set<std::pair<long, long>> cells;
  for (const auto& [id, p] : s.scene.points3D) {
    EXPECT_NEAR(p.xyz.z(), kPlaneZ, 1e-9);
    cells.insert({std::lround(std::floor(p.xyz.x() / 0.05)), std::lround(std::floor(p.xyz.y() / 0.05))});
    EXPECT_EQ(p.rgb, (std::array<std::uint8_t, 3>{30, 20, 1}));  // R, G, B of frame 0's colour
  }
  EXPECT_EQ(cells.size(), 52u * 40u);
  EXPECT_EQ(cells.begin()->first, -26);
  EXPECT_EQ(cells.rbegin()->first, 25);
  // Ids follow the cell order (x, then y).
  EXPECT_LT(s.scene.points3D.at(1).xyz.x(), s.scene.points3D.at(2080).xyz.x());
}

TEST(sfm_sevenscenes, GeometryOfAllTrainingFramesLiesOnThePlane) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  const ImportedScene s = read_seven_scenes(dir, small_options());
  EXPECT_GT(s.scene.points3D.size(), 52u * 40u);
  for (const auto& [id, p] : s.scene.points3D) {
    EXPECT_NEAR(p.xyz.z(), kPlaneZ, 1e-3) << id;  // depth is rounded to the millimetre
  }
}

TEST(sfm_sevenscenes, VisibilityIsDepthCheckedProjection) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  SevenScenesOptions o = small_options();
  o.frame_stride = 3;
  const ImportedScene s = read_seven_scenes(dir, o);
  const Camera& cam = s.scene.cameras.at(1);
  std::size_t total = 0;
  for (const auto& [id, im] : s.scene.images) {
    for (const Point2D& p : im.points2D) {
      ASSERT_TRUE(p.has_point3D());
      const auto pix = project(cam, im, s.scene.points3D.at(p.point3D_id).xyz);
      ASSERT_TRUE(pix.has_value());
      EXPECT_LT((*pix - p.xy).norm(), 1e-9);
      EXPECT_GE(p.xy.x(), 0);
      EXPECT_LT(p.xy.x(), kW);
      EXPECT_GE(p.xy.y(), 0);
      EXPECT_LT(p.xy.y(), kH);
    }
    total += im.points2D.size();
  }
  EXPECT_EQ(total, s.scene.num_observations());
  // Frame 0 sees every point it made.
  EXPECT_EQ(s.scene.images.at(1).points2D.size(), 2080u);
  // The occluded left half of seq-02 frame 0 observes nothing; the right half does.
  const Image& occluded = s.scene.images.at(4);
  ASSERT_FALSE(occluded.points2D.empty());
  for (const Point2D& p : occluded.points2D) EXPECT_GE(p.xy.x(), kW / 2) << p.xy.transpose();
  EXPECT_GT(occluded.points2D.size(), 600u);
  // Invalid depth (rows 0..7) observes nothing.
  const Image& invalid = s.scene.images.at(5);
  ASSERT_FALSE(invalid.points2D.empty());
  for (const Point2D& p : invalid.points2D) EXPECT_GE(p.xy.y(), 8.0);
  // The tilted camera: every point projecting inside it agrees with its depth (no false
  // occlusion).
  const Image& tilted = s.scene.images.at(6);
  std::size_t inside = 0;
  for (const auto& [pid, p] : s.scene.points3D) {
    const auto pix = project(cam, tilted, p.xyz);
    if (pix && pix->x() >= 0 && pix->y() >= 0 && pix->x() < kW && pix->y() < kH) ++inside;
  }
  EXPECT_GT(inside, 500u);
  EXPECT_EQ(tilted.points2D.size(), inside);
  // compute_visibility reads the same observations back.
  const auto vis = compute_visibility(s.scene, {4});
  EXPECT_EQ(vis[0].ids.size(), occluded.points2D.size());
  EXPECT_EQ(vis[0].intrinsics.fx, kF);
  EXPECT_FALSE(vis[0].distortion_ignored);
}

TEST(sfm_sevenscenes, ObservationCapIsDeterministicAndThreadIndependent) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  SevenScenesOptions o = small_options();
  o.max_observations_per_image = 100;
  o.seed = 5;
  o.num_threads = 1;
  const ImportedScene one = read_seven_scenes(dir, o);
  o.num_threads = 4;
  const ImportedScene four = read_seven_scenes(dir, o);
  for (const auto& [id, im] : one.scene.images) EXPECT_LE(im.points2D.size(), 100u);
  fs::create_directories(tmp.path() / "a");
  fs::create_directories(tmp.path() / "b");
  write_colmap_model(one.scene, tmp.path() / "a", ColmapFormat::kBinary);
  write_colmap_model(four.scene, tmp.path() / "b", ColmapFormat::kBinary);
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) {
    std::ifstream a(tmp.path() / "a" / f, std::ios::binary), b(tmp.path() / "b" / f, std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(sa, sb) << f;
  }
  EXPECT_EQ(one.metadata.skipped.count("voxel point observed by no image"), 1u);
  // Kept observations are the smallest ranks of the uncapped ones.
  o.max_observations_per_image = 0;
  const ImportedScene all = read_seven_scenes(dir, o);
  const Image& full = all.scene.images.at(1);
  std::vector<std::pair<std::uint64_t, point3D_t>> ranked;
  for (const Point2D& p : full.points2D) ranked.emplace_back(visibility_rank(5, 1, p.point3D_id), p.point3D_id);
  std::sort(ranked.begin(), ranked.end());
  std::set<point3D_t> expected;
  for (std::size_t k = 0; k < 100; ++k) expected.insert(ranked[k].second);
  std::set<point3D_t> got;
  for (const Point2D& p : one.scene.images.at(1).points2D) got.insert(p.point3D_id);
  EXPECT_EQ(got, expected);
}

TEST(sfm_sevenscenes, MakesADataset) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  const ImportedScene s = read_seven_scenes(dir, small_options());
  write_dataset(tmp.path() / "ds", s.scene, s.split.train, s.split.test, s.metadata);
  const Dataset ds = read_dataset(tmp.path() / "ds");
  EXPECT_EQ(ds.train.size(), 3u);
  EXPECT_EQ(ds.test.size(), 3u);
  // Mean of the training centres (0,0,0), (0.2,-0.1,0.1), (-0.2,0.1,0).
  EXPECT_LT((ds.metadata.frame_offset - Eigen::Vector3d(0, 0, 0.1 / 3)).norm(), 1e-12);
  EXPECT_EQ(ds.metadata.source_format, geomloss::datasets::SourceFormat::kSevenScenes);
}

// ---- errors ----

FormatError error_of(const std::function<void(const fs::path&)>& edit) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  edit(dir);
  try {
    read_seven_scenes(dir, small_options());
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no FormatError";
  return FormatError("", "none");
}

TEST(sfm_sevenscenes, ErrorsNameFileAndLine) {
  {
    const FormatError e = error_of([](const fs::path& d) { write_text(d / "TrainSplit.txt", "sequence1\nsequence3\n"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "TrainSplit.txt");
    EXPECT_EQ(e.position(), 2u);
    EXPECT_NE(e.detail().find("seq-03 is missing"), std::string::npos) << e.what();
  }
  {
    const FormatError e = error_of([](const fs::path& d) { write_text(d / "TrainSplit.txt", "seq1\n"); });
    EXPECT_EQ(e.position(), 1u);
    EXPECT_NE(e.detail().find("sequenceN"), std::string::npos) << e.what();
  }
  {
    const FormatError e = error_of([](const fs::path& d) { write_text(d / "TestSplit.txt", "sequence2\nsequence1\n"); });
    EXPECT_EQ(fs::path(e.path()).filename(), "TestSplit.txt");
    EXPECT_EQ(e.position(), 2u);
  }
  {
    const FormatError e = error_of([](const fs::path& d) { fs::remove(d / "TestSplit.txt"); });
    EXPECT_EQ(e.where(), FormatError::Where::kFile);
  }
  {
    const FormatError e = error_of([](const fs::path& d) {
      write_text(d / "seq-01" / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
    });
    EXPECT_EQ(fs::path(e.path()).filename(), "frame-000001.pose.txt");
    EXPECT_EQ(e.position(), 4u);
  }
  {
    const FormatError e = error_of([](const fs::path& d) {
      write_text(d / "seq-01" / "frame-000001.pose.txt", "1 0 0 0\n0 1 0 0\n0 0 1 x\n0 0 0 1\n");
    });
    EXPECT_EQ(e.position(), 3u);
  }
  {
    const FormatError e = error_of([](const fs::path& d) {
      write_text(d / "seq-01" / "frame-000001.pose.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    });
    EXPECT_NE(e.detail().find("not a rotation"), std::string::npos) << e.what();
  }
  {
    const FormatError e = error_of([](const fs::path& d) {
      cv::imwrite((d / "seq-01" / "frame-000000.depth.png").string(), cv::Mat(kH, kW, CV_8UC1, cv::Scalar(3)));
    });
    EXPECT_NE(e.detail().find("16-bit"), std::string::npos) << e.what();
  }
  {
    const FormatError e = error_of([](const fs::path& d) {
      cv::imwrite((d / "seq-02" / "frame-000000.depth.png").string(), cv::Mat(10, 10, CV_16UC1, cv::Scalar(3)));
    });
    EXPECT_NE(e.detail().find("is 10 x 10 pixels as stored, but its camera is 64 x 48"), std::string::npos) << e.what();
  }
}

TEST(sfm_sevenscenes, SkippedItemsAreCounted) {
  TempDir tmp("7scenes");
  const fs::path dir = make_fake_scene(tmp.path());
  write_text(dir / "seq-01" / "frame-000002.pose.txt", "nan 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  fs::remove(dir / "seq-02" / "frame-000002.color.png");
  fs::remove(dir / "seq-02" / "frame-000001.depth.png");
  fs::create_directories(dir / "seq-07");
  const ImportedScene s = read_seven_scenes(dir, small_options());
  EXPECT_EQ(s.scene.images.size(), 4u);
  EXPECT_EQ(s.metadata.skipped.at("frame with a non-finite pose"), 1u);
  EXPECT_EQ(s.metadata.skipped.at("frame without colour image"), 1u);
  EXPECT_EQ(s.metadata.skipped.at("sequence folder in no split"), 1u);
  EXPECT_EQ(s.metadata.notes.at("frames_without_depth"), "1 (labelled, no observations)");
  EXPECT_EQ(s.details.size(), 3u);
  const Image& no_depth = s.scene.images.at(4);
  EXPECT_EQ(no_depth.name, "seq-02/frame-000001.color.png");
  EXPECT_TRUE(no_depth.points2D.empty());
}

TEST(sfm_sevenscenes, SplitAndPoseParsers) {
  std::istringstream split("sequence1\r\n\n  SEQUENCE12\t\n# comment\n");
  const auto entries = read_seven_scenes_split(split, "s.txt");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].sequence, 1);
  EXPECT_EQ(entries[1].sequence, 12);
  EXPECT_EQ(entries[1].line, 3u);
  std::istringstream dup("sequence1\nsequence1\n");
  EXPECT_THROW(read_seven_scenes_split(dup, "s.txt"), FormatError);
  std::istringstream pose("0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
  const Eigen::Matrix4d m = read_seven_scenes_pose(pose, "p.txt");
  Image im;
  set_pose_from_camera_to_world(m, "p.txt", &im);
  EXPECT_TRUE(im.centre().isApprox(Eigen::Vector3d(1, 2, 3), 1e-15));
  // R_wc = rotation +90 degrees about z; q (world to camera) = -90 degrees about z.
  EXPECT_NEAR(im.q[0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(im.q[3], -std::sqrt(0.5), 1e-15);
  Eigen::Matrix4d bad = m;
  bad(3, 0) = 0.5;
  EXPECT_THROW(set_pose_from_camera_to_world(bad, "p.txt", &im), FormatError);
}

}  // namespace
}  // namespace geomloss::datasets
