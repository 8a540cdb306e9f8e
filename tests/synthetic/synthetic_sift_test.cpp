// The renders are rich enough for SIFT: at least a few hundred keypoints on a 640 x 480
// street render. The counts at 160 x 120 are printed.
#include <iostream>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/render.h"

namespace gs = geomloss::synthetic;

namespace {

int sift_count(const gs::RgbImage& im) {
  cv::Mat gray(im.height, im.width, CV_8UC1);
  for (int y = 0; y < im.height; ++y) {
    for (int x = 0; x < im.width; ++x) {
      const std::uint8_t* p = im.pixel(x, y);
      gray.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((77 * p[0] + 150 * p[1] + 29 * p[2] + 128) >> 8);
    }
  }
  std::vector<cv::KeyPoint> kp;
  cv::SIFT::create()->detect(gray, kp);
  return static_cast<int>(kp.size());
}

TEST(SyntheticSift, HundredsOfKeypointsOnStreetRenders) {
  gs::PresetOptions o;
  o.frames_per_sequence = 8;
  o.num_points = 1000;  // points are not needed here
  const gs::SyntheticDataset ds = gs::make_street(o);
  const gs::Camera big = gs::Camera::with_hfov(640, 480, 60);
  const gs::Camera small = gs::Camera::with_hfov(160, 120, 60);
  const std::pair<int, int> picks[] = {{0, 2}, {3, 5}, {6, 4}};  // (sequence, frame): train and test
  int min_big = 1 << 30;
  for (const auto& [s, k] : picks) {
    const gs::Frame& f = ds.sequences[static_cast<std::size_t>(s)].frames[static_cast<std::size_t>(k)];
    const int n_big = sift_count(gs::render(ds.scene, big, f).image);
    const int n_small = sift_count(gs::render(ds.scene, small, f).image);
    std::cout << "SIFT keypoints, " << ds.sequences[static_cast<std::size_t>(s)].name << " frame " << k << ": "
              << n_big << " at 640x480, " << n_small << " at 160x120\n";
    RecordProperty("sift_640x480_" + std::to_string(s), n_big);
    RecordProperty("sift_160x120_" + std::to_string(s), n_small);
    min_big = std::min(min_big, n_big);
  }
  EXPECT_GE(min_big, 300);
}

}  // namespace
