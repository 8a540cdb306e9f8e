// VisualSFM NVM_V3 reader: hand-made files (FixedK, several models, PLY trailer, TABs, names
// with directories and blanks, CRLF), both measurement origins, every bad-input case with
// its file and line, a truncation sweep, and real files ($GEOMLOSS_REALDATA: VisualSFM's
// nvm-pic22, and COLMAP 3.8's NVM exports checked against the binary models they came from).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <streambuf>

#include <unistd.h>

#include "geomloss/quaternion.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/testing/prefixes.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

namespace fs = std::filesystem;

NvmFile parse(const std::string& text, const NvmReadOptions& options = {}) {
  std::istringstream in(text, std::ios::binary);
  return read_nvm(in, "mem/model.nvm", options);
}

double rotation_angle(const std::array<double, 4>& a, const std::array<double, 4>& b) {
  return quaternion_angle_rad(a.data(), b.data());
}

// Two cameras: "a.jpg" at centre (1, 2, 3) with the identity rotation; "dir/b.jpg" rotated
// 90 degrees about y (q = (c, 0, c, 0), c = sqrt(1/2)) at centre (0, 0, -5).
const char* const kTwoCameras =
    "2\n"
    "a.jpg 500 1 0 0 0 1 2 3 0.1 0\n"
    "dir/b.jpg 600 0.70710678118654757 0 0.70710678118654757 0 0 0 -5 -0.2 0\n";
const char* const kTwoPoints =
    "2\n"
    "0.5 0.25 1 10 20 30 2 0 7 12.5 -3.25 1 9 -1 2\n"
    "-1 0 4 255 0 1 1 1 3 100 50\n";

std::string simple_file() { return std::string("NVM_V3\n\n") + kTwoCameras + "\n" + kTwoPoints; }

TEST(sfm_nvm_io, CamerasPosesAndPoints) {
  NvmReadOptions options;
  options.image_sizes = {{"a.jpg", {640, 480}}, {"dir/b.jpg", {1000, 801}}};
  const NvmFile file = parse(simple_file(), options);
  EXPECT_FALSE(file.fixed_k);
  EXPECT_FALSE(file.has_end_marker);
  ASSERT_EQ(file.models.size(), 1u);
  const NvmModel& m = file.models[0];
  EXPECT_EQ(m.line, 3u);
  EXPECT_TRUE(m.images_without_principal_point.empty());
  const Scene& s = m.scene;
  ASSERT_EQ(s.images.size(), 2u);
  ASSERT_EQ(s.cameras.size(), 2u);
  ASSERT_EQ(s.points3D.size(), 2u);
  EXPECT_NO_THROW(check_consistency(s));

  const Image& a = s.images.at(1);
  EXPECT_EQ(a.name, "a.jpg");
  EXPECT_EQ(a.camera_id, 1u);
  EXPECT_EQ(a.q, (std::array<double, 4>{1, 0, 0, 0}));
  EXPECT_EQ(a.t, Eigen::Vector3d(-1, -2, -3));  // t = -R c
  EXPECT_EQ(a.centre(), Eigen::Vector3d(1, 2, 3));
  const Camera& ca = s.cameras.at(1);
  EXPECT_EQ(ca.model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(ca.width, 640u);
  EXPECT_EQ(ca.height, 480u);
  EXPECT_EQ(ca.params, (std::vector<double>{500, 320, 240, -0.1}));  // k = -r

  const Image& b = s.images.at(2);
  EXPECT_EQ(b.name, "dir/b.jpg");
  const double c = std::sqrt(0.5);
  EXPECT_EQ(b.q, (std::array<double, 4>{0.70710678118654757, 0, 0.70710678118654757, 0}));
  // R(q) is +90 degrees about y: x -> -z, z -> x. World point (0, 0, -5) + (1, 0, 0) is in front.
  Eigen::Matrix3d R;
  R << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  EXPECT_LT((b.rotation() - R).norm(), 1e-14) << c;
  EXPECT_LT((b.centre() - Eigen::Vector3d(0, 0, -5)).norm(), 1e-14);
  EXPECT_LT((b.t - Eigen::Vector3d(5, 0, 0)).norm(), 1e-14);  // t = -R c
  EXPECT_EQ(s.cameras.at(2).params, (std::vector<double>{600, 500, 400.5, 0.2}));

  // Point 1: observed in camera 0 (feature 7) and camera 1 (feature 9).
  const Point3D& p1 = s.points3D.at(1);
  EXPECT_EQ(p1.xyz, Eigen::Vector3d(0.5, 0.25, 1));
  EXPECT_EQ(p1.rgb, (std::array<std::uint8_t, 3>{10, 20, 30}));
  EXPECT_EQ(p1.error, -1);
  ASSERT_EQ(p1.track.size(), 2u);
  EXPECT_EQ(p1.track[0], (TrackElement{1, 0}));
  EXPECT_EQ(p1.track[1], (TrackElement{2, 0}));
  const Point3D& p2 = s.points3D.at(2);
  EXPECT_EQ(p2.rgb, (std::array<std::uint8_t, 3>{255, 0, 1}));
  ASSERT_EQ(p2.track.size(), 1u);
  EXPECT_EQ(p2.track[0], (TrackElement{2, 1}));

  // kPrincipalPoint: pixel = measurement + (w/2, h/2), exactly.
  ASSERT_EQ(a.points2D.size(), 1u);
  EXPECT_EQ(a.points2D[0].xy, Eigen::Vector2d(320 + 12.5, 240 - 3.25));
  EXPECT_EQ(a.points2D[0].point3D_id, 1u);
  ASSERT_EQ(b.points2D.size(), 2u);
  EXPECT_EQ(b.points2D[0].xy, Eigen::Vector2d(500 - 1, 400.5 + 2));
  EXPECT_EQ(b.points2D[1].xy, Eigen::Vector2d(500 + 100, 400.5 + 50));
  EXPECT_EQ(b.points2D[1].point3D_id, 2u);
  EXPECT_EQ(m.feature_indices.at(1), (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(m.feature_indices.at(2), (std::vector<std::uint64_t>{9, 3}));

  // kTopLeft: the measurements are the pixels.
  options.measurement_origin = NvmMeasurementOrigin::kTopLeft;
  const Scene s2 = parse(simple_file(), options).models.at(0).scene;
  EXPECT_EQ(s2.images.at(1).points2D[0].xy, Eigen::Vector2d(12.5, -3.25));
  EXPECT_EQ(s2.images.at(2).points2D[0].xy, Eigen::Vector2d(-1, 2));
  EXPECT_EQ(s2.images.at(2).points2D[1].xy, Eigen::Vector2d(100, 50));
  EXPECT_EQ(s2.cameras.at(2).params, (std::vector<double>{600, 500, 400.5, 0.2}));
}

TEST(sfm_nvm_io, WithoutImageSizesThePrincipalPointIsZero) {
  NvmReadOptions options;
  options.image_sizes = {{"a.jpg", {640, 480}}};  // b's size unknown
  const NvmModel m = parse(simple_file(), options).models.at(0);
  EXPECT_EQ(m.images_without_principal_point, (std::vector<image_t>{2}));
  const Camera& cb = m.scene.cameras.at(2);
  EXPECT_EQ(cb.width, 0u);
  EXPECT_EQ(cb.height, 0u);
  EXPECT_EQ(cb.params, (std::vector<double>{600, 0, 0, 0.2}));
  // Measurements stay relative to the (unknown) principal point, which the camera's (0, 0)
  // matches.
  EXPECT_EQ(m.scene.images.at(2).points2D[1].xy, Eigen::Vector2d(100, 50));
  EXPECT_EQ(m.scene.images.at(1).points2D[0].xy, Eigen::Vector2d(332.5, 236.75));
  EXPECT_EQ(parse(simple_file()).models.at(0).images_without_principal_point,
            (std::vector<image_t>{1, 2}));
}

// A world point seen by a NVM camera with r = 0: the VisualSFM measurement f (X/Z, Y/Z),
// relative to the principal point, must be where our converted pose projects the point.
TEST(sfm_nvm_io, ConvertedPoseReprojectsTheMeasurement) {
  const std::array<double, 4> q = {0.9, -0.2, 0.3, 0.1};  // not unit: R(q / |q|)
  const Eigen::Vector3d centre(0.3, -1.2, -4);
  const Eigen::Vector3d X(0.4, 0.7, 2.5);
  Image probe;
  probe.q = q;
  const Eigen::Vector3d P = probe.rotation() * (X - centre);
  ASSERT_GT(P.z(), 0);
  const double f = 700;
  const double mx = f * P.x() / P.z(), my = f * P.y() / P.z();
  std::ostringstream text;
  text.precision(17);
  text << "NVM_V3\n1\nimg.png " << f << ' ' << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3]
       << ' ' << centre.x() << ' ' << centre.y() << ' ' << centre.z() << " 0 0\n1\n"
       << X.x() << ' ' << X.y() << ' ' << X.z() << " 1 2 3 1 0 42 " << mx << ' ' << my << '\n';
  NvmReadOptions options;
  options.image_sizes = {{"img.png", {1280, 720}}};
  const Scene s = parse(text.str(), options).models.at(0).scene;
  const Image& im = s.images.at(1);
  EXPECT_EQ(im.q, q);  // kept as written
  const std::optional<Eigen::Vector2d> px = project(s.cameras.at(1), im, X);
  ASSERT_TRUE(px);
  EXPECT_LT((*px - im.points2D.at(0).xy).norm(), 1e-9);
  EXPECT_LT((*px - Eigen::Vector2d(640 + mx, 360 + my)).norm(), 1e-9);
}

TEST(sfm_nvm_io, FixedKHeader) {
  const std::string body = std::string("\n") + kTwoCameras + kTwoPoints;
  // fx = fy: SIMPLE_RADIAL with the header's focal and principal point; sizes not needed.
  NvmFile file = parse("NVM_V3 FixedK 510 321.5 510 239.5\n" + body);
  ASSERT_TRUE(file.fixed_k);
  EXPECT_EQ(file.fixed_k->fx, 510);
  EXPECT_EQ(file.fixed_k->cx, 321.5);
  EXPECT_EQ(file.fixed_k->fy, 510);
  EXPECT_EQ(file.fixed_k->cy, 239.5);
  EXPECT_FALSE(file.fixed_k->r);
  const NvmModel& m = file.models.at(0);
  EXPECT_TRUE(m.images_without_principal_point.empty());
  EXPECT_EQ(m.scene.cameras.at(1).params, (std::vector<double>{510, 321.5, 239.5, -0.1}));
  EXPECT_EQ(m.scene.images.at(1).points2D[0].xy, Eigen::Vector2d(321.5 + 12.5, 239.5 - 3.25));

  // fx != fy: OPENCV (fx, fy, cx, cy, k1 = -r, 0, 0, 0); a fifth number r is kept; TABs.
  file = parse("NVM_V3\tFixedK\t500 320\t505   240 0.25 \n" + body);
  ASSERT_TRUE(file.fixed_k);
  ASSERT_TRUE(file.fixed_k->r);
  EXPECT_EQ(*file.fixed_k->r, 0.25);
  const Camera& cam = file.models.at(0).scene.cameras.at(2);
  EXPECT_EQ(cam.model, CameraModelId::kOpenCV);
  EXPECT_EQ(cam.params, (std::vector<double>{500, 505, 320, 240, 0.2, 0, 0, 0}));
}

// Two models, the "0" end marker and the PLY trailer as VisualSFM writes them, with TABs,
// CRLF, blank lines holding blanks, a trailing blank after the header, names with
// directories and blanks.
TEST(sfm_nvm_io, TwoModelsPlyTrailerTabsCrlfAndNames) {
  const std::string text =
      "NVM_V3 \r\n"
      " \r\n"
      "3\r\n"
      "photos/day 1/IMG 0001.JPG\t2685.5 1 0 0 0 0 0 0 0 0 \r\n"
      "C:\\data\\x.jpg\t\t2000 1 0 0 0 1 0 0 0.01 0\r\n"
      "  lead.jpg 1500 0 1 0 0 0 1 0 0 0\r\n"
      "\r\n"
      "1\r\n"
      "1 2 3\t4 5 6 3 0 11 1.5 2.5 1 12 -1.5 -2.5 2 13 0 0\r\n"
      "\r\n"
      "1\r\n"
      "other.jpg 800 1 0 0 0 5 5 5 0 0\r\n"
      "0\r\n"
      "\r\n"
      "0\r\n"
      "\r\n"
      "#the last part of NVM file points to the PLY files\r\n"
      "#the first number is the number of associated PLY files\r\n"
      "#each following number gives a model-index that has PLY\r\n"
      "2 0 1\r\n";
  const NvmFile file = parse(text);
  EXPECT_TRUE(file.has_end_marker);
  EXPECT_EQ(file.ply_models, (std::vector<std::size_t>{0, 1}));
  ASSERT_EQ(file.models.size(), 2u);
  EXPECT_EQ(file.largest_model(), std::optional<std::size_t>(0));
  const Scene& s0 = file.models[0].scene;
  ASSERT_EQ(s0.images.size(), 3u);
  EXPECT_EQ(s0.images.at(1).name, "photos/day 1/IMG 0001.JPG");
  EXPECT_EQ(s0.images.at(2).name, "C:\\data\\x.jpg");
  EXPECT_EQ(s0.images.at(3).name, "lead.jpg");
  EXPECT_EQ(s0.cameras.at(1).params[0], 2685.5);
  EXPECT_EQ(s0.cameras.at(2).params[3], -0.01);
  EXPECT_EQ(s0.images.at(2).centre(), Eigen::Vector3d(1, 0, 0));
  // q = (0, 1, 0, 0): 180 degrees about x.
  EXPECT_EQ(s0.images.at(3).q, (std::array<double, 4>{0, 1, 0, 0}));
  EXPECT_LT((s0.images.at(3).centre() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  ASSERT_EQ(s0.points3D.size(), 1u);
  EXPECT_EQ(s0.points3D.at(1).xyz, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s0.points3D.at(1).rgb, (std::array<std::uint8_t, 3>{4, 5, 6}));
  EXPECT_EQ(s0.images.at(2).points2D.at(0).xy, Eigen::Vector2d(-1.5, -2.5));
  EXPECT_EQ(s0.images.at(3).points2D.at(0).xy, Eigen::Vector2d(0, 0));
  EXPECT_NO_THROW(check_consistency(s0));
  // Model 1: ids start at 1 again; zero points (VisualSFM's list of unregistered images).
  const Scene& s1 = file.models[1].scene;
  EXPECT_EQ(file.models[1].line, 11u);
  ASSERT_EQ(s1.images.size(), 1u);
  EXPECT_EQ(s1.images.at(1).name, "other.jpg");
  EXPECT_TRUE(s1.points3D.empty());
  EXPECT_EQ(s1.source.images.records.at(0).position, 12u);
}

TEST(sfm_nvm_io, LargestModelAndModelIndex) {
  const std::string text =
      "NVM_V3\n1\nx.jpg 1 1 0 0 0 0 0 0 0 0\n0\n2\ny.jpg 1 1 0 0 0 0 0 0 0 0\n"
      "z.jpg 1 1 0 0 0 0 0 0 0 0\n0\n";
  const NvmFile file = parse(text);
  ASSERT_EQ(file.models.size(), 2u);
  EXPECT_EQ(file.largest_model(), std::optional<std::size_t>(1));
  EXPECT_FALSE(file.has_end_marker);
  EXPECT_FALSE(parse("NVM_V3\n").largest_model());
  EXPECT_TRUE(parse("NVM_V3\n0\n").has_end_marker);

  const fs::path tmp = fs::temp_directory_path() / ("geomloss_nvm_" + std::to_string(::getpid()) + ".nvm");
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
  }
  EXPECT_EQ(read_nvm_model(tmp).scene.images.at(1).name, "x.jpg");
  EXPECT_EQ(read_nvm_model(tmp, {}, 1).scene.images.at(2).name, "z.jpg");
  try {
    read_nvm_model(tmp, {}, 2);
    ADD_FAILURE() << "no error for a missing model";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.path(), tmp.string());
    EXPECT_NE(std::string(e.what()).find("has 2 models; model 2"), std::string::npos) << e.what();
  }
  fs::remove(tmp);
  EXPECT_THROW(read_nvm(fs::path("/nonexistent/model.nvm")), FormatError);
}

// ---- bad input ----

void expect_error(const std::string& text, std::uint64_t line, const std::string& fragment) {
  SCOPED_TRACE(text.substr(0, 200));
  try {
    parse(text);
    ADD_FAILURE() << "no FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.path(), "mem/model.nvm");
    EXPECT_EQ(e.where(), FormatError::Where::kLine) << e.what();
    EXPECT_EQ(e.position(), line) << e.what();
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("mem/model.nvm: line " + std::to_string(line) + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

const char* const kCam = "a.jpg 500 1 0 0 0 1 2 3 0 0\n";

TEST(sfm_nvm_io, BadHeaders) {
  expect_error("", 1, "expected the header 'NVM_V3', but the file is empty");
  expect_error("NVM_V2\n0\n", 1, "expected the header 'NVM_V3'");
  expect_error("\n\nNVM_V3\n", 1, "expected the header 'NVM_V3'");
  expect_error("2\na.jpg 500 1 0 0 0 1 2 3 0 0\n", 1, "got '2'");
  expect_error("NVM_V3_R9T\n", 1, "NVM_V3_R9T (rotation-matrix cameras) is not supported");
  expect_error("NVM_V3 FixedK 500 320 500\n", 1, "NVM_V3 FixedK fx cx fy cy [r]");
  expect_error("NVM_V3 Fixed 500 320 500 240\n", 1, "NVM_V3 FixedK fx cx fy cy [r]");
  expect_error("NVM_V3 FixedK 500 320 nan 240\n", 1, "field 5 'nan': expected FixedK fy");
  expect_error("NVM_V3 FixedK -500 320 500 240\n", 1, "expected a positive focal length fx");
}

TEST(sfm_nvm_io, BadCounts) {
  expect_error("NVM_V3\n\nabc\n", 3, "field 1 'abc': expected the camera count");
  expect_error("NVM_V3\n2 3\n", 2, "expected the camera count of model 0 (one integer");
  expect_error("NVM_V3\n-1\n", 2, "field 1 '-1'");
  expect_error(std::string("NVM_V3\n1\n") + kCam + "x\n", 4, "expected the point count");
  expect_error(std::string("NVM_V3\n1\n") + kCam + "1 2\n", 4, "expected the point count of model 0");
  expect_error(std::string("NVM_V3\n1\n") + kCam, 4, "expected the point count of model 0, but the file ends");
  expect_error(std::string("NVM_V3\n1\n") + kCam + "0\n0 x\n", 5, "expected the camera count of model 1");
}

// A header claiming 10^12 records in a small file fails at the count, at once, without
// allocating for the claim.
TEST(sfm_nvm_io, HugeCountsFailFast) {
  std::string pad;
  for (int i = 0; i < 40; ++i) pad += std::string(kCam);  // ~1 KB
  const auto start = std::chrono::steady_clock::now();
  expect_error("NVM_V3\n1000000000000\n" + pad, 2,
               "model 0: camera count 1000000000000 needs at least 22 bytes per line, but only");
  expect_error("NVM_V3\n1\n" + std::string(kCam) + "1000000000000\n" + pad, 4,
               "model 0: point count 1000000000000 needs at least 14 bytes per line");
  expect_error("NVM_V3\n2\n" + std::string(kCam) + "9\n", 2, "needs at least 22 bytes");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

// A stream that cannot seek (a pipe): the count cannot be checked first, and reading stops
// at the end of the data without having allocated for the claim.
using geomloss::testing::PipeBuf;

TEST(sfm_nvm_io, HugeCountsOnAPipe) {
  PipeBuf buf("NVM_V3\n4000000000\n" + std::string(kCam) + std::string(kCam));
  std::istream in(&buf);
  try {
    read_nvm(in, "pipe.nvm");
    ADD_FAILURE() << "no FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.position(), 5u) << e.what();
    EXPECT_NE(std::string(e.what()).find("camera line 3 of 4000000000 of model 0"), std::string::npos)
        << e.what();
  }
  PipeBuf ids("NVM_V3\n4294967295\n");
  std::istream in_ids(&ids);
  try {
    read_nvm(in_ids, "pipe.nvm");
    ADD_FAILURE() << "no FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.position(), 2u) << e.what();
    EXPECT_NE(std::string(e.what()).find("exceeds the image ids available"), std::string::npos)
        << e.what();
  }
  PipeBuf ok(simple_file());
  std::istream in2(&ok);
  EXPECT_EQ(read_nvm(in2, "pipe.nvm").models.at(0).scene.points3D.size(), 2u);
}

TEST(sfm_nvm_io, BadCameraLines) {
  const std::string head = "NVM_V3\n2\n";
  const std::string tail = "0\n";
  auto cams = [&](const std::string& second) { return head + kCam + second + "\n" + tail; };
  // A long first line leaves room for the second one in the count check.
  const std::string long_cam =
      "a_long_name_that_leaves_room_for_the_count_check.jpg 500 1 0 0 0 1 2 3 0 0\n";
  expect_error(head + long_cam, 4, "expected camera line 2 of 2 of model 0");
  expect_error(head + long_cam + "\n\n", 6, "but the file ends (truncated file?)");
  expect_error(cams("b.jpg 500 1 0 0 0 1 2 3 0"), 4, "at least 11 fields, got 10");
  expect_error(cams("b.jpg 5x0 1 0 0 0 1 2 3 0 0"), 4, "field 2 '5x0': expected the focal length f");
  expect_error(cams("b.jpg 500 nan 0 0 0 1 2 3 0 0"), 4, "field 3 'nan': expected qw (a finite number)");
  expect_error(cams("b.jpg 500 1 0 0 0 inf 2 3 0 0"), 4, "field 7 'inf': expected the centre cx");
  expect_error(cams("b.jpg 500 1 0 0 0 1 2 1e400 0 0"), 4, "field 9 '1e400'");
  expect_error(cams("b.jpg 500 1 0 0 0 1 2 3 -nan 0"), 4, "expected the radial distortion r");
  expect_error(cams("b.jpg 500 1 0 0 0 1 2 3 0 x"), 4, "the number 0 that ends a camera line");
  expect_error(cams("b.jpg 500 0 0 0 0 1 2 3 0 0"), 4, "quaternion qw qx qy qz is zero");
  expect_error(cams("b.jpg 0 1 0 0 0 1 2 3 0 0"), 4, "expected a positive focal length f");
  // Eleven fields whose first is not a name: still a name; the focal is then checked.
  expect_error(cams("b.jpg b 500 1 0 0 0 1 2 3 0"), 4, "field 2 'b': expected the focal length f");
}

TEST(sfm_nvm_io, BadPointLines) {
  const std::string head = std::string("NVM_V3\n2\n") + kCam + "b.jpg 500 1 0 0 0 1 2 3 0 0\n2\n";
  const std::string ok = "0.000 0.000 1.000 1 2 3 1 0 5 1.500 2.500\n";  // room for 2 points
  auto pts = [&](const std::string& second) { return head + ok + second + "\n"; };
  expect_error(head + ok, 7, "expected point line 2 of 2 of model 0");
  expect_error(pts("0 0 1 1 2 3"), 7, "expected at least 7 fields");
  expect_error(pts("0 0 1 1 2 3 2 0 5 1.5 2.5"), 7, "with n = 2: 7 + 4n fields, got 11");
  expect_error(pts("0 0 1 1 2 3 1 0 5 1.5 2.5 7"), 7, "with n = 1: 7 + 4n fields, got 12");
  expect_error(pts("0 0 1 1 2 3 18446744073709551615 0 5 1.5 2.5"), 7, "7 + 4n fields, got 11");
  expect_error(pts("0 0 1 1 2 3 x 0 5 1.5 2.5"), 7, "field 7 'x': expected the measurement count n");
  expect_error(pts("0 nan 1 1 2 3 1 0 5 1.5 2.5"), 7, "field 2 'nan': expected y");
  expect_error(pts("0 0 1 256 2 3 1 0 5 1.5 2.5"), 7, "field 4 '256': expected r (an integer from 0 to 255)");
  expect_error(pts("0 0 1 1 2 3 1 2 5 1.5 2.5"), 7,
               "field 8 '2': expected a camera index below 2 (0-based; the model has 2 cameras)");
  expect_error(pts("0 0 1 1 2 3 1 -1 5 1.5 2.5"), 7, "field 8 '-1': expected a camera index");
  expect_error(pts("0 0 1 1 2 3 1 1 5.5 1.5 2.5"), 7, "field 9 '5.5': expected a feature index");
  expect_error(pts("0 0 1 1 2 3 1 1 5 1.5 inf"), 7, "field 11 'inf': expected my");
}

TEST(sfm_nvm_io, BadPlySection) {
  const std::string model = std::string("NVM_V3\n1\n") + kCam + "0\n0\n# comment\n";
  EXPECT_EQ(parse(model + "1 0\n").ply_models, (std::vector<std::size_t>{0}));
  EXPECT_TRUE(parse(model).ply_models.empty());
  expect_error(model + "1 1\n", 7, "field 2 '1': expected a model index below 1 (the file has 1 models)");
  expect_error(model + "2 0\n", 7, "with K = 2: 3 fields, got 2");
  expect_error(model + "x\n", 7, "expected the number of PLY files");
  expect_error(model + "1 0\n\n1 0\n", 9, "expected the end of the file after the PLY list");
}

// Every prefix of a valid file either throws FormatError or parses a valid shorter model.
TEST(sfm_nvm_io, TruncationSweep) {
  const std::string text =
      "NVM_V3 FixedK 500 320 500 240\r\n\r\n2\r\n"
      "dir/a b.jpg\t500 1 0 0 0 1 2 3 0.1 0\r\n"
      "c.jpg 600 0.70710678118654757 0 0.70710678118654757 0 0 0 -5 -0.2 0\r\n"
      "2\r\n0.5 0.25 1 10 20 30 2 0 7 12.5 -3.25 1 9 -1 2\r\n-1 0 4 255 0 1 1 1 3 100 50\r\n"
      "1\r\nd.jpg 1 1 0 0 0 0 0 0 0 0\r\n0\r\n0\r\n#ply\r\n1 0\r\n";
  ASSERT_EQ(parse(text).models.size(), 2u);
  const auto outcomes = testing::sweep_prefixes(text, "mem/model.nvm", [](const std::string& prefix, std::size_t n) {
    const NvmFile file = parse(prefix);
    for (const NvmModel& m : file.models) EXPECT_NO_THROW(check_consistency(m.scene)) << n;
  });
  EXPECT_GT(outcomes.parsed, 0u);
  EXPECT_GT(outcomes.failed, text.size() / 2);
}

// ---- real files ----

using geomloss::testing::realdata;

// Median distance between observations and the projections of their points.
double median_reprojection_error(const Scene& s, std::size_t* behind = nullptr) {
  std::vector<double> d;
  std::size_t n_behind = 0;
  for (const auto& [pid, p] : s.points3D) {
    for (const TrackElement& el : p.track) {
      const Image& im = s.images.at(el.image_id);
      const auto px = project(s.cameras.at(im.camera_id), im, p.xyz);
      if (!px) {
        ++n_behind;
        continue;
      }
      d.push_back((*px - im.points2D.at(el.point2D_idx).xy).norm());
    }
  }
  if (behind) *behind = n_behind;
  if (d.empty()) return INFINITY;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// VisualSFM's own output: header "NVM_V3 " with a trailing blank, a TAB after the name,
// trailing blanks on camera lines, the "0" end marker and a PLY section. Its measurements are
// relative to the principal point with y down, and its r is the normalised measurement
// distortion: the model reprojects to below a pixel (median), and y up would not.
TEST(sfm_nvm_io, RealVisualSfmPic22) {
  REQUIRE_REALDATA("nvm-pic22");
  const NvmFile file = read_nvm(set / "model.nvm");
  EXPECT_FALSE(file.fixed_k);
  EXPECT_TRUE(file.has_end_marker);
  EXPECT_EQ(file.ply_models, (std::vector<std::size_t>{0}));
  ASSERT_EQ(file.models.size(), 1u);
  const NvmModel& m = file.models[0];
  const Scene& s = m.scene;
  EXPECT_EQ(s.images.size(), 22u);
  EXPECT_EQ(s.points3D.size(), 853u);
  EXPECT_EQ(s.num_observations(), 3219u);
  EXPECT_EQ(s.images.at(1).name, "PIC_0001.JPG");
  EXPECT_EQ(s.images.at(2).name, "PIC_0010.JPG");
  EXPECT_EQ(s.cameras.at(1).params[0], 2685.98071289);
  EXPECT_EQ(s.cameras.at(1).params[3], -0.164684428521);  // k = -r
  EXPECT_EQ(m.images_without_principal_point.size(), 22u);
  std::size_t min_track = 1000, max_track = 0;
  for (const auto& [id, p] : s.points3D) {
    min_track = std::min(min_track, p.track.size());
    max_track = std::max(max_track, p.track.size());
  }
  EXPECT_EQ(min_track, 2u);
  EXPECT_EQ(max_track, 21u);
  EXPECT_NO_THROW(check_consistency(s));

  std::size_t behind = 0;
  const double err = median_reprojection_error(s, &behind);
  EXPECT_EQ(behind, 0u);
  std::cout << "nvm-pic22: median reprojection error " << err << " px (principal point 0)\n";
  EXPECT_LT(err, 1.5) << "median reprojection error (px)";
  Scene flipped = s;
  for (auto& [id, im] : flipped.images) {
    for (Point2D& p : im.points2D) p.xy.y() = -p.xy.y();
  }
  EXPECT_GT(median_reprojection_error(flipped), 50 * err) << "y up would also fit";
}

// COLMAP 3.8's `model_converter --output_type NVM` against the binary model it was made from.
// Its writer prints cameras, quaternions, centres and points with 17 significant digits, the
// measurements with 6 (a default-precision stream), COLMAP's pixels as they are (kTopLeft),
// r = -k, the mean focal length, and one measurement per image and point.
void check_colmap_nvm_export(const std::string& name) {
  REQUIRE_REALDATA(name);
  const Scene bin = read_colmap_model(set / "bin");
  NvmReadOptions options;
  options.measurement_origin = NvmMeasurementOrigin::kTopLeft;
  std::map<std::string, image_t> by_name;
  for (const auto& [id, im] : bin.images) {
    const Camera& cam = bin.cameras.at(im.camera_id);
    options.image_sizes[im.name] = {cam.width, cam.height};
    by_name[im.name] = id;
  }
  const NvmFile file = read_nvm(set / "model.nvm", options);
  EXPECT_FALSE(file.has_end_marker);  // COLMAP writes no "0" and no PLY section
  ASSERT_EQ(file.models.size(), 1u);
  const NvmModel& m = file.models[0];
  const Scene& s = m.scene;
  EXPECT_NO_THROW(check_consistency(s));
  EXPECT_TRUE(m.images_without_principal_point.empty());
  ASSERT_EQ(s.images.size(), bin.images.size());
  ASSERT_EQ(s.points3D.size(), bin.points3D.size());

  double worst_angle = 0, worst_centre = 0, worst_param = 0;
  for (const auto& [id, im] : s.images) {
    ASSERT_EQ(by_name.count(im.name), 1u) << im.name;
    const Image& ref = bin.images.at(by_name.at(im.name));
    const Camera& rc = bin.cameras.at(ref.camera_id);
    const Camera& c = s.cameras.at(im.camera_id);
    ASSERT_EQ(rc.model, CameraModelId::kSimpleRadial);
    EXPECT_EQ(c.model, CameraModelId::kSimpleRadial);
    EXPECT_EQ(c.width, rc.width);
    EXPECT_EQ(c.height, rc.height);
    for (int i = 0; i < 4; ++i) {
      worst_param = std::max(worst_param, std::abs(c.params[i] - rc.params[i]) /
                                              std::max(1.0, std::abs(rc.params[i])));
    }
    worst_angle = std::max(worst_angle, rotation_angle(im.q, ref.q));
    worst_centre = std::max(worst_centre, (im.centre() - ref.centre()).norm() /
                                              std::max(1.0, ref.centre().norm()));
  }
  // 17 significant digits round-trip a double; what is left is COLMAP normalising q on
  // reading and the centre/t conversions (a few ulps).
  EXPECT_LT(worst_angle, 1e-12) << "rad";
  EXPECT_LT(worst_centre, 1e-12) << "relative";
  EXPECT_LT(worst_param, 1e-15) << "relative";

  // Points: matched through the first measurement's (image, feature index), which COLMAP
  // writes as its point2D index.
  std::size_t nvm_obs = 0, bin_obs_unique = 0, bin_obs = 0;
  double worst_xyz = 0, worst_obs = 0;
  std::set<point3D_t> matched;
  for (const auto& [pid, p] : s.points3D) {
    ASSERT_FALSE(p.track.empty());
    const Image& im0 = s.images.at(p.track[0].image_id);
    const Image& ref0 = bin.images.at(by_name.at(im0.name));
    const std::uint64_t feat0 = m.feature_indices.at(im0.id).at(p.track[0].point2D_idx);
    const point3D_t ref_id = ref0.points2D.at(feat0).point3D_id;
    ASSERT_NE(ref_id, kInvalidPoint3DId);
    matched.insert(ref_id);
    const Point3D& ref = bin.points3D.at(ref_id);
    worst_xyz = std::max(worst_xyz, (p.xyz - ref.xyz).norm() / std::max(1.0, ref.xyz.norm()));
    EXPECT_EQ(p.rgb, ref.rgb);
    std::set<image_t> ref_images;
    for (const TrackElement& el : ref.track) ref_images.insert(el.image_id);
    EXPECT_EQ(p.track.size(), ref_images.size()) << "point " << pid;
    bin_obs_unique += ref_images.size();
    bin_obs += ref.track.size();
    for (const TrackElement& el : p.track) {
      const Image& im = s.images.at(el.image_id);
      const Image& rim = bin.images.at(by_name.at(im.name));
      const std::uint64_t feat = m.feature_indices.at(im.id).at(el.point2D_idx);
      ASSERT_LT(feat, rim.points2D.size());
      EXPECT_EQ(rim.points2D[feat].point3D_id, ref_id);
      const Eigen::Vector2d& xy = im.points2D[el.point2D_idx].xy;
      const Eigen::Vector2d& rxy = rim.points2D[feat].xy;
      for (int k = 0; k < 2; ++k) {
        // 6 significant digits: |error| <= 5e-6 |value|.
        const double tol = 5.0001e-6 * std::abs(rxy[k]) + 1e-12;
        EXPECT_LE(std::abs(xy[k] - rxy[k]), tol) << im.name << " feature " << feat;
        worst_obs = std::max(worst_obs, std::abs(xy[k] - rxy[k]));
      }
      ++nvm_obs;
    }
  }
  EXPECT_EQ(matched.size(), bin.points3D.size());
  EXPECT_LT(worst_xyz, 1e-15);
  EXPECT_EQ(nvm_obs, bin_obs_unique);
  std::cout << name << ": " << s.images.size() << " images, " << s.points3D.size()
            << " points, " << nvm_obs << " NVM measurements (" << bin_obs
            << " COLMAP observations); worst: rotation " << worst_angle << " rad, centre "
            << worst_centre << " (relative), observation " << worst_obs << " px\n";

  // The measurement origin, found by reprojection: COLMAP's pixels (kTopLeft) reproject
  // as well as the binary model does; read as VisualSFM's (+ the image centre), they do not.
  const double err_top_left = median_reprojection_error(s);
  EXPECT_LT(err_top_left, 2.0);
  EXPECT_LT(std::abs(err_top_left - median_reprojection_error(bin)), 0.05);
  options.measurement_origin = NvmMeasurementOrigin::kPrincipalPoint;
  const Scene centred = read_nvm(set / "model.nvm", options).models.at(0).scene;
  EXPECT_GT(median_reprojection_error(centred), 100.0);
}

TEST(sfm_nvm_io, RealColmapExportSacreCoeur) { check_colmap_nvm_export("colmap-sacre-coeur"); }
TEST(sfm_nvm_io, RealColmapExportKermit) { check_colmap_nvm_export("colmap-kermit"); }
TEST(sfm_nvm_io, RealColmapExportEt) { check_colmap_nvm_export("colmap-et"); }

}  // namespace
}  // namespace geomloss::sfm
