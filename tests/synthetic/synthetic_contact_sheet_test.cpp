// Contact sheets: grid geometry, PNG writing (read back with OpenCV), errors naming the path.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/synthetic/contact_sheet.h"

namespace gs = geomloss::synthetic;

namespace {

gs::RgbImage solid(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  gs::RgbImage im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      im.pixel(x, y)[0] = r;
      im.pixel(x, y)[1] = g;
      im.pixel(x, y)[2] = b;
    }
  }
  return im;
}

TEST(SyntheticContactSheet, GridGeometry) {
  std::vector<gs::RgbImage> ims;
  for (int k = 0; k < 5; ++k) ims.push_back(solid(10, 8, static_cast<std::uint8_t>(50 * k), 0, 0));
  const gs::RgbImage sheet = gs::contact_sheet(ims, 3, 2);
  EXPECT_EQ(sheet.width, 3 * 10 + 4 * 2);
  EXPECT_EQ(sheet.height, 2 * 8 + 3 * 2);
  // Image 4 is in row 1, column 1.
  EXPECT_EQ(sheet.pixel(2 + 12 + 5, 2 + 10 + 3)[0], 200);
  EXPECT_EQ(sheet.pixel(2 + 5, 2 + 3)[0], 0);
  EXPECT_EQ(sheet.pixel(0, 0)[0], 40);  // the gap
  // Scaled up by an integer factor to reach a minimum cell width.
  const gs::RgbImage big = gs::contact_sheet(ims, 5, 0, 25);
  EXPECT_EQ(big.width, 5 * 30);
  EXPECT_EQ(big.height, 24);
  EXPECT_THROW(gs::contact_sheet({}, 3), std::invalid_argument);
}

TEST(SyntheticContactSheet, WritesAnRgbPng) {
  const auto dir = std::filesystem::temp_directory_path() / "geomloss_synthetic_contact_sheet_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "sheet.png").string();
  const gs::RgbImage im = gs::contact_sheet({solid(6, 4, 255, 0, 0), solid(6, 4, 0, 0, 255)}, 2, 1);
  gs::write_png(path, im);
  const cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);  // BGR
  ASSERT_EQ(back.cols, im.width);
  ASSERT_EQ(back.rows, im.height);
  EXPECT_EQ(back.at<cv::Vec3b>(2, 2)[2], 255);  // red image on the left
  EXPECT_EQ(back.at<cv::Vec3b>(2, 2)[0], 0);
  EXPECT_EQ(back.at<cv::Vec3b>(2, 9)[0], 255);  // blue on the right
  std::filesystem::remove_all(dir);
}

TEST(SyntheticContactSheet, WriteErrorsNameThePath) {
  try {
    gs::write_png("/nonexistent-dir/x/sheet.png", solid(4, 4, 1, 2, 3));
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x/sheet.png"), std::string::npos);
  }
}

TEST(SyntheticContactSheet, MarksAndDepthPreview) {
  const gs::RgbImage im = solid(9, 9, 0, 0, 0);
  const gs::RgbImage m = gs::mark_points(im, {Eigen::Vector2d(4.5, 4.5), Eigen::Vector2d(-3, 100)});
  EXPECT_EQ(m.pixel(4, 4)[0], 255);
  EXPECT_EQ(m.pixel(3, 4)[0], 255);
  EXPECT_EQ(m.pixel(4, 5)[0], 255);
  EXPECT_EQ(m.pixel(0, 0)[0], 0);
  gs::Render r;
  r.width = 2;
  r.height = 1;
  r.depth = {1.0f, std::numeric_limits<float>::infinity()};
  r.surface = {0, gs::kNoSurface};
  const gs::RgbImage d = gs::depth_preview(r);
  EXPECT_EQ(d.pixel(0, 0)[0], 255);
  EXPECT_EQ(d.pixel(1, 0)[0], 0);
}

}  // namespace
