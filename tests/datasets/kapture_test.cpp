// kapture 1.0 / 1.1 (datasets/kapture.h): each file's reader on the format document's own
// examples and on broken lines; poses through rigs against 4x4 matrix products; a real COLMAP
// model (colmap-kermit) written as kapture and read back equal to the model; 7-Scenes frames
// written as kapture with depth maps giving the 7-Scenes importer's geometry; trajectories
// written and read back exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "geomloss/datasets/kapture.h"
#include "geomloss/datasets/seven_scenes.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/miniatures.h"
#include "geomloss/testing/realdata.h"
#include "kapture_fixtures.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using geomloss::testing::TempDir;
using geomloss::testing::write_file;
using sfm::FormatError;

template <typename Reader>
auto read_text(const std::string& text, Reader reader) {
  std::istringstream in(text);
  return reader(in, "f.txt");
}

// The FormatError a reader throws for `text`: its line and message.
template <typename Reader>
FormatError error_of(const std::string& text, Reader reader) {
  try {
    (void)read_text(text, reader);
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no FormatError for:\n" << text;
  return FormatError("none", "none");
}

SplitNames all_train(const sfm::Scene& scene) {
  SplitNames s;
  for (const auto& [id, image] : scene.images) s.train.push_back(image.name);
  return s;
}

TEST(Kapture, VersionLine) {
  EXPECT_EQ(kapture_version("# kapture format: 1.1", "s.txt"), "1.1");
  EXPECT_EQ(kapture_version("\xEF\xBB\xBF# kapture format: 1.0\r", "s.txt"), "1.0");
  EXPECT_EQ(kapture_version("# sensor_id, name, sensor_type", "s.txt"), std::nullopt);
  // A byte order mark before the version line leaves it a comment for the readers too.
  EXPECT_EQ(read_text("\xEF\xBB\xBF# kapture format: 1.1\ncam, , camera\n", read_kapture_sensors).size(), 1u);
  try {
    (void)kapture_version("# kapture format: 2.0", "s.txt");
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.position(), 1u);
    EXPECT_THAT(e.what(), HasSubstr("expected 1.0 or 1.1"));
  }
}

// sensors.txt, rigs.txt, trajectories.txt and records_camera.txt as kapture_format.adoc shows them.
TEST(Kapture, TheFormatDocumentsExamplesRead) {
  const auto sensors = read_text(
      "# kapture format: 1.1\n# sensor_device_id, name, sensor_type, [sensor_params]+\n"
      "cam01, Hero7, camera, FULL_OPENCV, 800, 600, 600, 600, 300, 300, 0.,  0.,  0.,  0.,  0.,  0.,  0.,  0.\n"
      "depth01, kinect, camera, SIMPLE_PINHOLE, 800, 600, 600, 400, 300\n"
      "phone0, gs9, camera, SIMPLE_RADIAL, 2988, 5312, 2770, 1494, 2656, -0.035\n"
      "phone01wifi, , wifi\nlidar0, , lidar\nlidar1, , lidar\ngps1, , gnss, EPSG:4326\n",
      read_kapture_sensors);
  ASSERT_EQ(sensors.size(), 7u);
  EXPECT_EQ(sensors[0].id, "cam01");
  EXPECT_EQ(sensors[0].name, "Hero7");
  EXPECT_EQ(sensors[0].params.size(), 15u);
  EXPECT_EQ(sensors[0].params[13], "0.");
  EXPECT_EQ(sensors[3].name, "");
  EXPECT_EQ(sensors[3].type, "wifi");
  EXPECT_EQ(sensors[6].params, std::vector<std::string>{"EPSG:4326"});
  EXPECT_EQ(sensors[6].line, 9u);

  const auto rigs = read_text(
      "# kapture format: 1.1\nrig, cam01, 1, 0, 0, 0, 0, 0, 0\nrig, cam02, 1, 0, 0, 0, 10, 0, 0\n"
      "rig, phone01wifi, 1, 0, 0, 0, -10, 0, 0\n",
      read_kapture_rigs);
  ASSERT_EQ(rigs.size(), 3u);
  EXPECT_EQ(rigs[1].rig_to_sensor.t, Eigen::Vector3d(10, 0, 0));

  const auto poses = read_text(
      "# kapture format: 1.1\n0000, cam01, 1, 0, 0, 0, 0, 0, 0\n0000, cam02, 1, 0, 0, 0, 0, 0, 0\n"
      "0001, cam01, 2, 0, 0, 0, 1, 0, 0\n",
      read_kapture_trajectories);
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[2].timestamp, 1u);
  EXPECT_EQ(poses[2].world_to_device.q, Eigen::Vector4d(1, 0, 0, 0)) << "normalised";

  const auto records = read_text(
      "# kapture format: 1.1\n0000, cam01, mapping/cam_01/00001.jpg\n0000, cam02, mapping/cam_02/00001.jpg\n"
      "0001, cam01, mapping/cam_01/00003.jpg\n0001, cam02, query/query003.jpg\n",
      read_kapture_records);
  ASSERT_EQ(records.size(), 4u);
  EXPECT_EQ(records[3].path, "query/query003.jpg");

  const auto points = read_text("# kapture format: 1.1\n# X, Y, Z, [R, G, B]\n2.13521, 4.23587, 1.8745, 0, 0, 0\n"
                                "2.14789, 6.21458, 1.4578, 133, 42, 255\n1, 2, 3\n4, 5, 6, 7.0, 8, 9\n",
                                read_kapture_points3d);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ(points[1].xyz, Eigen::Vector3d(2.14789, 6.21458, 1.4578));
  EXPECT_EQ(points[1].rgb[2], 255);
  EXPECT_EQ(points[3].rgb[0], 7) << "kapture writes colours as reals";

  const auto v11 = read_text(
      "# kapture format: 1.1\n0, r2d2_WASF-N8_20k, cam_01/00002.jpg, 152, cam_01/00005.jpg, 1564\n"
      "0, d2_tf, cam_01/00002.jpg, 445, cam_01/00005.jpg, 2543\n",
      [](std::istream& in, const std::string& p) { return read_kapture_observations(in, p, std::string("1.1")); });
  ASSERT_EQ(v11.size(), 4u);
  EXPECT_EQ(v11[2].keypoints_type, "d2_tf");
  EXPECT_EQ(v11[3].keypoint, 2543u);
  const auto v10 = read_text("0, image1.jpg, 0, image2.jpg, 0\n2, image1.jpg, 2, image2.jpg, 3\n",
                             [](std::istream& in, const std::string& p) { return read_kapture_observations(in, p, std::nullopt); });
  ASSERT_EQ(v10.size(), 4u);
  EXPECT_EQ(v10[3].image_path, "image2.jpg");
  EXPECT_EQ(v10[3].keypoint, 3u);
  EXPECT_EQ(v10[3].keypoints_type, "");

  const auto type = read_text("# kapture format: 1.1\n# name, dtype, dsize\nSIFT, float32, 4\n", read_kapture_keypoints_type);
  EXPECT_EQ(type.dtype, "float32");
  EXPECT_EQ(type.dsize, 4u);
}

TEST(Kapture, BrokenLinesNameTheLineAndField) {
  struct Case {
    std::string text;
    std::function<void(std::istream&, const std::string&)> reader;
    std::uint64_t line;
    std::string message;
  };
  const auto traj = [](std::istream& in, const std::string& p) { (void)read_kapture_trajectories(in, p); };
  const auto rec = [](std::istream& in, const std::string& p) { (void)read_kapture_records(in, p); };
  const auto sens = [](std::istream& in, const std::string& p) { (void)read_kapture_sensors(in, p); };
  const auto pts = [](std::istream& in, const std::string& p) { (void)read_kapture_points3d(in, p); };
  const auto obs = [](std::istream& in, const std::string& p) { (void)read_kapture_observations(in, p, std::string("1.1")); };
  const auto kpt = [](std::istream& in, const std::string& p) { (void)read_kapture_keypoints_type(in, p); };
  const std::vector<Case> cases = {
      {"# h\n0, cam, 1, 0, 0, 0, 0, 0\n", traj, 2, "expected 9 fields"},
      {"0, cam, 0, 0, 0, 0, 0, 0, 0\n", traj, 1, "cannot be normalised"},
      {"0, cam, 1, 0, 0, 0, 0, 0, nan\n", traj, 1, "field 9 'nan': expected a finite number (tz)"},
      {"-1, cam, 1, 0, 0, 0, 0, 0, 0\n", traj, 1, "field 1 '-1': expected a non-negative integer"},
      {"0, cam, 1, 0, 0, 0, 0, 0, 0\n\n0, cam, 1, 0, 0, 0, 1, 0, 0\n", traj, 3, "second pose at timestamp 0"},
      {"0, , 1, 0, 0, 0, 0, 0, 0\n", traj, 1, "expected a non-empty device id"},
      {"0, cam, /abs/a.jpg\n", rec, 1, "relative to records_data"},
      {"0, cam, ../../outside.jpg\n", rec, 1, "no empty, '.' or '..' part"},
      {"0, cam, a/./b.jpg\n", rec, 1, "no empty, '.' or '..' part"},
      {"0, cam, a//b.jpg\n", rec, 1, "no empty, '.' or '..' part"},
      {"0, cam, a.jpg\n0, cam, b.jpg\n", rec, 2, "second record at timestamp 0"},
      {"0, cam, a.jpg\n1, cam, a.jpg\n", rec, 2, "not recorded before"},
      {"0, cam\n", rec, 1, "expected 3 fields"},
      {"cam, , camera\ncam, , camera\n", sens, 2, "not listed before"},
      {"cam\n", sens, 1, "at least 3 fields"},
      {"1, 2, 3, 4\n", pts, 1, "expected 3 or 6 fields"},
      {"1, 2, 3, 4, 5, 256\n", pts, 1, "whole number in [0, 255] (B)"},
      {"0, sift, a.jpg\n", obs, 1, "pairs of image_path, feature_id"},
      {"0, sift, a.jpg, -3\n", obs, 1, "field 4 '-3'"},
      {"SIFT, complex64, 4\n", kpt, 1, "a numpy dtype"},
      {"SIFT, float32, 1\n", kpt, 1, "2 to 4096 numbers"},
  };
  for (const Case& c : cases) {
    try {
      std::istringstream in(c.text);
      c.reader(in, "f.txt");
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.path(), "f.txt");
      EXPECT_EQ(e.position(), c.line) << c.text << e.what();
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.text;
    }
  }
}

TEST(Kapture, KeypointAndDepthFilesAreCheckedBySize) {
  KaptureKeypointsType type{"SIFT", "float32", 4};
  const float rows[8] = {1.5f, 2.5f, 1, 0, 10.25f, 20.75f, 1, 0};
  const std::string bytes(reinterpret_cast<const char*>(rows), sizeof rows);
  const auto xy = read_kapture_keypoints(bytes, type, "a.kpt");
  ASSERT_EQ(xy.size(), 2u);
  EXPECT_EQ(xy[1], Eigen::Vector2d(10.25, 20.75));
  EXPECT_THROW((void)read_kapture_keypoints(bytes.substr(1), type, "a.kpt"), FormatError);
  type = {"r2d2", "float16", 3};
  const std::uint16_t half[3] = {0x3e00, 0xc500, 0};  // 1.5, -5
  EXPECT_EQ(read_kapture_keypoints(std::string(reinterpret_cast<const char*>(half), 6), type, "b.kpt")[0],
            Eigen::Vector2d(1.5, -5));
  EXPECT_EQ(read_kapture_depth(std::string(4 * 6, '\0'), 3, 2, "d.depth").size(), 6u);
  try {
    (void)read_kapture_depth(std::string(20, '\0'), 3, 2, "d.depth");
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("expected 3 x 2 float32 depths (24 bytes)"));
  }
}

// Two cameras on a rig posed by the rig's trajectory: each image's world-to-camera is rig to sensor
// after world to rig, computed here with 4x4 matrices.
TEST(Kapture, RigCamerasArePosedThroughTheirRig) {
  TempDir tmp("kapture_rig");
  const fs::path k = tmp.path() / "k";
  write_file(k / "sensors" / "sensors.txt",
             "# kapture format: 1.1\nleft, , camera, PINHOLE, 640, 480, 500, 500, 320, 240\n"
             "right, , camera, SIMPLE_PINHOLE, 640, 480, 510, 320, 240\nimu, , accelerometer\n");
  // right: rotated 90 degrees about y, 0.3 m to the side.
  write_file(k / "sensors" / "rigs.txt",
             "rig, left, 1, 0, 0, 0, 0, 0, 0\nrig, right, 0.70710678118654752, 0, 0.70710678118654752, 0, -0.3, 0, 0.1\n");
  write_file(k / "sensors" / "trajectories.txt",
             "5, rig, 0.9238795325112867, 0.3826834323650898, 0, 0, 1, 2, 3\n"
             "6, rig, 0.5, 0.5, 0.5, 0.5, -4, 0, 2\n"
             "7, left, 0, 0, 1, 0, 0.5, 0.5, 0.5\n");
  write_file(k / "sensors" / "records_camera.txt",
             "5, left, a/5.jpg\n5, right, b/5.jpg\n6, left, a/6.jpg\n6, right, b/6.jpg\n7, left, a/7.jpg\n"
             "8, left, a/8.jpg\n");
  const ImportedScene s = read_kapture(k, {}, all_train);
  ASSERT_EQ(s.scene.images.size(), 5u);
  ASSERT_EQ(s.metadata.skipped.size(), 1u);
  EXPECT_EQ(s.metadata.skipped.begin()->second, 1u) << "a/8.jpg has no pose";
  EXPECT_EQ(s.scene.cameras.size(), 2u);

  const auto matrix = [](double w, double x, double y, double z, Eigen::Vector3d t) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
    m.topRightCorner<3, 1>() = t;
    return m;
  };
  const double h = std::sqrt(0.5);
  const Eigen::Matrix4d rig_to_right = matrix(h, 0, h, 0, {-0.3, 0, 0.1});
  const std::map<std::string, Eigen::Matrix4d> expected = {
      {"a/5.jpg", matrix(0.9238795325112867, 0.3826834323650898, 0, 0, {1, 2, 3})},
      {"b/5.jpg", rig_to_right * matrix(0.9238795325112867, 0.3826834323650898, 0, 0, {1, 2, 3})},
      {"a/6.jpg", matrix(0.5, 0.5, 0.5, 0.5, {-4, 0, 2})},
      {"b/6.jpg", rig_to_right * matrix(0.5, 0.5, 0.5, 0.5, {-4, 0, 2})},
      {"a/7.jpg", matrix(0, 0, 1, 0, {0.5, 0.5, 0.5})},
  };
  for (const auto& [id, image] : s.scene.images) {
    const Eigen::Matrix4d got = geomloss::testing::world_to_camera(image);
    EXPECT_LT((got - expected.at(image.name)).cwiseAbs().maxCoeff(), 1e-12) << image.name << "\n" << got;
    EXPECT_GE(image.q[0], 0) << "labels on the w >= 0 hemisphere";
  }
  EXPECT_EQ(s.scene.cameras.at(s.scene.images.at(2).camera_id).params, (std::vector<double>{510, 320, 240}));
  EXPECT_EQ(s.metadata.units, "metres");

  // A record of a sensor that is not a camera, a trajectory of an unknown device.
  write_file(k / "sensors" / "records_camera.txt", "5, left, a/5.jpg\n5, imu, c/5.jpg\n");
  try {
    (void)read_kapture(k, {}, all_train);
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.path(), (k / "sensors" / "records_camera.txt").string());
    EXPECT_EQ(e.position(), 2u);
    EXPECT_THAT(e.what(), HasSubstr("is a accelerometer sensor, expected a camera"));
  }
  write_file(k / "sensors" / "records_camera.txt", "5, left, a/5.jpg\n");
  write_file(k / "sensors" / "trajectories.txt", "5, rig, 1, 0, 0, 0, 0, 0, 0\n5, car, 1, 0, 0, 0, 0, 0, 0\n");
  try {
    (void)read_kapture(k, {}, all_train);
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_EQ(e.position(), 2u);
    EXPECT_THAT(e.what(), HasSubstr("neither a sensor of sensors.txt nor a rig"));
  }
  EXPECT_THROW((void)read_kapture(tmp.path() / "none", {}, all_train), FormatError);
}

// The real COLMAP reconstruction of the kermit photos, written as kapture (mapping: 3 of every 4
// images, with the reconstruction; query: the rest) and read back: the same poses, points and
// observations as the model, in both format versions and through a rig.
TEST(Kapture, RealColmapModelWrittenAsKaptureReadsBackEqual) {
  REQUIRE_REALDATA("colmap-kermit");
  const sfm::Scene model = sfm::read_colmap_model(set / "bin");
  std::set<std::string> query;
  for (const auto& [id, image] : model.images) {
    if (id % 4 == 0) query.insert(image.name);
  }
  ASSERT_FALSE(query.empty());
  std::vector<sfm::point3D_t> model_ids;  // kapture's point i is the model's i-th
  for (const auto& [id, p] : model.points3D) model_ids.push_back(id);
  Eigen::Matrix4d rig = Eigen::Matrix4d::Identity();
  rig.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  rig.topRightCorner<3, 1>() = Eigen::Vector3d(0.1, -0.2, 0.05);

  for (const std::string version : {"1.1", "1.0", ""}) {
    for (const bool with_rig : {false, true}) {
      SCOPED_TRACE("version '" + version + "', rig " + std::to_string(with_rig));
      TempDir tmp("kapture_kermit");
      geomloss::testing::KaptureFixtureOptions o;
      o.version = version;
      if (with_rig) o.rig_to_sensor = rig;
      // Two real records_data folders: the mapping's and the query's photos apart.
      fs::create_directories(tmp.path() / "mapping-photos");
      fs::create_directories(tmp.path() / "query-photos");
      geomloss::testing::write_kapture(model, tmp.path() / "mapping", o,
                                       [&](const sfm::Image& im) { return query.count(im.name) == 0; },
                                       tmp.path() / "mapping-photos");
      o.reconstruction = false;
      geomloss::testing::write_kapture(model, tmp.path() / "query", o,
                                       [&](const sfm::Image& im) { return query.count(im.name) != 0; },
                                       tmp.path() / "query-photos");
      const ImportedScene s = read_kapture(tmp.path(), {}, all_train);
      EXPECT_EQ(s.split.train.size() + s.split.test.size(), model.images.size());
      EXPECT_EQ(std::set<std::string>(s.split.test.begin(), s.split.test.end()), query);
      EXPECT_EQ(s.metadata.images_dir, "images") << "two records_data folders: links";
      ASSERT_EQ(s.image_links.size(), model.images.size());
      for (const auto& [name, file] : s.image_links) {
        const fs::path folder = query.count(name) != 0 ? "query" : "mapping";
        EXPECT_EQ(file, fs::absolute(tmp.path() / folder / "sensors" / "records_data" / name).lexically_normal()) << name;
      }

      std::map<std::string, const sfm::Image*> by_name;
      for (const auto& [id, image] : s.scene.images) by_name[image.name] = &image;
      std::size_t mapping_observations = 0;
      for (const auto& [id, truth] : model.images) {
        const sfm::Image& got = *by_name.at(truth.name);
        EXPECT_LT((geomloss::testing::world_to_camera(got) - geomloss::testing::world_to_camera(truth)).cwiseAbs().maxCoeff(), 1e-9)
            << truth.name;
        const sfm::Camera& c = s.scene.cameras.at(got.camera_id);
        EXPECT_EQ(c.params, model.cameras.at(truth.camera_id).params);
        if (query.count(truth.name) != 0) {
          EXPECT_TRUE(got.points2D.empty()) << "the query kapture has no reconstruction";
          continue;
        }
        // Every observation of a 3-D point at its keypoint's pixel (float32 in the .kpt file); COLMAP
        // keeps a point that two keypoints of one image observe twice.
        std::map<sfm::point3D_t, std::vector<Eigen::Vector2d>> want, have;
        for (const auto& p : truth.points2D) {
          if (p.has_point3D()) want[p.point3D_id].push_back(p.xy);
        }
        for (const auto& p : got.points2D) {
          const sfm::point3D_t model_id = model_ids.at(p.point3D_id - 1);
          have[model_id].push_back(p.xy);
          EXPECT_EQ(s.scene.points3D.at(p.point3D_id).xyz, model.points3D.at(model_id).xyz);
        }
        mapping_observations += got.points2D.size();
        ASSERT_EQ(have.size(), want.size()) << truth.name;
        for (auto& [id, xys] : want) {
          std::vector<Eigen::Vector2d>& other = have.at(id);
          ASSERT_EQ(other.size(), xys.size()) << truth.name << " point " << id;
          const auto by_x = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x(); };
          std::sort(xys.begin(), xys.end(), by_x);
          std::sort(other.begin(), other.end(), by_x);
          for (std::size_t i = 0; i < xys.size(); ++i) EXPECT_LT((other[i] - xys[i]).norm(), 1e-3) << truth.name << " point " << id;
        }
      }
      std::uint64_t observations = 0;
      for (const auto& [id, p] : s.scene.points3D) observations += p.track.size();
      EXPECT_EQ(observations, mapping_observations);
    }
  }
}

// The imported 7-Scenes frames of `truth` (read from `seven`) written as mapping/ + query/ kaptures
// at `k`: camera "kinect" and depth sensor "kinect_depth" (the same pinhole) on one rig posed by
// the frames' poses, the depth sensor at rig-to-sensor translation `depth_t` ("tx, ty, tz"), depth
// as float32 metres.
void write_seven_scenes_as_kapture(const ImportedScene& truth, const fs::path& seven, const fs::path& k,
                                   const std::string& depth_t) {
  std::string sensors = "# kapture format: 1.1\nkinect, , camera, PINHOLE, 640, 480, 585, 585, 320, 240\n"
                        "kinect_depth, , depth, PINHOLE, 640, 480, 585, 585, 320, 240\n";
  const std::string rigs = "kinect_rig, kinect, 1, 0, 0, 0, 0, 0, 0\nkinect_rig, kinect_depth, 1, 0, 0, 0, " + depth_t + "\n";
  for (const char* part : {"mapping", "query"}) {
    write_file(k / part / "sensors" / "sensors.txt", sensors);
    write_file(k / part / "sensors" / "rigs.txt", rigs);
  }
  std::map<std::string, std::string> trajectories, records, depths;
  std::uint64_t ts = 0;
  for (const auto& [id, image] : truth.scene.images) {
    const bool test = std::find(truth.split.test.begin(), truth.split.test.end(), image.name) != truth.split.test.end();
    const std::string part = test ? "query" : "mapping";
    const std::string stem = image.name.substr(0, image.name.size() - std::string(".color.png").size());
    trajectories[part] += std::to_string(ts) + ", kinect_rig, " + geomloss::testing::kapture_pose(geomloss::testing::world_to_camera(image)) + "\n";
    records[part] += std::to_string(ts) + ", kinect, " + image.name + "\n";
    depths[part] += std::to_string(ts) + ", kinect_depth, " + stem + ".depth\n";
    fs::create_directories((k / part / "sensors" / "records_data" / image.name).parent_path());
    fs::copy_file(seven / image.name, k / part / "sensors" / "records_data" / image.name);
    const cv::Mat mm = cv::imread((seven / (stem + ".depth.png")).string(), cv::IMREAD_UNCHANGED);
    std::vector<float> metres(mm.total());
    for (std::size_t i = 0; i < metres.size(); ++i) metres[i] = static_cast<float>(mm.ptr<std::uint16_t>()[i] / 1000.0);
    write_file(k / part / "sensors" / "records_data" / (stem + ".depth"),
               std::string(reinterpret_cast<const char*>(metres.data()), metres.size() * sizeof(float)));
    ++ts;
  }
  for (const char* part : {"mapping", "query"}) {
    write_file(k / part / "sensors" / "trajectories.txt", trajectories[part]);
    write_file(k / part / "sensors" / "records_camera.txt", records[part]);
    write_file(k / part / "sensors" / "records_depth.txt", depths[part]);
  }
}

// 7-Scenes frames (the miniature) written again as kapture: the camera and a depth sensor of the
// same pinhole on one rig, depth as float32 metres. The kapture import gives the 7-Scenes
// importer's labels, points (to float precision) and observations.
TEST(Kapture, DepthMapsGiveTheSevenScenesGeometry) {
  TempDir tmp("kapture_depth");
  const fs::path seven = tmp.path() / "seven", k = tmp.path() / "k";
  geomloss::testing::write_seven_scenes(seven, 6, 3);
  SevenScenesOptions so;
  so.frame_stride = 2;
  so.max_observations_per_image = 50;
  const ImportedScene truth = read_seven_scenes(seven, so);

  write_seven_scenes_as_kapture(truth, seven, k, "0, 0, 0");
  KaptureOptions ko;
  ko.frame_stride = so.frame_stride;
  ko.max_observations_per_image = so.max_observations_per_image;
  const ImportedScene s = read_kapture(k, ko, all_train);
  EXPECT_EQ(s.split.train, truth.split.train);
  EXPECT_EQ(s.split.test, truth.split.test);
  ASSERT_EQ(s.scene.points3D.size(), truth.scene.points3D.size());
  ASSERT_FALSE(s.scene.points3D.empty());
  for (const auto& [id, p] : truth.scene.points3D) {
    EXPECT_LT((s.scene.points3D.at(id).xyz - p.xyz).norm(), 1e-6) << id;
    EXPECT_EQ(s.scene.points3D.at(id).rgb, p.rgb) << "colours from the camera images";
    EXPECT_EQ(s.scene.points3D.at(id).track.size(), p.track.size()) << id;
  }
  for (const auto& [id, image] : truth.scene.images) {
    EXPECT_EQ(s.scene.images.at(id).points2D.size(), image.points2D.size()) << image.name;
  }
  EXPECT_THAT(s.metadata.notes.at("geometry"), HasSubstr("depth maps of every 2th training image"));

  // A depth map of the wrong size names its file.
  write_file(k / "mapping" / "sensors" / "records_data" / "seq-01" / "frame-000000.depth", std::string(16, '\0'));
  try {
    (void)read_kapture(k, ko, all_train);
    ADD_FAILURE();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.path(), HasSubstr("frame-000000.depth"));
    EXPECT_THAT(e.what(), HasSubstr("expected 640 x 480 float32 depths"));
  }
}

// The depth sensor 0.5 m behind the camera on their rig (rig to depth t = (0, 0, 0.5), the camera at
// the rig): the miniature's wall, 2 m from the depth sensor, lies 1.5 m in front of the camera. So
// the points are back-projected through the depth sensor's own pose (world z = 1.5 here, where the
// camera's pose would give 2), and an image observes them only when the depth test is made in the
// depth sensor's frame (in the camera's, |1.5 - 2| fails the 5 cm tolerance).
TEST(Kapture, DepthMapsAreBackProjectedFromTheirOwnSensor) {
  TempDir tmp("kapture_depth_offset");
  const fs::path seven = tmp.path() / "seven", k = tmp.path() / "k";
  geomloss::testing::write_seven_scenes(seven, 4, 2);
  SevenScenesOptions so;
  so.frame_stride = 1;
  const ImportedScene truth = read_seven_scenes(seven, so);
  write_seven_scenes_as_kapture(truth, seven, k, "0, 0, 0.5");
  KaptureOptions ko;
  ko.frame_stride = 1;
  const ImportedScene s = read_kapture(k, ko, all_train);
  ASSERT_FALSE(s.scene.points3D.empty());
  for (const auto& [id, p] : s.scene.points3D) EXPECT_NEAR(p.xyz.z(), 1.5, 1e-6) << id;
  std::size_t observations = 0;
  for (const auto& [id, image] : s.scene.images) observations += image.points2D.size();
  EXPECT_GT(observations, 0u);
}

// What a kapture cannot mean is refused, naming the file and line: a name in both mapping and
// query (posed or not), a mapping observation of a query image, an observation that would need a
// projection its camera model lacks.
TEST(Kapture, InconsistentKapturesAreRefused) {
  TempDir tmp("kapture_refused");
  const fs::path k = tmp.path() / "k";
  const auto part = [&](const char* name, const std::string& camera, const std::string& records,
                        const std::string& trajectories) {
    write_file(k / name / "sensors" / "sensors.txt", "cam, , camera, " + camera + "\n");
    write_file(k / name / "sensors" / "records_camera.txt", records);
    write_file(k / name / "sensors" / "trajectories.txt", trajectories);
  };
  const auto error_of_import = [&]() -> std::string {
    try {
      (void)read_kapture(k, {}, all_train);
    } catch (const FormatError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string pinhole = "PINHOLE, 640, 480, 500, 500, 320, 240";
  part("mapping", pinhole, "1, cam, a.jpg\n2, cam, b.jpg\n", "2, cam, 1, 0, 0, 0, 0, 0, 0\n");
  part("query", pinhole, "3, cam, a.jpg\n", "3, cam, 1, 0, 0, 0, 0, 0, 1\n");
  EXPECT_THAT(error_of_import(), HasSubstr("query/sensors/records_camera.txt: line 1: a.jpg is also an image of"))
      << "mapping's a.jpg has no pose, but its name is taken";

  part("query", pinhole, "3, cam, q.jpg\n", "3, cam, 1, 0, 0, 0, 0, 0, 1\n");
  write_file(k / "mapping" / "reconstruction" / "points3d.txt", "0, 0, 5\n");
  write_file(k / "mapping" / "reconstruction" / "observations.txt", "0, sift, b.jpg, 0, q.jpg, 0\n");
  EXPECT_THAT(error_of_import(), HasSubstr("observations.txt: line 1: q.jpg is not an image of"));

  write_file(k / "mapping" / "reconstruction" / "observations.txt", "0, sift, b.jpg, 0\n");
  EXPECT_EQ(read_kapture(k, {}, all_train).scene.points3D.size(), 1u) << "placed at its projection, (320, 240)";
  part("mapping", "FULL_OPENCV, 640, 480, 500, 500, 320, 240, 0, 0, 0, 0, 0, 0, 0, 0", "2, cam, b.jpg\n",
       "2, cam, 1, 0, 0, 0, 0, 0, 0\n");
  EXPECT_THAT(error_of_import(), HasSubstr("its FULL_OPENCV camera cannot place the observation by projection"));
}

// A dataset's labels written as query trajectories read back as the query's trajectories.
TEST(Kapture, TrajectoriesWrittenReadBackExactly) {
  TempDir tmp("kapture_traj");
  std::vector<KaptureTrajectory> poses;
  for (int i = 0; i < 20; ++i) {
    KaptureTrajectory p;
    p.timestamp = 1000u + static_cast<unsigned>(i);
    p.device_id = "cam" + std::to_string(i % 3);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(1, i, 2).normalized()));
    p.world_to_device.q = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    p.world_to_device.t = Eigen::Vector3d(0.1 * i, -1.0 / (i + 1), 1e-9 * i);
    poses.push_back(p);
  }
  write_kapture_trajectories(tmp.path() / "trajectories.txt", poses);
  std::ifstream in(tmp.path() / "trajectories.txt");
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(kapture_version(first, "t"), "1.1");
  in.seekg(0);
  const auto back = read_kapture_trajectories(in, "t");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].timestamp, poses[i].timestamp);
    EXPECT_EQ(back[i].device_id, poses[i].device_id);
    EXPECT_LT((back[i].world_to_device.q - poses[i].world_to_device.q).norm(), 1e-15);
    EXPECT_EQ(back[i].world_to_device.t, poses[i].world_to_device.t);
  }
  poses[0].device_id = "a,b";
  EXPECT_THROW(write_kapture_trajectories(tmp.path() / "bad.txt", poses), std::invalid_argument);
}

}  // namespace
}  // namespace geomloss::datasets
