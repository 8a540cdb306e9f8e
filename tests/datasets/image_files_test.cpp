// Photos decoded as the SfM model saw them (datasets/image_files.h): EXIF orientation ignored,
// the camera's size enforced, truncated and corrupt files named.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/datasets/image_files.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/testing/files.h"
#include "geomloss/testing/images.h"
#include "geomloss/testing/realdata.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using geomloss::testing::TempDir;

// A 64 x 48 image with a bright top-left quadrant, so orientation shows in the pixels.
cv::Mat quadrant_image() {
  cv::Mat m(48, 64, CV_8UC3, cv::Scalar(20, 20, 20));
  m(cv::Rect(0, 0, 32, 24)).setTo(cv::Scalar(230, 230, 230));
  return m;
}

std::string encode(const cv::Mat& m, const std::string& ext) {
  std::vector<unsigned char> bytes;
  cv::imencode(ext, m, bytes);
  return std::string(bytes.begin(), bytes.end());
}

fs::path write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

// The message of the FormatError decode_image throws.
std::string error_of(const fs::path& p, ImageColour c, std::optional<ImageSize> size = std::nullopt) {
  try {
    decode_image(p, c, size);
  } catch (const sfm::FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(datasets_image_files, DecodesAtTheCamerasSize) {
  TempDir tmp("image_files");
  const fs::path png = write(tmp.path() / "a.png", encode(quadrant_image(), ".png"));
  const cv::Mat bgr = decode_image(png, ImageColour::kBgr, ImageSize{64, 48});
  EXPECT_EQ(bgr.cols, 64);
  EXPECT_EQ(bgr.rows, 48);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0)[0], 230);
  EXPECT_EQ(decode_image(png, ImageColour::kGray).type(), CV_8UC1);

  const std::string wrong = error_of(png, ImageColour::kGray, ImageSize{640, 480});
  EXPECT_NE(wrong.find(png.string()), std::string::npos) << wrong;
  EXPECT_NE(wrong.find("64 x 48"), std::string::npos) << wrong;
  EXPECT_NE(wrong.find("640 x 480"), std::string::npos) << wrong;
}

TEST(datasets_image_files, IgnoresTheExifOrientationAsColmapDoes) {
  TempDir tmp("image_files");
  const fs::path jpg = write(tmp.path() / "rotated.jpg",
                             geomloss::testing::with_exif_orientation(encode(quadrant_image(), ".jpg"), 6));
  // The control: OpenCV's default decode honours the tag and turns the image upright.
  const cv::Mat turned = cv::imread(jpg.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(turned.cols, 48);
  ASSERT_EQ(turned.rows, 64);
  // As stored: 64 x 48 with the bright quadrant still top-left.
  const cv::Mat stored = decode_image(jpg, ImageColour::kBgr, ImageSize{64, 48});
  EXPECT_EQ(stored.cols, 64);
  EXPECT_EQ(stored.rows, 48);
  EXPECT_GT(stored.at<cv::Vec3b>(5, 5)[1], 200);
  EXPECT_LT(stored.at<cv::Vec3b>(40, 60)[1], 60);
}

TEST(datasets_image_files, TruncatedFilesAreErrorsNamingTheFile) {
  TempDir tmp("image_files");
  cv::Mat noise(120, 160, CV_8UC3);
  cv::randu(noise, 0, 255);
  const std::string jpeg = encode(noise, ".jpg");
  const fs::path cut = write(tmp.path() / "cut.jpg", jpeg.substr(0, jpeg.size() / 3));
  // The control: libjpeg decodes the third it has and fills the rest grey, with only a warning.
  EXPECT_FALSE(cv::imread(cut.string(), cv::IMREAD_COLOR).empty());
  const std::string jpeg_error = error_of(cut, ImageColour::kBgr, ImageSize{160, 120});
  EXPECT_NE(jpeg_error.find(cut.string()), std::string::npos) << jpeg_error;
  EXPECT_NE(jpeg_error.find("truncated"), std::string::npos) << jpeg_error;
  // The whole file decodes; zero padding after the end-of-image marker is fine.
  EXPECT_NO_THROW(decode_image(write(tmp.path() / "whole.jpg", jpeg + std::string(3, '\0')), ImageColour::kBgr));

  const std::string png = encode(noise, ".png");
  const fs::path cut_png = write(tmp.path() / "cut.png", png.substr(0, png.size() / 2));
  EXPECT_NE(error_of(cut_png, ImageColour::kBgr).find("truncated"), std::string::npos);
}

TEST(datasets_image_files, MissingAndCorruptFiles) {
  TempDir tmp("image_files");
  const std::string missing = error_of(tmp.path() / "nope.png", ImageColour::kGray);
  EXPECT_NE(missing.find("no such image file"), std::string::npos) << missing;
  const fs::path junk = write(tmp.path() / "junk.png", "this is not an image at all");
  const std::string corrupt = error_of(junk, ImageColour::kGray);
  EXPECT_NE(corrupt.find(junk.string()), std::string::npos) << corrupt;
  EXPECT_NE(corrupt.find("cannot decode"), std::string::npos) << corrupt;
}

TEST(datasets_image_files, CameraSizeIsUnknownWithoutWidthOrHeight) {
  sfm::Camera c;
  c.width = 640;
  c.height = 0;
  EXPECT_FALSE(camera_size(c).has_value());
  c.height = 480;
  EXPECT_EQ(camera_size(c), (ImageSize{640, 480}));
}

// A real phone-sized photo (Bundler's example set, 640 x 480) with an orientation tag added:
// decoded as stored, at its camera's size.
TEST(datasets_image_files, RealPhotoWithAnOrientationTag) {
  REQUIRE_REALDATA("photos-et");
  TempDir tmp("image_files");
  fs::path photo;
  for (const auto& e : fs::directory_iterator(set)) {
    if (e.path().extension() == ".jpg") photo = e.path();
  }
  ASSERT_FALSE(photo.empty());
  const std::string bytes = geomloss::testing::read_file_bytes(photo);
  const fs::path tagged = write(tmp.path() / "tagged.jpg", geomloss::testing::with_exif_orientation(bytes, 8));
  EXPECT_EQ(cv::imread(tagged.string()).cols, 480);  // OpenCV's default turns it
  const cv::Mat m = decode_image(tagged, ImageColour::kGray, ImageSize{640, 480});
  EXPECT_EQ(m.cols, 640);
  EXPECT_EQ(m.rows, 480);
}

}  // namespace
}  // namespace geomloss::datasets
