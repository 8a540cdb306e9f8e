// The synthetic dataset writer (dataset_writer.h): the written directory read back through
// datasets::read_dataset (the COLMAP binary reader) holds exact observations (reprojection under
// the label pose < 0.01 px, computed here with Eigen's quaternion, independently of the
// library), every observed point in front and inside the image, the points and the split as
// documented; the pixel convention is COLMAP's, checked on the PNGs themselves (checkerboard
// corners found by OpenCV agree with the written observations); overwriting is refused or
// cleans up after itself.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geomloss/datasets/image_header.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/synthetic/dataset_writer.h"
#include "geomloss/testing/files.h"
#include "synthetic_test_util.h"

namespace gs = geomloss::synthetic;
namespace sfm = geomloss::sfm;
namespace datasets = geomloss::datasets;
namespace fs = std::filesystem;
using namespace synthetic_test;

namespace {

using geomloss::testing::TempDir;

gs::SyntheticDataset small(const std::string& preset, int train, int test) {
  gs::PresetOptions o;
  o.texel_scale = preset == "street" ? 0.35 : 0.5;
  o.train_frames = train;
  o.test_frames = test;
  o.seed = 3;
  return gs::make_preset(preset, o);
}

// Pixel of world point g under an image's (q, t), with Eigen's quaternion: R(q) g + t.
bool project_eigen(const sfm::Image& image, const std::vector<double>& pinhole, const Eigen::Vector3d& g,
                   Eigen::Vector2d* uv, double* z) {
  const Eigen::Quaterniond q(image.q[0], image.q[1], image.q[2], image.q[3]);
  const Eigen::Vector3d p = q.normalized().toRotationMatrix() * g + image.t;
  *z = p.z();
  if (!(p.z() > 0)) return false;
  *uv = Eigen::Vector2d(pinhole[0] * p.x() / p.z() + pinhole[2], pinhole[1] * p.y() / p.z() + pinhole[3]);
  return true;
}

// Every observation of the model reprojects exactly, in front of the camera and inside the
// image; returns the largest reprojection error.
double check_observations(const datasets::Dataset& d) {
  const sfm::Camera& cam = d.scene.cameras.at(1);
  double worst = 0;
  std::size_t n = 0;
  for (const auto& [id, image] : d.scene.images) {
    for (const sfm::Point2D& p : image.points2D) {
      EXPECT_TRUE(p.has_point3D()) << image.name;
      const auto it = d.scene.points3D.find(p.point3D_id);
      EXPECT_NE(it, d.scene.points3D.end());
      if (it == d.scene.points3D.end()) continue;
      Eigen::Vector2d uv;
      double z = 0;
      EXPECT_TRUE(project_eigen(image, cam.params, it->second.xyz, &uv, &z)) << image.name << " point " << p.point3D_id;
      EXPECT_GT(z, 0.05) << image.name << " point " << p.point3D_id;
      const double e = (uv - p.xy).norm();
      EXPECT_LT(e, 0.01) << image.name << " point " << p.point3D_id;
      worst = std::max(worst, e);
      EXPECT_GE(p.xy.x(), 0.0);
      EXPECT_LT(p.xy.x(), static_cast<double>(cam.width));
      EXPECT_GE(p.xy.y(), 0.0);
      EXPECT_LT(p.xy.y(), static_cast<double>(cam.height));
      ++n;
    }
  }
  EXPECT_GT(n, 0u);
  return worst;
}

void check_written(const gs::SyntheticDataset& ds, const gs::DatasetWriterOptions& wo, const fs::path& dir) {
  const datasets::Dataset d = datasets::read_dataset(dir);  // COLMAP binary reader + check_consistency
  const gs::Camera cam = wo.camera.width > 0 ? wo.camera : ds.camera;

  // Metadata.
  EXPECT_EQ(d.metadata.source_format, geomloss::datasets::SourceFormat::kSynthetic);
  EXPECT_EQ(d.metadata.units, "metres");
  EXPECT_EQ(d.metadata.images_dir, "images");
  for (const char* key : {"camera", "nuisances", "pixels", "points", "pose", "split", "world", "preset", "seed"}) {
    EXPECT_EQ(d.metadata.notes.count(key), 1u) << key;
  }
  EXPECT_EQ(d.metadata.notes.at("nuisances"), gs::nuisance_summary(wo.render.nuisances));

  // One PINHOLE camera with the renders' intrinsics.
  ASSERT_EQ(d.scene.cameras.size(), 1u);
  const sfm::Camera& c = d.scene.cameras.at(1);
  EXPECT_EQ(c.model, sfm::CameraModelId::kPinhole);
  EXPECT_EQ(c.width, static_cast<std::uint64_t>(cam.width));
  EXPECT_EQ(c.height, static_cast<std::uint64_t>(cam.height));
  EXPECT_EQ(c.params, (std::vector<double>{cam.fx, cam.fy, cam.cx, cam.cy}));

  // Images: one per frame, at the frame's pose, split by the sequence's flag, PNGs present.
  std::size_t train = 0, test = 0;
  for (const auto& seq : ds.sequences) {
    for (std::size_t k = 0; k < seq.frames.size(); ++k) {
      const gs::Frame& f = seq.frames[k];
      const auto it = d.scene.images.find(static_cast<sfm::image_t>(f.index) + 1);
      ASSERT_NE(it, d.scene.images.end()) << "frame " << f.index;
      const sfm::Image& im = it->second;
      EXPECT_EQ(im.name, gs::frame_image_name(seq, k));
      EXPECT_LT((im.centre() - f.pose.centre).norm(), 1e-9);
      for (int i = 0; i < 4; ++i) EXPECT_EQ(im.q[i], f.pose.q[i]);
      const auto size = datasets::read_image_size(d.images_path() / im.name);
      ASSERT_TRUE(size.has_value()) << im.name;
      EXPECT_EQ(size->first, static_cast<std::uint64_t>(cam.width));
      EXPECT_EQ(size->second, static_cast<std::uint64_t>(cam.height));
      (seq.test ? test : train)++;
      const auto& list = seq.test ? d.test : d.train;
      EXPECT_NE(std::find(list.begin(), list.end(), im.id), list.end()) << im.name;
    }
  }
  EXPECT_EQ(d.scene.images.size(), train + test);
  EXPECT_EQ(d.train.size(), train);
  EXPECT_EQ(d.test.size(), test);

  // Points: exactly those observed, at their positions, texture colour, error 0, ids index + 1.
  std::set<sfm::point3D_t> observed;
  for (const auto& [id, im] : d.scene.images) {
    for (const auto& p : im.points2D) observed.insert(p.point3D_id);
  }
  EXPECT_EQ(observed.size(), d.scene.points3D.size());
  for (const auto& [id, p] : d.scene.points3D) {
    ASSERT_GE(id, 1u);
    ASSERT_LE(id, ds.points.size());
    const gs::ScenePoint& sp = ds.points[id - 1];
    EXPECT_EQ(p.xyz, sp.position);
    EXPECT_EQ(p.rgb, sp.colour);
    EXPECT_EQ(p.error, 0.0);
    EXPECT_FALSE(p.track.empty());
  }
  const std::uint64_t dropped = ds.points.size() - d.scene.points3D.size();
  if (dropped == 0) {
    EXPECT_EQ(d.metadata.skipped.count("point never observed"), 0u);
  } else {
    EXPECT_EQ(d.metadata.skipped.at("point never observed"), dropped);
  }

  const double worst = check_observations(d);
  std::cout << ds.name << ": " << d.scene.images.size() << " images, " << d.scene.points3D.size() << " of "
            << ds.points.size() << " points, " << d.scene.num_observations()
            << " observations; largest reprojection error " << worst << " px\n";

  // The observations are the visible points of the frame (re-rendered here).
  const gs::Frame& f = ds.sequences.front().frames.back();
  gs::RenderOptions ro = wo.render;
  ro.threads = 1;
  const auto obs = gs::visible_points(ds.scene, ds.points, cam, f, gs::render(ds.scene, cam, f, ro), wo.visibility);
  const sfm::Image& im = d.scene.images.at(static_cast<sfm::image_t>(f.index) + 1);
  ASSERT_EQ(obs.size(), im.points2D.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    EXPECT_EQ(im.points2D[i].point3D_id, obs[i].point + 1u);
    EXPECT_EQ(im.points2D[i].xy, Eigen::Vector2d(obs[i].u, obs[i].v));
  }
}

TEST(SyntheticDatasetWriter, SpreadFrames) {
  EXPECT_EQ(gs::spread_frames(10, 3, 0), 4);
  EXPECT_EQ(gs::spread_frames(10, 3, 1), 3);
  EXPECT_EQ(gs::spread_frames(10, 3, 2), 3);
  EXPECT_EQ(gs::spread_frames(2, 5, 1), 1);
  EXPECT_EQ(gs::spread_frames(2, 5, 2), 0);
  EXPECT_EQ(gs::spread_frames(0, 5, 0), 0);
  EXPECT_EQ(gs::spread_frames(7, 0, 0), 0);
}

TEST(SyntheticDatasetWriter, FrameTotalsAreSpreadAndTrajectoriesDoNotDependOnThem) {
  gs::PresetOptions a;
  a.texel_scale = 0.2;
  a.num_points = 200;
  a.frames_per_sequence = 6;
  gs::PresetOptions b = a;
  b.train_frames = 36;  // 6 training sequences x 6
  b.test_frames = 7;    // 3 test sequences: 3, 2, 2
  const auto da = gs::make_street(a), db = gs::make_street(b);
  ASSERT_EQ(da.sequences.size(), db.sequences.size());
  int train = 0, test = 0;
  for (std::size_t s = 0; s < db.sequences.size(); ++s) {
    const auto& sa = da.sequences[s];
    const auto& sb = db.sequences[s];
    (sb.test ? test : train) += static_cast<int>(sb.frames.size());
    if (!sb.test) {
      ASSERT_EQ(sa.frames.size(), sb.frames.size());
      for (std::size_t k = 0; k < sa.frames.size(); ++k) {
        EXPECT_EQ(sa.frames[k].pose.centre, sb.frames[k].pose.centre);
        EXPECT_EQ(sa.frames[k].pose.q, sb.frames[k].pose.q);
        EXPECT_EQ(sa.frames[k].index, sb.frames[k].index);
      }
    }
  }
  ASSERT_EQ(db.sequences.size(), 9u);
  EXPECT_EQ(train, 36);
  EXPECT_EQ(test, 7);
  EXPECT_EQ(db.sequences[6].frames.size(), 3u);
  EXPECT_EQ(db.sequences[8].frames.size(), 2u);
  EXPECT_EQ(db.sequences[8].frames.back().index, 42);
}

TEST(SyntheticDatasetWriter, StreetModelReadsBackWithExactObservations) {
  const auto ds = small("street", 15, 7);
  TempDir tmp("street");
  gs::DatasetWriterOptions wo;
  wo.render.threads = 2;
  wo.preview_images = 4;
  wo.notes = {{"preset", "street"}, {"seed", "3"}};
  std::size_t calls = 0, last = 0;
  wo.progress = [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, 22u);
    EXPECT_EQ(done, last + 1);
    last = done;
  };
  const auto w = gs::write_synthetic_dataset(tmp.path() / "ds", ds, wo);
  EXPECT_EQ(calls, 22u);
  EXPECT_EQ(w.images, 22u);
  EXPECT_EQ(w.metadata.counts.train, 15u);
  EXPECT_EQ(w.metadata.counts.test, 7u);
  EXPECT_TRUE(fs::is_regular_file(tmp.path() / "ds" / "preview.png"));
  check_written(ds, wo, tmp.path() / "ds");
  EXPECT_GT(w.metadata.skipped.at("point never observed"), 0u);  // 22 images cannot see the whole square
}

TEST(SyntheticDatasetWriter, RoomModelAtAnotherSizeWithoutNuisances) {
  const auto ds = small("room", 8, 4);
  TempDir tmp("room");
  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(200, 150, 70);
  wo.render.nuisances = gs::Nuisances::none();
  wo.render.threads = 1;
  wo.notes = {{"preset", "room"}, {"seed", "3"}};
  gs::write_synthetic_dataset(tmp.path() / "ds", ds, wo);
  check_written(ds, wo, tmp.path() / "ds");
  EXPECT_FALSE(fs::exists(tmp.path() / "ds" / "preview.png"));
}

TEST(SyntheticDatasetWriter, RefusesATakenFolderBeforeRenderingAndOverwriteCleansUp) {
  auto ds = small("room", 16, 2);  // 2 frames on each of the 8 training loops
  TempDir tmp("overwrite");
  const fs::path dir = tmp.path() / "ds";
  gs::DatasetWriterOptions wo;
  wo.camera = gs::Camera::with_hfov(32, 24, 60);
  wo.preview_images = 2;
  gs::write_synthetic_dataset(dir, ds, wo);
  fs::create_directories(dir / "images" / "mine");
  { std::ofstream(dir / "images" / "mine" / "keep.png") << "x"; }

  std::size_t calls = 0;
  wo.progress = [&](std::size_t, std::size_t) { ++calls; };
  EXPECT_THROW(gs::write_synthetic_dataset(dir, ds, wo), std::runtime_error);
  EXPECT_EQ(calls, 0u);  // nothing rendered

  // Fewer frames, no preview: the old frames and preview go, other files stay.
  ASSERT_EQ(ds.sequences[0].frames.size(), 2u);
  ds.sequences[0].frames.resize(1);
  ds.sequences[8].frames.clear();  // the two test loops
  ds.sequences[9].frames.clear();
  wo.overwrite = true;
  wo.preview_images = 0;
  gs::write_synthetic_dataset(dir, ds, wo);
  EXPECT_FALSE(fs::exists(dir / "preview.png"));
  EXPECT_TRUE(fs::exists(dir / "images" / "mine" / "keep.png"));
  EXPECT_FALSE(fs::exists(dir / "images" / "test_0"));
  std::size_t pngs = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "images")) pngs += e.path().extension() == ".png";
  const datasets::Dataset d = datasets::read_dataset(dir);
  EXPECT_EQ(d.test.size(), 0u);
  EXPECT_EQ(pngs, d.scene.images.size() + 1);  // + keep.png
  EXPECT_EQ(d.scene.images.count(1), 1u);
  EXPECT_EQ(d.scene.images.count(2), 0u);  // the second frame of train_0 is gone

  // A fresh folder that only holds images is taken too.
  const fs::path other = tmp.path() / "other";
  fs::create_directories(other / "images");
  { std::ofstream(other / "images" / "a.png") << "x"; }
  wo.overwrite = false;
  EXPECT_THROW(gs::write_synthetic_dataset(other, ds, wo), std::runtime_error);
}

TEST(SyntheticDatasetWriter, NoTrainingFramesIsAnError) {
  auto ds = small("room", 0, 2);
  TempDir tmp("notrain");
  EXPECT_THROW(gs::write_synthetic_dataset(tmp.path() / "ds", ds), std::invalid_argument);
}

// A checkerboard wall: the corners' observations, as written, sit where OpenCV finds the
// corners in the written PNGs, once OpenCV's convention (pixel centres at integers) is
// shifted by +0.5 to COLMAP's. With the other convention the error would be 0.5 px per axis.
TEST(SyntheticDatasetWriter, ObservationsSitOnTheImageCornersInColmapsPixelConvention) {
  constexpr double kSquare = 0.25;
  gs::SceneBuilder b(1);
  const gs::Rect wall = gs::wall_rect(1, 4.0, -1, -3, 3, -2, 2);
  b.add(
      wall,
      [](gs::Canvas& c) {
        c.fill(gs::rgb(0.9f, 0.9f, 0.9f));
        for (int j = 0; j * kSquare < c.height_m(); ++j) {
          for (int i = 0; i * kSquare < c.width_m(); ++i) {
            if ((i + j) % 2 == 0) c.rect(i * kSquare, j * kSquare, (i + 1) * kSquare, (j + 1) * kSquare, gs::rgb(0.1f, 0.1f, 0.1f));
          }
        }
      },
      200);
  b.environment().sky = false;
  gs::SyntheticDataset ds;
  ds.name = "checkerboard";
  ds.scene = b.build(1);
  for (int j = 1; j * kSquare < wall.height_m() - 1e-9; ++j) {
    for (int i = 1; i * kSquare < wall.width_m() - 1e-9; ++i) {
      gs::ScenePoint p;
      p.position = wall.point_at(i * kSquare, j * kSquare);
      p.surface = 0;
      ds.points.push_back(p);
    }
  }
  ds.camera = gs::Camera::with_hfov(320, 240, 60);
  const gs::Pose poses[3] = {gs::look_along({0.1, 0.3, 0.05}, {0.07, 1, 0.03}, Eigen::Vector3d::UnitZ(), 0.05),
                             gs::look_along({-0.4, 0.0, 0.2}, {0.2, 1, -0.05}, Eigen::Vector3d::UnitZ(), -0.12),
                             gs::look_along({0.33, 0.8, -0.1}, {-0.1, 1, 0.1}, Eigen::Vector3d::UnitZ(), 0.3)};
  for (int k = 0; k < 3; ++k) {
    gs::Sequence seq;
    seq.name = k < 2 ? "train_" + std::to_string(k) : "test_0";
    seq.test = k == 2;
    gs::Frame f;
    f.index = k;
    f.sequence = k;
    f.pose = f.exposure_start = f.exposure_end = poses[k];
    seq.frames.push_back(f);
    ds.sequences.push_back(seq);
  }
  TempDir tmp("checker");
  gs::DatasetWriterOptions wo;
  wo.render.nuisances = gs::Nuisances::none();
  gs::write_synthetic_dataset(tmp.path() / "ds", ds, wo);
  const datasets::Dataset d = datasets::read_dataset(tmp.path() / "ds");

  double sum = 0, sum_other = 0, worst = 0;
  Eigen::Vector2d bias = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  for (const auto& [id, im] : d.scene.images) {
    const cv::Mat grey = cv::imread((d.images_path() / im.name).string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(grey.empty()) << im.name;
    std::vector<cv::Point2f> corners;
    std::vector<Eigen::Vector2d> expected;
    for (const auto& p : im.points2D) {
      if (p.xy.x() < 8 || p.xy.y() < 8 || p.xy.x() > grey.cols - 8 || p.xy.y() > grey.rows - 8) continue;
      // Start from the nearest pixel centre (OpenCV coordinates), not from the answer.
      corners.emplace_back(static_cast<float>(std::round(p.xy.x() - 0.5)), static_cast<float>(std::round(p.xy.y() - 0.5)));
      expected.push_back(p.xy);
    }
    ASSERT_GT(corners.size(), 20u) << im.name;
    cv::cornerSubPix(grey, corners, cv::Size(4, 4), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
    for (std::size_t i = 0; i < corners.size(); ++i) {
      const Eigen::Vector2d found(corners[i].x, corners[i].y);
      const double e = (found + Eigen::Vector2d(0.5, 0.5) - expected[i]).norm();
      EXPECT_LT(e, 0.2) << im.name << " corner at " << expected[i].transpose();
      worst = std::max(worst, e);
      sum += e;
      bias += found + Eigen::Vector2d(0.5, 0.5) - expected[i];
      sum_other += (found - expected[i]).norm();
      ++n;
    }
  }
  std::cout << n << " corners: mean error " << sum / n << " px (largest " << worst
            << "), mean offset " << (bias / n).transpose() << " px; with the pixel centre at integers instead "
            << sum_other / n << " px\n";
  // Corner finding on 8-bit, 4-sample anti-aliased renders scatters by ~0.05 px; the
  // convention would show as a common offset.
  EXPECT_LT(sum / n, 0.08);
  EXPECT_LT((bias / n).norm(), 0.02);
  EXPECT_GT(sum_other / n, 0.5);
}

}  // namespace
