// Checks on rendered plots: the PNG header's size, pixels of a series colour in the decoded
// image (OpenCV), and the colour in the SVG's strokes.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/evaluation/plots.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/image_header.h"
#include "geomloss/testing/scenes.h"

namespace geomloss::evaluation::testing {

struct Rgb {
  int r, g, b;
};

inline Rgb parse_hex(const std::string& hex) {
  return {std::stoi(hex.substr(1, 2), nullptr, 16), std::stoi(hex.substr(3, 2), nullptr, 16),
          std::stoi(hex.substr(5, 2), nullptr, 16)};
}

// Pixels of exactly this colour (line interiors are not antialiased).
inline int count_pixels(const cv::Mat& bgr, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(y, x);
      n += (p[2] == c.r && p[1] == c.g && p[0] == c.b) ? 1 : 0;
    }
  }
  return n;
}

// gnuplot's SVG writes stroke='rgb( 31, 119, 180)'.
inline std::string svg_stroke(const Rgb& c) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "rgb(%3d, %3d, %3d)", c.r, c.g, c.b);
  return buffer;
}

// The PNG has the requested size (header and decoded image) and at least min_pixels of each
// colour; the SVG strokes with each colour.
inline void expect_plot(const PlotFiles& files, int width, int height,
                        const std::vector<std::string>& colours, int min_pixels = 20) {
  ASSERT_TRUE(std::filesystem::exists(files.png)) << files.png;
  ASSERT_TRUE(std::filesystem::exists(files.svg)) << files.svg;
  EXPECT_TRUE(std::filesystem::exists(files.script)) << files.script;
  const auto size = datasets::read_image_size(files.png);
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->first, static_cast<std::uint64_t>(width));
  EXPECT_EQ(size->second, static_cast<std::uint64_t>(height));
  const cv::Mat image = cv::imread(files.png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, width);
  EXPECT_EQ(image.rows, height);
  const std::string svg = geomloss::testing::read_file_bytes(files.svg);
  for (const std::string& hex : colours) {
    EXPECT_GE(count_pixels(image, parse_hex(hex)), min_pixels) << hex << " in " << files.png;
    EXPECT_NE(svg.find(svg_stroke(parse_hex(hex))), std::string::npos) << hex << " in " << files.svg;
  }
}

}  // namespace geomloss::evaluation::testing
