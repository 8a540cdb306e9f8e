// Bad input: every reader throws FormatError naming the file and the line (text) or byte
// offset (binary), and what it expected. Counts are checked before allocation; every
// prefix of a valid binary file and random corruptions fail cleanly.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <random>
#include <sstream>

#include "geomloss/sfm/binary_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::sfm {
namespace {

using Reader = void (*)(std::istream&, const std::string&, Scene&);

// Runs `reader` on `bytes` and returns the FormatError it must throw.
FormatError expect_format_error(Reader reader, const std::string& bytes, const std::string& path,
                                Scene* scene = nullptr) {
  Scene local;
  std::istringstream in(bytes, std::ios::binary);
  try {
    reader(in, path, scene ? *scene : local);
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no FormatError for " << path;
  return FormatError(path, "none");
}

void expect_text_error(Reader reader, const std::string& text, std::uint64_t line,
                       const std::string& fragment) {
  const FormatError e = expect_format_error(reader, text, "m/file.txt");
  EXPECT_EQ(e.path(), "m/file.txt");
  EXPECT_EQ(e.where(), FormatError::Where::kLine) << e.what();
  EXPECT_EQ(e.position(), line) << e.what();
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("m/file.txt: line " + std::to_string(line) + ": ", 0), 0u) << what;
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

const char* const kHeader = "# a comment\n";

TEST(sfm_colmap_errors, CamerasText) {
  auto cams = [](const std::string& line) { return std::string(kHeader) + "1 PINHOLE 640 480 1 2 3 4\n" + line + "\n"; };
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 64x0 480 1 2 3 4"), 3,
                    "field 3 '64x0': expected WIDTH");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE -640 480 1 2 3 4"), 3,
                    "field 3 '-640'");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 640 480 1 nan 3 4"), 3,
                    "field 6 'nan': expected a camera parameter (a finite number)");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 640 480 1 2 inf 4"), 3, "field 7 'inf'");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 640 480 1 2 3 1e400"), 3, "field 8 '1e400'");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 640 480 1 2 3 4abc"), 3, "field 8 '4abc'");
  expect_text_error(read_colmap_cameras_text, cams("2 FOO 640 480 1 2 3 4"), 3,
                    "field 2 'FOO': expected a camera model name (one of SIMPLE_PINHOLE");
  expect_text_error(read_colmap_cameras_text, cams("2 1 640 480 1 2 3 4"), 3, "field 2 '1'");
  expect_text_error(read_colmap_cameras_text, cams("2 SIMPLE_RADIAL 640 480 1 2 3"), 3,
                    "camera model SIMPLE_RADIAL takes 4 parameters (f, cx, cy, k), got 3");
  expect_text_error(read_colmap_cameras_text, cams("2 THIN_PRISM_FISHEYE 640 480 1 2 3 4 5 6 7 8 9 10 11 12 13"), 3,
                    "takes 12 parameters");
  expect_text_error(read_colmap_cameras_text, cams("1 PINHOLE 640 480 1 2 3 4"), 3,
                    "duplicate camera id 1 (first at line 2)");
  expect_text_error(read_colmap_cameras_text, cams("2 PINHOLE 640"), 3, "expected at least 4 fields");
  expect_text_error(read_colmap_cameras_text, cams("4294967296 PINHOLE 640 480 1 2 3 4"), 3,
                    "below 2^32");
  expect_text_error(read_colmap_cameras_text, cams("4294967295 PINHOLE 640 480 1 2 3 4"), 3, "reserved");
}

const char* const kImageLine = "1 1 0 0 0 0 0 0 1 a.jpg\n";

TEST(sfm_colmap_errors, ImagesText) {
  const std::string ok = std::string(kHeader) + kImageLine + "1 2 -1\n";
  auto img = [&](const std::string& a, const std::string& b) { return ok + a + "\n" + b + "\n"; };
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 0 1 b.jpg", "1 2 -1 3 4"), 5,
                    "(X, Y, POINT3D_ID) triples, got 5 fields");
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 0 1 b.jpg", "1 2 -2"), 5,
                    "field 3 '-2': expected POINT3D_ID (or -1 for none)");
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 0 1 b.jpg", "1 NaN 7"), 5, "field 2 'NaN'");
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 0 1 b c.jpg", ""), 4,
                    "expected 10 fields (IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME), got 11");
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 1 b.jpg", ""), 4, "expected 10 fields");
  expect_text_error(read_colmap_images_text, img("2 0 0 0 0 0 0 0 1 b.jpg", ""), 4, "quaternion QW QX QY QZ is zero");
  expect_text_error(read_colmap_images_text, img("2 1 0 0 0 0 0 x 1 b.jpg", ""), 4, "field 8 'x': expected TZ");
  expect_text_error(read_colmap_images_text, img("1 1 0 0 0 0 0 0 1 b.jpg", ""), 4,
                    "duplicate image id 1 (first at line 2)");
  // Truncated: an image line without its POINTS2D line.
  expect_text_error(read_colmap_images_text, ok + "2 1 0 0 0 0 0 0 1 b.jpg\n", 5,
                    "expected the POINTS2D line");
  expect_text_error(read_colmap_images_text, ok + "2 1 0 0 0 0 0 0 1 b.jpg", 5, "truncated");
}

TEST(sfm_colmap_errors, Points3DText) {
  const std::string ok = std::string(kHeader) + "1 0 0 0 1 2 3 0.5 1 0\n";
  expect_text_error(read_colmap_points3D_text, ok + "2 0 0 0 1 2 3 0.5 1\n", 3,
                    "(IMAGE_ID, POINT2D_IDX) pairs");
  expect_text_error(read_colmap_points3D_text, ok + "2 0 0 0 1 256 3 0.5\n", 3,
                    "field 6 '256': expected G (an integer from 0 to 255)");
  expect_text_error(read_colmap_points3D_text, ok + "2 0 0 0 1 2 3 -inf\n", 3, "field 8 '-inf'");
  expect_text_error(read_colmap_points3D_text, ok + "2 0 0 0 1 2 3\n", 3, "expected at least 8 fields");
  expect_text_error(read_colmap_points3D_text, ok + "1 0 0 0 1 2 3 0.5\n", 3, "duplicate point3D id 1");
  expect_text_error(read_colmap_points3D_text, ok + "2 0 0 0 1 2 3 0.5 1 -1\n", 3, "field 10 '-1'");
  expect_text_error(read_colmap_points3D_text, ok + "18446744073709551615 0 0 0 1 2 3 0.5\n", 3,
                    "reserved");
  expect_text_error(read_colmap_points3D_text, ok + "18446744073709551616 0 0 0 1 2 3 0.5\n", 3,
                    "below 2^64");
}

TEST(sfm_colmap_errors, BinaryFileGivenToTextReader) {
  const Scene s = testing::make_synthetic_scene();
  const std::string bin = testing::write_to_string(write_colmap_cameras_binary, s);
  const FormatError e = expect_format_error(read_colmap_cameras_text, bin, "cameras.txt");
  EXPECT_EQ(e.where(), FormatError::Where::kLine) << e.what();
}

// ---- consistency between the files ----

struct TextModel {
  std::string cameras = "1 PINHOLE 640 480 1 2 3 4\n";
  std::string images =
      "# images\n"
      "1 1 0 0 0 0 0 0 1 a.jpg\n"
      "1 2 7 3 4 -1 5 6 8\n"
      "2 1 0 0 0 0 0 0 1 b.jpg\n"
      "1 2 8 3 4 7\n";
  std::string points =
      "# points\n"
      "7 0 0 1 1 2 3 0.5 1 0 2 1\n"
      "8 0 0 1 1 2 3 0.5 1 2 2 0\n";
};

FormatError consistency_error(const TextModel& m) {
  std::istringstream c(m.cameras), i(m.images), p(m.points);
  try {
    read_colmap(ColmapFormat::kText, c, i, p, "mdl");
  } catch (const FormatError& e) {
    return e;
  }
  ADD_FAILURE() << "no FormatError";
  return FormatError("", "none");
}

void expect_at(const FormatError& e, const std::string& path, std::uint64_t line,
               const std::string& fragment) {
  EXPECT_EQ(e.path(), path) << e.what();
  EXPECT_EQ(e.position(), line) << e.what();
  EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
}

TEST(sfm_colmap_errors, ConsistencyText) {
  {
    const TextModel ok;
    std::istringstream c(ok.cameras), i(ok.images), p(ok.points);
    EXPECT_NO_THROW(read_colmap(ColmapFormat::kText, c, i, p));
  }
  TextModel m;
  m.cameras = "2 PINHOLE 640 480 1 2 3 4\n";
  expect_at(consistency_error(m), "mdl/images.txt", 2, "uses camera 1, which is not in mdl/cameras.txt");
  m = TextModel();
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n8 0 0 1 1 2 3 0.5 1 2 3 0\n";
  expect_at(consistency_error(m), "mdl/points3D.txt", 3, "image 3 is not in mdl/images.txt");
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n8 0 0 1 1 2 3 0.5 1 2 2 5\n";
  expect_at(consistency_error(m), "mdl/points3D.txt", 3, "image 2 has only 2 observations");
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n8 0 0 1 1 2 3 0.5 1 2 1 0\n";
  expect_at(consistency_error(m), "mdl/points3D.txt", 3, "that observation refers to point3D 7, not to this point");
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n8 0 0 1 1 2 3 0.5 1 2 2 0 1 2\n";
  expect_at(consistency_error(m), "mdl/points3D.txt", 3, "lists this observation twice");
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n";
  expect_at(consistency_error(m), "mdl/images.txt", 3, "point2D 2 refers to point3D 8, which is not in mdl/points3D.txt");
  m.points = "# points\n7 0 0 1 1 2 3 0.5 1 0 2 1\n8 0 0 1 1 2 3 0.5 1 2\n";
  expect_at(consistency_error(m), "mdl/images.txt", 5, "image 2 'b.jpg', point2D 0 refers to point3D 8, whose track does not list");
}

// ---- binary ----

// A small valid model: two cameras, two images, three points.
Scene small_scene() {
  Scene s;
  Camera c;
  c.id = 1;
  c.model = CameraModelId::kSimpleRadial;
  c.width = 64;
  c.height = 48;
  c.params = {50, 32, 24, 0.01};
  s.cameras[1] = c;
  c.id = 2;
  c.model = CameraModelId::kPinhole;
  c.params = {50, 51, 32, 24};
  s.cameras[2] = c;
  for (image_t id : {1u, 2u}) {
    Image im;
    im.id = id;
    im.camera_id = id;
    im.name = "im" + std::to_string(id) + ".png";
    im.q = {0.5, -0.5, 0.5, 0.5};
    im.t = Eigen::Vector3d(1, 2, 3);
    for (int j = 0; j < 3; ++j) {
      Point2D p;
      p.xy = Eigen::Vector2d(j, 2 * j);
      p.point3D_id = static_cast<point3D_t>(10 + j);
      im.points2D.push_back(p);
    }
    s.images[id] = im;
  }
  for (int j = 0; j < 3; ++j) {
    Point3D pt;
    pt.id = static_cast<point3D_t>(10 + j);
    pt.xyz = Eigen::Vector3d(j, 1, 5);
    pt.error = 0.25;
    pt.track = {{1, static_cast<point2D_t>(j)}, {2, static_cast<point2D_t>(j)}};
    s.points3D[pt.id] = pt;
  }
  return s;
}

void expect_binary_error(Reader reader, const std::string& bytes, std::uint64_t offset,
                         const std::string& fragment) {
  const FormatError e = expect_format_error(reader, bytes, "m/x.bin");
  EXPECT_EQ(e.where(), FormatError::Where::kByteOffset) << e.what();
  EXPECT_EQ(e.position(), offset) << e.what();
  const std::string what = e.what();
  EXPECT_EQ(what.rfind("m/x.bin: byte offset " + std::to_string(offset) + ": ", 0), 0u) << what;
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

template <typename T>
std::string patched(std::string bytes, std::size_t offset, T value) {
  unsigned char b[sizeof(T)];
  to_little_endian_bytes(value, b);
  std::memcpy(&bytes[offset], b, sizeof(T));
  return bytes;
}

TEST(sfm_colmap_errors, EveryPrefixOfABinaryFileFailsCleanly) {
  const auto bytes = testing::write_model_bytes(small_scene(), ColmapFormat::kBinary);
  const std::pair<Reader, const std::string*> files[] = {
      {read_colmap_cameras_binary, &bytes.cameras},
      {read_colmap_images_binary, &bytes.images},
      {read_colmap_points3D_binary, &bytes.points3D},
  };
  for (const auto& [reader, full] : files) {
    {
      Scene s;
      std::istringstream in(*full);
      EXPECT_NO_THROW(reader(in, "full.bin", s));
    }
    for (std::size_t n = 0; n < full->size(); ++n) {
      const FormatError e = expect_format_error(reader, full->substr(0, n), "p.bin");
      EXPECT_EQ(e.where(), FormatError::Where::kByteOffset) << e.what();
      EXPECT_LE(e.position(), n) << e.what();
      EXPECT_NE(std::string(e.what()).find("p.bin: byte offset "), std::string::npos);
    }
  }
}

TEST(sfm_colmap_errors, GiantCountsFailFastAtTheirOffset) {
  const auto bytes = testing::write_model_bytes(small_scene(), ColmapFormat::kBinary);
  const std::uint64_t huge = std::uint64_t(1) << 60;
  const auto t0 = std::chrono::steady_clock::now();
  expect_binary_error(read_colmap_cameras_binary, patched(bytes.cameras, 0, huge), 0,
                      "count of cameras is 1152921504606846976, but the");
  expect_binary_error(read_colmap_images_binary, patched(bytes.images, 0, huge), 0, "count of images");
  expect_binary_error(read_colmap_points3D_binary, patched(bytes.points3D, 0, huge), 0, "count of points3D");
  // images.bin: u64 count, then image 1: u32 id, 4+3 f64, u32 camera, "im1.png\0", u64 m.
  const std::size_t m_at = 8 + 4 + 56 + 4 + 8;
  expect_binary_error(read_colmap_images_binary, patched(bytes.images, m_at, huge), m_at,
                      "count of points2D is 1152921504606846976");
  expect_binary_error(read_colmap_images_binary, patched(bytes.images, m_at, ~std::uint64_t(0)), m_at,
                      "count of points2D is 18446744073709551615");
  // points3D.bin: u64 count, then u64 id, 3 f64, 3 u8, f64 error, u64 track length.
  const std::size_t tl_at = 8 + 8 + 24 + 3 + 8;
  expect_binary_error(read_colmap_points3D_binary, patched(bytes.points3D, tl_at, huge), tl_at,
                      "count of track elements");
  // One more than fits is caught as well.
  expect_binary_error(read_colmap_points3D_binary, patched<std::uint64_t>(bytes.points3D, tl_at, 2 + (bytes.points3D.size() - tl_at - 8) / 8),
                      tl_at, "count of track elements");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 1.0);
}

TEST(sfm_colmap_errors, BinaryValues) {
  const auto bytes = testing::write_model_bytes(small_scene(), ColmapFormat::kBinary);
  // cameras.bin: u64 count; camera 1 at 8: u32 id, i32 model at 12, u64 w, u64 h, params at 32.
  expect_binary_error(read_colmap_cameras_binary, patched<std::int32_t>(bytes.cameras, 12, 42), 12,
                      "unknown camera model id 42 of camera 1; expected 0 to 10");
  expect_binary_error(read_colmap_cameras_binary, patched<std::int32_t>(bytes.cameras, 12, -1), 12,
                      "unknown camera model id -1");
  expect_binary_error(read_colmap_cameras_binary, patched(bytes.cameras, 40, std::nan("")), 40,
                      "camera parameter (f64) to be a finite number, got NaN");
  expect_binary_error(read_colmap_cameras_binary, patched(bytes.cameras, 40, HUGE_VAL), 40, "an infinity");
  // Second camera (at 8 + 24 + 32 = 64) with the id of the first.
  expect_binary_error(read_colmap_cameras_binary, patched<std::uint32_t>(bytes.cameras, 64, 1), 64,
                      "duplicate camera id 1 (first at byte offset 8)");
  // A model id whose parameter count differs shifts the layout: SIMPLE_RADIAL (4) read as
  // OPENCV (8) runs into the next record and then off the end.
  {
    const FormatError e = expect_format_error(read_colmap_cameras_binary,
                                              patched<std::int32_t>(bytes.cameras, 12, 4), "c.bin");
    EXPECT_EQ(e.where(), FormatError::Where::kByteOffset);
  }
  // Trailing bytes after the last record.
  expect_binary_error(read_colmap_cameras_binary, bytes.cameras + "xyz", bytes.cameras.size(),
                      "3 bytes are left");
  // A count one less than the records leaves bytes over; one more runs out.
  expect_binary_error(read_colmap_points3D_binary, patched<std::uint64_t>(bytes.points3D, 0, 2),
                      8 + 2 * (51 + 16), "bytes are left");
  // images.bin: zero quaternion at 12, infinite translation, missing name terminator.
  std::string zero_q = bytes.images;
  for (int k = 0; k < 4; ++k) zero_q = patched(zero_q, 12 + 8 * k, 0.0);
  expect_binary_error(read_colmap_images_binary, zero_q, 12, "quaternion of image 1 is zero");
  expect_binary_error(read_colmap_images_binary, patched(bytes.images, 44, -HUGE_VAL), 44,
                      "translation component");
  std::string no_nul = patched<std::uint64_t>(bytes.images, 0, 1).substr(0, 8 + 4 + 56 + 4) +
                       "a-long-name-without-its-terminator";
  expect_binary_error(read_colmap_images_binary, no_nul, 72, "the image name terminated by '\\0'");
  expect_binary_error(read_colmap_points3D_binary, patched<std::uint64_t>(bytes.points3D, 8, ~std::uint64_t(0)), 8,
                      "reserved");
}

TEST(sfm_colmap_errors, TextFileGivenToBinaryReader) {
  // "# Camera" read as a u64 count is about 7.6e18: caught by the count check.
  const std::string text = "# Camera list with one line of data per camera:\n1 PINHOLE 1 1 1 1 1 1\n";
  expect_binary_error(read_colmap_cameras_binary, text, 0, "count of cameras is");
  expect_binary_error(read_colmap_images_binary, std::string("12"), 0, "expected the number of images (u64)");
}

TEST(sfm_colmap_errors, ConsistencyBinaryNamesTheElementOffset) {
  Scene s = small_scene();
  s.points3D.at(11).track[1].point2D_idx = 2;  // observation 2 of image 2 belongs to point 12
  const auto bytes = testing::write_model_bytes(s, ColmapFormat::kBinary);
  std::istringstream c(bytes.cameras), i(bytes.images), p(bytes.points3D);
  try {
    read_colmap(ColmapFormat::kBinary, c, i, p, "b");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    // points3D.bin: point 10 at 8 (67 bytes), point 11 at 75; its track at 75 + 51, element 1 at +8.
    EXPECT_EQ(e.path(), "b/points3D.bin");
    EXPECT_EQ(e.position(), 75u + 51u + 8u) << e.what();
    EXPECT_NE(std::string(e.what()).find("point3D 11, track element 1 (image 2, point2D 2)"), std::string::npos)
        << e.what();
  }
  Scene t = small_scene();
  t.points3D.erase(12);
  const auto tb = testing::write_model_bytes(t, ColmapFormat::kBinary);
  std::istringstream c2(tb.cameras), i2(tb.images), p2(tb.points3D);
  try {
    read_colmap(ColmapFormat::kBinary, c2, i2, p2, "b");
    FAIL() << "no error";
  } catch (const FormatError& e) {
    // images.bin: image 1's points2D start at 8 + 4 + 56 + 4 + 8 ("im1.png\0") + 8 = 88;
    // observation 2 at 88 + 48.
    EXPECT_EQ(e.path(), "b/images.bin");
    EXPECT_EQ(e.position(), 88u + 48u) << e.what();
    EXPECT_NE(std::string(e.what()).find("refers to point3D 12, which is not in b/points3D.bin"), std::string::npos)
        << e.what();
  }
}

TEST(sfm_colmap_errors, RandomCorruptionNeverCrashes) {
  const auto bytes = testing::write_model_bytes(small_scene(), ColmapFormat::kBinary);
  const auto text = testing::write_model_bytes(small_scene(), ColmapFormat::kText);
  std::mt19937 rng(12345);
  int errors = 0, accepted = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    const int which = iter % 6;
    std::string b = which == 0 ? bytes.cameras : which == 1 ? bytes.images : which == 2 ? bytes.points3D
                  : which == 3 ? text.cameras : which == 4 ? text.images : text.points3D;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) b[rng() % b.size()] = static_cast<char>(rng() % 256);
    const Reader readers[] = {read_colmap_cameras_binary, read_colmap_images_binary,
                              read_colmap_points3D_binary, read_colmap_cameras_text,
                              read_colmap_images_text, read_colmap_points3D_text};
    Scene s;
    std::istringstream in(b);
    try {
      readers[which](in, "f", s);
      ++accepted;
    } catch (const FormatError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);
  EXPECT_GT(accepted, 100);
}

}  // namespace
}  // namespace geomloss::sfm
