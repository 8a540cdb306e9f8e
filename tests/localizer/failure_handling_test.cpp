// Queries the baseline cannot localise are reported as failed, with a reason, not crashed:
// a blank image, pure noise, a render of another world (the room preset against a street
// map), an empty image. A street test image localises against the same map (the control that
// the failures come from the queries, not from a broken map).
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "geomloss/synthetic/render.h"
#include "localizer_test_support.h"

namespace localizer_test {
namespace {

cv::Mat to_gray(const gs::RgbImage& im) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data()));
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  return gray;
}

// One test: ctest runs every gtest case in its own process, and the street map (rendered and
// triangulated) is the expensive part.
TEST(LocalizerFailures, BlankNoiseEmptyAndUnrelatedQueriesFailWhileAStreetImageLocalises) {
  TempDir tmp("localizer_failures");
  StreetSize size;
  size.train_frames = 40;  // 4.4 m apart on each walk: sparser, the panning views share too little
  size.test_frames = 2;
  const datasets::Dataset dataset = write_small_street(tmp.path() / "street", size);
  const gl::Localizer localizer(
      gl::index_map(gl::map_by_triangulation(dataset.scene, dataset.train, dataset_image_path(dataset))));
  const sfm::Camera& camera = dataset.scene.cameras.begin()->second;

  {
    SCOPED_TRACE("control: the street's own test images");
    std::size_t localized = 0;
    for (sfm::image_t id : dataset.test) {
      const sfm::Image& image = dataset.scene.images.at(id);
      const gl::Localization r = localizer.localize_file(dataset.images_path() / image.name, camera);
      if (r.localized && (r.centre - image.centre()).norm() < 0.5) ++localized;
    }
    EXPECT_GE(localized, 1u);
  }
  {
    SCOPED_TRACE("blank image");
    const gl::Localization r = localizer.localize(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), camera);
    EXPECT_FALSE(r.localized);
    EXPECT_EQ(r.features, 0u);
    EXPECT_EQ(r.correspondences, 0u);
    EXPECT_FALSE(r.failure.empty());
    EXPECT_GE(r.times.total_ms, r.times.features_ms);
  }
  {
    SCOPED_TRACE("empty image");
    const gl::Localization r = localizer.localize(cv::Mat(), camera);
    EXPECT_FALSE(r.localized);
    EXPECT_FALSE(r.failure.empty());
  }
  {
    SCOPED_TRACE("noise");
    cv::Mat noise(480, 640, CV_8UC1);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    const gl::Localization r = localizer.localize(noise, camera);
    EXPECT_GT(r.features, 100u);  // noise has plenty of keypoints, just none of the map's
    EXPECT_FALSE(r.localized) << r.inliers << " inliers";
  }
  {
    SCOPED_TRACE("another world: the room preset");
    gs::PresetOptions po;
    po.frames_per_sequence = 4;
    po.num_points = 500;
    const gs::SyntheticDataset room = gs::make_room(po);
    const gs::Camera cam = gs::Camera::with_hfov(640, 480, 60);
    for (int k = 0; k < 3; ++k) {
      const gs::Render render = gs::render(room.scene, cam, room.sequences[0].frames[static_cast<std::size_t>(k)]);
      const gl::Localization r = localizer.localize(to_gray(render.image), camera);
      EXPECT_GT(r.features, 50u) << "room frame " << k;
      EXPECT_FALSE(r.localized) << "room frame " << k << ": " << r.inliers << " inliers";
    }
  }
  {
    SCOPED_TRACE("unreadable file");
    const fs::path missing = tmp.path() / "no_such_image.png";
    try {
      localizer.localize_file(missing, camera);
      ADD_FAILURE() << "expected an exception";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("no_such_image.png"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace localizer_test
