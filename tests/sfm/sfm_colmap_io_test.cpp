// COLMAP text and binary readers and writers: round trips (write, read, write: identical
// bytes), COLMAP's number format, tolerated input (CRLF, comments, qw < 0), write orders.
#include <gtest/gtest.h>

#include <sstream>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/text_io.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

using testing::expect_same_content;
using testing::make_synthetic_scene;
using testing::read_model_bytes;
using testing::write_model_bytes;

TEST(sfm_colmap_io, SyntheticSceneIsConsistent) {
  const Scene s = make_synthetic_scene();
  EXPECT_NO_THROW(check_consistency(s));
  EXPECT_EQ(s.cameras.size(), 11u);
  EXPECT_GT(s.num_observations(), 50u);
}

TEST(sfm_colmap_io, BinaryRoundTripIsByteIdentical) {
  const Scene s = make_synthetic_scene();
  const auto first = write_model_bytes(s, ColmapFormat::kBinary);
  const Scene back = read_model_bytes(first, ColmapFormat::kBinary);
  expect_same_content(s, back);
  const auto second = write_model_bytes(back, ColmapFormat::kBinary);
  EXPECT_SAME_BYTES(first.cameras, second.cameras);
  EXPECT_SAME_BYTES(first.images, second.images);
  EXPECT_SAME_BYTES(first.points3D, second.points3D);
}

TEST(sfm_colmap_io, TextRoundTripIsByteIdenticalAndExact) {
  const Scene s = make_synthetic_scene();
  const auto first = write_model_bytes(s, ColmapFormat::kText);
  const Scene back = read_model_bytes(first, ColmapFormat::kText);
  expect_same_content(s, back);  // %.17g round-trips every double exactly
  const auto second = write_model_bytes(back, ColmapFormat::kText);
  EXPECT_SAME_BYTES(first.cameras, second.cameras);
  EXPECT_SAME_BYTES(first.images, second.images);
  EXPECT_SAME_BYTES(first.points3D, second.points3D);
  // Text and binary carry the same content, sign of zero included.
  const Scene via_bin = read_model_bytes(write_model_bytes(back, ColmapFormat::kBinary),
                                         ColmapFormat::kBinary);
  EXPECT_SAME_BYTES(write_model_bytes(via_bin, ColmapFormat::kText).images, first.images);
}

TEST(sfm_colmap_io, BinaryLayoutOfOneCamera) {
  Scene s;
  Camera c;
  c.id = 0x01020304;
  c.model = CameraModelId::kSimplePinhole;
  c.width = 640;
  c.height = 480;
  c.params = {1.0, 2.0, -0.5};
  s.cameras[c.id] = c;
  const std::string b = testing::write_to_string(write_colmap_cameras_binary, s);
  const unsigned char expected[] = {
      1, 0, 0, 0, 0, 0, 0, 0,                          // u64 count
      4, 3, 2, 1,                                      // u32 id, little-endian
      0, 0, 0, 0,                                      // i32 model id
      0x80, 2, 0, 0, 0, 0, 0, 0,                       // u64 width 640
      0xe0, 1, 0, 0, 0, 0, 0, 0,                       // u64 height 480
      0, 0, 0, 0, 0, 0, 0xf0, 0x3f,                    // 1.0
      0, 0, 0, 0, 0, 0, 0, 0x40,                       // 2.0
      0, 0, 0, 0, 0, 0, 0xe0, 0xbf,                    // -0.5
  };
  EXPECT_EQ(b, std::string(reinterpret_cast<const char*>(expected), sizeof expected));
}

TEST(sfm_colmap_io, NumbersAreFormattedAsColmapDoes) {
  EXPECT_EQ(format_double_g17(0.1), "0.10000000000000001");
  EXPECT_EQ(format_double_g17(510.0), "510");
  EXPECT_EQ(format_double_g17(1e20), "1e+20");
  EXPECT_EQ(format_double_g17(-0.0), "-0");
  EXPECT_EQ(format_double_g17(1e-300), "1e-300");
  EXPECT_EQ(format_double_g17(80.123456789012345), "80.123456789012351");
  EXPECT_EQ(format_double_g17(2722.801399085025), "2722.801399085025");
  EXPECT_EQ(format_double_g17(4.9406564584124654e-324), "4.9406564584124654e-324");
  double d = 0;
  ASSERT_TRUE(parse_finite_double("4.9406564584124654e-324", &d));  // subnormal reads back
  EXPECT_EQ(d, 4.9406564584124654e-324);
}

const char* const kCameras =
    "# Camera list with one line of data per camera:\n"
    "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
    "# Number of cameras: 2\n"
    "1 PINHOLE 640 480 500 501.5 320 240\n"
    "7 SIMPLE_RADIAL 100 50 80.123456789012351 50 25 0.10000000000000001\n";
const char* const kImages =
    "# Image list with two lines of data per image:\n"
    "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
    "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
    "# Number of images: 2, mean observations per image: 1.5\n"
    "2 -0.5 0.5 0.5 0.5 1 2 3 1 b.jpg\n"
    "10 20 -1 11 21 5\n"
    "1 1 0 0 0 0.10000000000000001 0.20000000000000001 0.29999999999999999 7 dir/a.jpg\n"
    "10 20 5 11 21 9 1e+20 3 -1\n";
const char* const kPoints =
    "# 3D point list with one line of data per point:\n"
    "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
    "# Number of points: 2, mean track length: 1.5\n"
    "5 1 2 3 255 0 10 0.5 1 0 2 1\n"
    "9 -1 -2 -3 1 2 3 -1 1 1\n";

TEST(sfm_colmap_io, ReadsColmapTextAndWritesItBack) {
  std::istringstream c(kCameras), i(kImages), p(kPoints);
  const Scene s = read_colmap(ColmapFormat::kText, c, i, p);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras.at(7).model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(s.cameras.at(7).params[3], 0.1);
  const Image& b = s.images.at(2);
  EXPECT_EQ(b.q[0], -0.5);  // qw < 0 kept as is
  EXPECT_EQ(b.name, "b.jpg");
  ASSERT_EQ(b.points2D.size(), 2u);
  EXPECT_FALSE(b.points2D[0].has_point3D());
  EXPECT_EQ(b.points2D[0].point3D_id, kInvalidPoint3DId);
  EXPECT_EQ(b.points2D[1].point3D_id, 5u);
  EXPECT_EQ(s.images.at(1).points2D[2].xy.x(), 1e20);
  EXPECT_EQ(s.points3D.at(5).track, (std::vector<TrackElement>{{1, 0}, {2, 1}}));
  EXPECT_EQ(s.points3D.at(9).error, -1.0);
  EXPECT_EQ(s.points3D.at(5).rgb, (std::array<std::uint8_t, 3>{255, 0, 10}));
  // Ids sorted by default; the order of the file with kAsRead.
  const auto sorted = write_model_bytes(s, ColmapFormat::kText);
  EXPECT_EQ(sorted.cameras, kCameras);
  EXPECT_EQ(sorted.points3D, kPoints);
  EXPECT_NE(sorted.images, kImages);
  EXPECT_EQ(sorted.images.find("1 1 0 0 0"), sorted.images.find("\n1 ") + 1);
  const auto as_read = write_model_bytes(s, ColmapFormat::kText, {IdOrder::kAsRead});
  EXPECT_EQ(as_read.images, kImages);
  // Centre c = -R^T t: for q = identity, c = -t.
  EXPECT_NEAR((s.images.at(1).centre() + Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 0, 1e-15);
}

TEST(sfm_colmap_io, ToleratesCrlfCommentsAndBlankLines) {
  auto crlf = [](std::string s) {
    std::string out;
    for (char ch : s) {
      if (ch == '\n') out += '\r';
      out += ch;
    }
    return out;
  };
  std::string cams = crlf(kCameras);
  cams.insert(cams.find("7 SIMPLE"), "\r\n   # an indented comment\r\n\t\r\n");
  std::string images = crlf(kImages);
  std::string points = std::string("\n\n") + crlf(kPoints) + "# trailing comment";
  points.pop_back();  // no final newline either
  std::istringstream c(cams), i(images), p(points);
  const Scene s = read_colmap(ColmapFormat::kText, c, i, p);
  std::istringstream c2(kCameras), i2(kImages), p2(kPoints);
  expect_same_content(s, read_colmap(ColmapFormat::kText, c2, i2, p2));
  // Lines are numbered as in the file.
  EXPECT_EQ(s.source.cameras.records.at(1).position, 8u);
}

TEST(sfm_colmap_io, ImageWithoutObservationsHasAnEmptyLine) {
  Scene s;
  Camera c;
  c.id = 1;
  c.params = {1, 2, 3};
  s.cameras[1] = c;
  Image im;
  im.id = 3;
  im.camera_id = 1;
  im.name = "x.png";
  s.images[3] = im;
  const std::string t = testing::write_to_string(write_colmap_images_text, s);
  EXPECT_EQ(t,
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 1, mean observations per image: 0\n"
            "3 1 0 0 0 0 0 0 1 x.png\n"
            "\n");
  std::istringstream in(t);
  Scene back;
  read_colmap_images_text(in, "images.txt", back);
  ASSERT_EQ(back.images.size(), 1u);
  EXPECT_TRUE(back.images.at(3).points2D.empty());
  // Empty model files.
  const Scene empty;
  EXPECT_EQ(testing::write_to_string(write_colmap_points3D_text, empty),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 0, mean track length: 0\n");
  EXPECT_EQ(testing::write_to_string(write_colmap_cameras_binary, empty), std::string(8, '\0'));
}

TEST(sfm_colmap_io, WriteOrders) {
  // kColmap is the iteration order of a std::unordered_map filled in file order: for a few
  // small ids inserted in ascending order, libstdc++ iterates them in descending order.
  EXPECT_EQ(unordered_map_iteration_order({1, 2, 3, 4}), (std::vector<std::uint64_t>{4, 3, 2, 1}));
  std::istringstream c(kCameras), i(kImages), p(kPoints);
  Scene s = read_colmap(ColmapFormat::kText, c, i, p);
  const auto col = write_model_bytes(s, ColmapFormat::kBinary, {IdOrder::kColmap});
  const auto as_read = write_model_bytes(s, ColmapFormat::kBinary, {IdOrder::kAsRead});
  // Same content in every order.
  expect_same_content(read_model_bytes(col, ColmapFormat::kBinary), s);
  expect_same_content(read_model_bytes(as_read, ColmapFormat::kBinary), s);
  // Records added after reading follow the file's records in ascending order.
  Camera extra = s.cameras.at(1);
  extra.id = 4;
  s.cameras[4] = extra;
  const std::string t = testing::write_to_string(write_colmap_cameras_text, s, {IdOrder::kAsRead});
  EXPECT_LT(t.find("\n1 PINHOLE"), t.find("\n7 SIMPLE"));
  EXPECT_LT(t.find("\n7 SIMPLE"), t.find("\n4 PINHOLE"));
}

TEST(sfm_colmap_io, WritersRejectWhatTheFormatCannotHold) {
  Scene s = make_synthetic_scene();
  s.images.begin()->second.name = "has space.jpg";
  EXPECT_THROW(testing::write_to_string(write_colmap_images_text, s), std::invalid_argument);
  EXPECT_NO_THROW(testing::write_to_string(write_colmap_images_binary, s));  // binary can
  s.images.begin()->second.name = std::string("nul\0byte", 8);
  EXPECT_THROW(testing::write_to_string(write_colmap_images_binary, s), std::invalid_argument);
  Scene t = make_synthetic_scene();
  t.cameras.begin()->second.params.pop_back();
  EXPECT_THROW(testing::write_to_string(write_colmap_cameras_binary, t), std::invalid_argument);
  Scene u = make_synthetic_scene();
  u.points3D.begin()->second.xyz.x() = std::nan("");
  EXPECT_THROW(testing::write_to_string(write_colmap_points3D_text, u), std::invalid_argument);
}

TEST(sfm_colmap_io, ModelFolderDetectsFormat) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("geomloss_sfm_io_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Scene s = make_synthetic_scene();
  write_colmap_model(s, dir / "txt", ColmapFormat::kText);
  write_colmap_model(s, dir / "bin", ColmapFormat::kBinary);
  EXPECT_EQ(detect_colmap_format(dir / "txt"), ColmapFormat::kText);
  EXPECT_EQ(detect_colmap_format(dir / "bin"), ColmapFormat::kBinary);
  expect_same_content(read_colmap_model(dir / "txt"), s);
  const Scene b = read_colmap_model(dir / "bin");
  expect_same_content(b, s);
  EXPECT_EQ(b.source.images.path, (dir / "bin" / "images.bin").string());
  EXPECT_TRUE(b.source.images.binary);
  std::filesystem::remove(dir / "txt" / "points3D.txt");
  EXPECT_EQ(detect_colmap_format(dir / "txt"), std::nullopt);
  EXPECT_THROW(read_colmap_model(dir / "txt"), FormatError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace geomloss::sfm
