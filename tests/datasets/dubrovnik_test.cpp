// Dubrovnik 6K as distributed (datasets/dubrovnik.h): a miniature copy of the distribution's
// layout written here by hand (list.db.txt, list.query.txt, bundle/list.orig.txt,
// bundle/bundle.orig.out, bundle/bundle.db.out, db/*.key.gz, query/*.key.gz), whose split,
// labels, cameras, principal points and visibility are computed by hand below; the files
// without keys and with photos; each way the files can disagree, named by file and line.
//
// The miniature. Images in bundle/list.orig.txt order:
//   0 db/a.jpg      R = I, t = (0, 0, 0)   centre (0, 0, 0)   f 100
//   1 query/q1.jpg  R = I, t = (-1, 0, 0)  centre (1, 0, 0)   f 200
//   2 db/b.jpg      R = I, t = (-2, 0, 0)  centre (2, 0, 0)   f 100
//   3 db/c.jpg      unregistered (all zeros)
//   4 query/q2.jpg  R = Rz(90), t = (0, 0, -1): centre -R^T t = (0, 0, 1)   f 150
//   5 query/q3.jpg  unregistered
// Points: P0 (0, 0, -10) seen by a, b, q1; P1 (1, 1, -5) by a, q1 only (so not in
// bundle.db.out); P2 (2, -1, -8) by a, b, q2. Bundler projects P = R X + t, p = -P / P.z,
// observation f p (centred, y up):
//   a: P0 (0, 0), P1 (20, 20), P2 (25, -12.5);  b: P0 (-20, 0), P2 (0, -12.5)
//   q1 (f 200): P0 (-20, 0), P1 (0, 40);        q2: R X + t = (1, 2, -9): (16.6667, 33.3333)
// Key files (Lowe: row, col; the scene-model pixel is (col + 0.5, row + 0.5)) put the
// principal point of a and b at (320, 240), of q1 at (300, 200) and of q2 at (100, 50):
// key col = cx + x - 0.5, row = cy - y - 0.5. bundle.db.out's b lists P0 at key 1 and P2 at key
// 0, and b's key file has a third key that is no point's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/dubrovnik.h"
#include "geomloss/datasets/importers.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/lowe_keys.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/gzip.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using sfm::FormatError;
using testing::TempDir;
using testing::write_file;

const char* const kZeroCamera = "0 0 0\n0 0 0\n0 0 0\n0 0 0\n0 0 0\n";
std::string camera(const char* f, const char* r1, const char* r2, const char* r3, const char* t) {
  return std::string(f) + " 0 0\n" + r1 + "\n" + r2 + "\n" + r3 + "\n" + t + "\n";
}
const std::string kA = camera("100", "1 0 0", "0 1 0", "0 0 1", "0 0 0");
const std::string kB = camera("100", "1 0 0", "0 1 0", "0 0 1", "-2 0 0");
const std::string kQ1 = camera("200", "1 0 0", "0 1 0", "0 0 1", "-1 0 0");
const std::string kQ2 = camera("150", "0 -1 0", "1 0 0", "0 0 1", "0 0 -1");

// bundle.orig.out: cameras a q1 b c q2 q3 (indices 0..5). Key indices of the db cameras are
// those of their original (unsqueezed) key files, which the importer never reads.
std::string orig_bundle() {
  return "# Bundle file v0.3\n6 3\n" + kA + kQ1 + kB + kZeroCamera + kQ2 + kZeroCamera +
         "0 0 -10\n255 0 0\n3 0 7 0 0 1 1 -20 0 2 3 -20 0\n"
         "1 1 -5\n0 255 0\n2 0 8 20 20 1 2 0 40\n"
         "2 -1 -8\n0 0 255\n3 0 9 25 -12.5 2 4 0 -12.5 4 0 16.6667 33.3333\n";
}

// bundle.db.out named by list.db.txt: a b c. P0 and P2 (P1 has one database view left).
std::string db_bundle() {
  return "# Bundle file v0.3\n3 2\n" + kA + kB + kZeroCamera +
         "0 0 -10\n255 0 0\n2 0 0 0 0 1 1 -20 0\n"
         "2 -1 -8\n0 0 255\n2 0 1 25 -12.5 1 0 0 -12.5\n";
}

// A key file of keys at scene-model pixels (x, y) (Lowe's col = x - 0.5, row = y - 0.5).
std::string keys(const std::vector<std::pair<double, double>>& pixels) {
  sfm::LoweKeyFile f;
  for (const auto& [x, y] : pixels) {
    f.keys.push_back({y - 0.5, x - 0.5, 2.0, 0.5});
    for (int d = 0; d < 128; ++d) f.descriptors.push_back(static_cast<std::uint8_t>(d));
  }
  return testing::gzip_bytes(sfm::format_lowe_keys(f, 4));
}

void write_distribution(const fs::path& root, bool with_keys = true) {
  write_file(root / "list.db.txt", "db/a.jpg\ndb/b.jpg 0 1000.00000\ndb/c.jpg\n");
  write_file(root / "list.query.txt", "query/q1.jpg 0 1200.00000\nquery/q2.jpg\nquery/q3.jpg\n");
  write_file(root / "bundle" / "list.orig.txt",
             "db/a.jpg\nquery/q1.jpg 0 1200.00000\ndb/b.jpg 0 1000.00000\ndb/c.jpg\nquery/q2.jpg\nquery/q3.jpg\n");
  write_file(root / "bundle" / "bundle.orig.out", orig_bundle());
  write_file(root / "bundle" / "bundle.db.out", db_bundle());
  if (!with_keys) return;
  // a (cx, cy) = (320, 240): P0 (0, 0) -> (320, 240), P2 (25, -12.5) -> (345, 252.5).
  write_file(root / "db" / "a.key.gz", keys({{320, 240}, {345, 252.5}}));
  // b: key 0 = P2 (0, -12.5) -> (320, 252.5), key 1 = P0 (-20, 0) -> (300, 240), key 2 = no point.
  write_file(root / "db" / "b.key.gz", keys({{320, 252.5}, {300, 240}, {10, 10}}));
  write_file(root / "db" / "c.key.gz", keys({}));
  // q1 (300, 200): key 0 = nothing, key 1 = P0 (-20, 0) -> (280, 200), key 2 = P1 (0, 40) -> (300, 160).
  write_file(root / "query" / "q1.key.gz", keys({{5, 5}, {280, 200}, {300, 160}}));
  // q2 (100, 50): key 0 = P2 (16.6667, 33.3333) -> (116.6667, 16.6667).
  write_file(root / "query" / "q2.key.gz", keys({{116.6667, 16.6667}}));
}

const sfm::Image& image_named(const sfm::Scene& scene, const std::string& name) {
  for (const auto& [id, image] : scene.images) {
    if (image.name == name) return image;
  }
  throw std::runtime_error("no image " + name);
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose();
}

std::string error_of(const fs::path& root) {
  try {
    read_dubrovnik(root);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(datasets_dubrovnik, SplitLabelsAndVisibilityOfTheMiniature) {
  TempDir tmp("dubrovnik");
  write_distribution(tmp.path());
  const ImportedScene in = read_dubrovnik(tmp.path());
  // The lists' split, in their order; c and q3 are unregistered.
  EXPECT_EQ(in.split.train, (std::vector<std::string>{"db/a.jpg", "db/b.jpg"}));
  EXPECT_EQ(in.split.test, (std::vector<std::string>{"query/q1.jpg", "query/q2.jpg"}));
  EXPECT_EQ(in.metadata.skipped.at("database image unregistered in bundle.db.out"), 1u);
  EXPECT_EQ(in.metadata.skipped.at("query image unregistered in bundle.orig.out"), 1u);
  EXPECT_EQ(in.metadata.source_format, SourceFormat::kDubrovnik);
  EXPECT_EQ(in.metadata.units, "metres");
  ASSERT_TRUE(in.metadata.accuracy_threshold);
  EXPECT_EQ(in.metadata.accuracy_threshold->position_m, 10);
  EXPECT_EQ(in.metadata.accuracy_threshold->rotation_deg, 10);
  EXPECT_EQ(fs::path(in.metadata.keys_dir), fs::absolute(tmp.path()).lexically_normal());

  const sfm::Scene& s = in.scene;
  ASSERT_EQ(s.images.size(), 4u);
  // Centres -R^T t; COLMAP's R = diag(1, -1, -1) R_bundler.
  expect_near(image_named(s, "db/a.jpg").centre(), {0, 0, 0});
  expect_near(image_named(s, "db/b.jpg").centre(), {2, 0, 0});
  expect_near(image_named(s, "query/q1.jpg").centre(), {1, 0, 0});
  expect_near(image_named(s, "query/q2.jpg").centre(), {0, 0, 1});
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  EXPECT_LT((image_named(s, "db/a.jpg").rotation() - flip).norm(), 1e-12);
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((image_named(s, "query/q2.jpg").rotation() - flip * rz).norm(), 1e-12);

  // Only P0 and P2, seen by a and b; the test images see nothing.
  ASSERT_EQ(s.points3D.size(), 2u);
  const sfm::Image& a = image_named(s, "db/a.jpg");
  const sfm::Image& b = image_named(s, "db/b.jpg");
  EXPECT_TRUE(image_named(s, "query/q1.jpg").points2D.empty());
  EXPECT_TRUE(image_named(s, "query/q2.jpg").points2D.empty());
  // One point2D per key, in key order, at the key's pixel.
  ASSERT_EQ(a.points2D.size(), 2u);
  ASSERT_EQ(b.points2D.size(), 3u);
  const sfm::point3D_t p0 = a.points2D[0].point3D_id, p2 = a.points2D[1].point3D_id;
  expect_near(s.points3D.at(p0).xyz, {0, 0, -10});
  expect_near(s.points3D.at(p2).xyz, {2, -1, -8});
  EXPECT_EQ(a.points2D[0].xy, Eigen::Vector2d(320, 240));
  EXPECT_EQ(a.points2D[1].xy, Eigen::Vector2d(345, 252.5));
  EXPECT_EQ(b.points2D[0].point3D_id, p2);
  EXPECT_EQ(b.points2D[1].point3D_id, p0);
  EXPECT_FALSE(b.points2D[2].has_point3D());
  EXPECT_EQ(b.points2D[0].xy, Eigen::Vector2d(320, 252.5));
  // Tracks point back at those keys.
  EXPECT_EQ(s.points3D.at(p0).track, (std::vector<sfm::TrackElement>{{a.id, 0}, {b.id, 1}}));
  EXPECT_EQ(s.points3D.at(p2).track, (std::vector<sfm::TrackElement>{{a.id, 1}, {b.id, 0}}));

  // Cameras: RADIAL f, cx, cy, k1, k2, with the principal points the keys imply; unknown size.
  const sfm::Camera& ca = s.cameras.at(a.camera_id);
  EXPECT_EQ(ca.params, (std::vector<double>{100, 320, 240, 0, 0}));
  EXPECT_EQ(ca.width, 0u);
  const sfm::Camera& cq1 = s.cameras.at(image_named(s, "query/q1.jpg").camera_id);
  EXPECT_NEAR(cq1.params[0], 200, 0);
  EXPECT_NEAR(cq1.params[1], 300, 1e-9);
  EXPECT_NEAR(cq1.params[2], 200, 1e-9);
  const sfm::Camera& cq2 = s.cameras.at(image_named(s, "query/q2.jpg").camera_id);
  EXPECT_NEAR(cq2.params[1], 100, 1e-3);
  EXPECT_NEAR(cq2.params[2], 50, 1e-3);

  // Written and read back as a dataset: the mean training centre (1, 0, 0) is the frame offset.
  const DatasetMetadata m = write_dataset(tmp.path() / "out", in.scene, in.split.train, in.split.test, in.metadata);
  expect_near(m.frame_offset, {1, 0, 0});
  const Dataset ds = read_dataset(tmp.path() / "out");
  EXPECT_EQ(ds.metadata.counts.points, 2u);
  EXPECT_EQ(ds.metadata.counts.observations, 4u);
  EXPECT_EQ(ds.keys_path(), fs::absolute(tmp.path()).lexically_normal());
}

TEST(datasets_dubrovnik, ADbBundleKeepingEveryCameraIsNamedByTheOriginalList) {
  TempDir tmp("dubrovnik");
  write_distribution(tmp.path());
  // Cameras a q1 b c q2 q3 as bundle.orig.out, the query ones zeroed, views renumbered.
  write_file(tmp.path() / "bundle" / "bundle.db.out",
             "# Bundle file v0.3\n6 2\n" + kA + kZeroCamera + kB + std::string(kZeroCamera) + kZeroCamera +
                 kZeroCamera + "0 0 -10\n255 0 0\n2 0 0 0 0 2 1 -20 0\n2 -1 -8\n0 0 255\n2 0 1 25 -12.5 2 0 0 -12.5\n");
  const ImportedScene in = read_dubrovnik(tmp.path());
  EXPECT_EQ(in.split.train, (std::vector<std::string>{"db/a.jpg", "db/b.jpg"}));
  EXPECT_EQ(in.split.test, (std::vector<std::string>{"query/q1.jpg", "query/q2.jpg"}));
  EXPECT_EQ(in.metadata.skipped.at("database image unregistered in bundle.db.out"), 1u);
  EXPECT_EQ(in.scene.points3D.size(), 2u);
  EXPECT_NE(in.metadata.notes.at("cameras").find("list.orig.txt"), std::string::npos);
}

TEST(datasets_dubrovnik, WithoutKeysObservationsStayAsBundlerWroteThem) {
  TempDir tmp("dubrovnik");
  write_distribution(tmp.path(), /*with_keys=*/false);
  const ImportedScene in = read_dubrovnik(tmp.path());
  EXPECT_TRUE(in.metadata.keys_dir.empty());
  const sfm::Image& b = image_named(in.scene, "db/b.jpg");
  // File order (P0 then P2), centred with y down: (x, -y).
  ASSERT_EQ(b.points2D.size(), 2u);
  EXPECT_EQ(b.points2D[0].xy, Eigen::Vector2d(-20, 0));
  EXPECT_EQ(b.points2D[1].xy, Eigen::Vector2d(0, 12.5));
  EXPECT_EQ(in.scene.cameras.at(b.camera_id).params, (std::vector<double>{100, 0, 0, 0, 0}));

  // With photos of 640 x 480: Bundler's principal point (w/2, h/2), the camera's size.
  const cv::Mat photo(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  for (const char* name : {"db/a.jpg", "db/b.jpg", "db/c.jpg", "query/q1.jpg", "query/q2.jpg", "query/q3.jpg"}) {
    fs::create_directories((tmp.path() / "photos" / name).parent_path());
    ASSERT_TRUE(cv::imwrite((tmp.path() / "photos" / name).string(), photo));
  }
  ImportOptions o;
  o.format = SourceFormat::kDubrovnik;
  o.input = tmp.path();
  o.images = tmp.path() / "photos";
  const ImportedScene with_photos = import_scene(o);
  const sfm::Image& pb = image_named(with_photos.scene, "db/b.jpg");
  const sfm::Camera& cb = with_photos.scene.cameras.at(pb.camera_id);
  EXPECT_EQ(cb.params, (std::vector<double>{100, 320, 240, 0, 0}));
  EXPECT_EQ(cb.width, 640u);
  EXPECT_EQ(pb.points2D[1].xy, Eigen::Vector2d(320, 252.5));
  EXPECT_NE(with_photos.metadata.notes.at("images_checked").find("4 listed images"), std::string::npos)
      << with_photos.metadata.notes.at("images_checked");
}

TEST(datasets_dubrovnik, DisagreeingFilesAreErrorsNamingFileAndLine) {
  struct Case {
    std::string file, text, expected;
  };
  const std::vector<Case> cases = {
      // A query image in both lists.
      {"list.db.txt", "db/a.jpg\ndb/b.jpg\nquery/q1.jpg\n", "list.query.txt: line 1: image 'query/q1.jpg' is also a database image"},
      // A name the original list lacks.
      {"list.query.txt", "query/q1.jpg\nquery/x.jpg\n", "list.query.txt: line 2: image 'query/x.jpg' is not in"},
      // A camera count that is neither list's.
      {"bundle/bundle.db.out", "# Bundle file v0.3\n2 0\n" + kA + kB, "bundle.db.out: line 2: 2 cameras, but"},
      // Key 5 of a, which has two keys.
      {"bundle/bundle.db.out",
       "# Bundle file v0.3\n3 2\n" + kA + kB + kZeroCamera +
           "0 0 -10\n255 0 0\n2 0 5 0 0 1 1 -20 0\n2 -1 -8\n0 0 255\n2 0 1 25 -12.5 1 0 0 -12.5\n",
       "bundle.db.out: line 20: point 0 (0-based) is seen by camera 0 ('db/a.jpg') at key 5, but"},
      // b's P2 observation 1 px off its key.
      {"bundle/bundle.db.out",
       "# Bundle file v0.3\n3 2\n" + kA + kB + kZeroCamera +
           "0 0 -10\n255 0 0\n2 0 0 0 0 1 1 -20 0\n2 -1 -8\n0 0 255\n2 0 1 25 -12.5 1 0 1 -12.5\n",
       "bundle.db.out: line 23: point 1 (0-based) is seen by camera 1 ('db/b.jpg') at key 0, which"},
  };
  for (const Case& c : cases) {
    TempDir tmp("dubrovnik");
    write_distribution(tmp.path());
    write_file(tmp.path() / c.file, c.text);
    const std::string e = error_of(tmp.path());
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.file << ": " << e;
  }
  {
    // A query camera registered in the training geometry (db bundle named by the full list).
    TempDir tmp("dubrovnik");
    write_distribution(tmp.path());
    write_file(tmp.path() / "bundle" / "bundle.db.out",
               "# Bundle file v0.3\n6 0\n" + kA + kQ1 + kB + kZeroCamera + kZeroCamera + kZeroCamera);
    const std::string e = error_of(tmp.path());
    EXPECT_NE(e.find("bundle.db.out: line 8: camera 1 (0-based) is query image 'query/q1.jpg', registered in the "
                     "training geometry"),
              std::string::npos)
        << e;
  }
  {
    // One key file missing while the others are there.
    TempDir tmp("dubrovnik");
    write_distribution(tmp.path());
    fs::remove(tmp.path() / "query" / "q2.key.gz");
    const std::string e = error_of(tmp.path());
    EXPECT_NE(e.find("q2.key.gz: no such key file"), std::string::npos) << e;
  }
  {
    // A missing list.
    TempDir tmp("dubrovnik");
    write_distribution(tmp.path());
    fs::remove(tmp.path() / "list.query.txt");
    EXPECT_NE(error_of(tmp.path()).find("list.query.txt: missing"), std::string::npos) << error_of(tmp.path());
  }
}

}  // namespace
}  // namespace geomloss::datasets
