// The data pipeline (trainers/image_preparation.h, samples.h, batch_loader.h) against hand-computed resizes, crops and scalings, and
// the crop intrinsics against where a projected point really lands in the cropped pixels.
#include <array>
#include <cmath>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/trainers/batch_loader.h"
#include "geomloss/trainers/image_preparation.h"
#include "trainer_test_support.h"

namespace geomloss::trainers {
namespace {

using testing::TempDir;

TEST(CropGeometry, ShortestSideResizeByHand) {
  const CropGeometry landscape = resize_geometry(640, 480, 256);  // 640 * 256 / 480 = 341.33
  EXPECT_EQ(landscape.resized_width, 341);
  EXPECT_EQ(landscape.resized_height, 256);
  EXPECT_DOUBLE_EQ(landscape.scale_x, 341.0 / 640.0);
  EXPECT_DOUBLE_EQ(landscape.scale_y, 256.0 / 480.0);
  const CropGeometry portrait = resize_geometry(480, 640, 256);
  EXPECT_EQ(portrait.resized_width, 256);
  EXPECT_EQ(portrait.resized_height, 341);
  const CropGeometry up = resize_geometry(100, 50, 200);  // enlarging
  EXPECT_EQ(up.resized_width, 400);
  EXPECT_EQ(up.resized_height, 200);
  EXPECT_THROW(resize_geometry(0, 10, 5), std::invalid_argument);
  EXPECT_THROW(resize_geometry(10, 10, 0), std::invalid_argument);
}

TEST(CropGeometry, CentreCropAndBounds) {
  const CropGeometry c = centre_crop_geometry(640, 480, 256, 224);
  EXPECT_EQ(c.x0, (341 - 224) / 2);  // 58
  EXPECT_EQ(c.y0, 16);
  EXPECT_EQ(c.crop_width, 224);
  EXPECT_NO_THROW(crop_geometry(640, 480, 256, 224, 117, 32));
  EXPECT_THROW(crop_geometry(640, 480, 256, 224, 118, 0), std::invalid_argument);
  EXPECT_THROW(crop_geometry(640, 480, 256, 224, 0, 33), std::invalid_argument);
  EXPECT_THROW(crop_geometry(640, 480, 256, 224, -1, 0), std::invalid_argument);
}

TEST(CropGeometry, IntrinsicsByHand) {
  sfm::PinholeIntrinsics k{500, 520, 320, 240, 640, 480};
  const CropGeometry g = crop_geometry(640, 480, 256, 224, 10, 20);
  const auto kc = crop_intrinsics(k, g);
  EXPECT_DOUBLE_EQ(kc.fx, 500 * 341.0 / 640.0);
  EXPECT_DOUBLE_EQ(kc.fy, 520 * 256.0 / 480.0);
  EXPECT_DOUBLE_EQ(kc.cx, 320 * 341.0 / 640.0 - 10);
  EXPECT_DOUBLE_EQ(kc.cy, 240 * 256.0 / 480.0 - 20);
  EXPECT_EQ(kc.width, 224u);
  EXPECT_EQ(kc.height, 224u);
}

// An 8 x 4 image whose 2 x 2 blocks average to whole numbers: the 2x area resize to 4 x 2 is
// exactly the block means, the crop picks columns 1-2, and p / 127.5 - 1 scales them.
TEST(Pixels, ResizeCropAndScaleByHand) {
  TempDir tmp("trainers_pixels");
  cv::Mat bgr(4, 8, CV_8UC3);
  auto red = [](int x, int y) { return 8 * x + 40 * y + ((x + y) % 2) * 4; };  // any values
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(200, 100, static_cast<uchar>(red(x, y)));
  }
  const auto file = tmp.path() / "blocks.png";
  ASSERT_TRUE(cv::imwrite(file.string(), bgr));
  const RgbImage rgb = read_rgb(file);
  ASSERT_EQ(rgb.width, 8);
  ASSERT_EQ(rgb.height, 4);
  EXPECT_EQ(rgb.rgb[0], red(0, 0));  // R first: BGR -> RGB
  EXPECT_EQ(rgb.rgb[1], 100);
  EXPECT_EQ(rgb.rgb[2], 200);

  const RgbImage small = resize_shortest_side(rgb, 2);
  ASSERT_EQ(small.width, 4);
  ASSERT_EQ(small.height, 2);
  auto block_mean = [&](int bx, int by) {
    int sum = 0;
    for (int y = 2 * by; y < 2 * by + 2; ++y)
      for (int x = 2 * bx; x < 2 * bx + 2; ++x) sum += red(x, y);
    return sum / 4.0;
  };
  for (int by = 0; by < 2; ++by) {
    for (int bx = 0; bx < 4; ++bx) {
      EXPECT_EQ(small.rgb[(by * 4 + bx) * 3], block_mean(bx, by)) << bx << "," << by;
    }
  }
  const torch::Tensor t = crop_to_tensor(small, 1, 0, 2, 2);
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{3, 2, 2}));
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      EXPECT_NEAR(t[0][y][x].item<float>(), static_cast<float>(block_mean(1 + x, y) / 127.5 - 1.0), 1e-6);
      EXPECT_NEAR(t[1][y][x].item<float>(), static_cast<float>(100 / 127.5 - 1.0), 1e-6);
      EXPECT_NEAR(t[2][y][x].item<float>(), static_cast<float>(200 / 127.5 - 1.0), 1e-6);
    }
  }
  EXPECT_THROW(crop_to_tensor(small, 3, 0, 2, 2), std::invalid_argument);
  EXPECT_THROW(read_rgb(tmp.path() / "missing.png"), std::runtime_error);
}

// A dataset of two 200 x 150 images, each showing one bright Gaussian spot at the exact
// projection of scene point 1, with the point's observation in the model.
struct SpotDataset {
  static constexpr int kWidth = 200, kHeight = 150;
  Eigen::Vector3d point{0.3, -0.2, 6.0};

  void write(const std::filesystem::path& dir) {
    sfm::Scene scene;
    sfm::Camera cam;
    cam.id = 1;
    cam.model = sfm::CameraModelId::kPinhole;
    cam.width = kWidth;
    cam.height = kHeight;
    cam.params = {180, 170, 97.3, 76.1};
    scene.cameras[1] = cam;
    const std::array<double, 4> qs[2] = {{1, 0, 0, 0}, {-0.9987502603949663, 0, -0.04997916927067833, 0}};
    const Eigen::Vector3d centres[2] = {{0, 0, 0}, {0.25, 0.1, -0.3}};
    std::filesystem::create_directories(dir / "images");
    for (int i = 0; i < 2; ++i) {
      sfm::Image im;
      im.id = static_cast<sfm::image_t>(i + 1);
      im.camera_id = 1;
      im.name = "spot" + std::to_string(i) + ".png";
      im.q = qs[i];  // the second has qw < 0: the label must come out on w >= 0
      im.set_centre(centres[i]);
      const Eigen::Vector2d uv = *sfm::project(cam, im, point);
      sfm::Point2D p2;
      p2.xy = uv;
      p2.point3D_id = 1;
      im.points2D.push_back(p2);
      cv::Mat bgr(kHeight, kWidth, CV_8UC3);
      for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
          const double d2 = std::pow(x + 0.5 - uv.x(), 2) + std::pow(y + 0.5 - uv.y(), 2);
          const auto v = static_cast<uchar>(std::lround(250 * std::exp(-d2 / (2 * 5.0 * 5.0))));
          bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
        }
      }
      cv::imwrite((dir / "images" / im.name).string(), bgr);
      scene.images[im.id] = im;
    }
    sfm::Point3D p;
    p.id = 1;
    p.xyz = point;
    p.track = {{1, 0}, {2, 0}};
    scene.points3D[1] = p;
    datasets::DatasetMetadata md;
    md.source_format = geomloss::datasets::SourceFormat::kColmap;
    md.units = "metres";
    datasets::write_dataset(dir, scene, {"spot0.png", "spot1.png"}, {}, md);
  }
};

// The intensity-weighted centroid of channel 0 of [3, h, w] in COLMAP pixel coordinates.
Eigen::Vector2d spot_centroid(const torch::Tensor& image) {
  const auto a = (image[0] + 1.0).contiguous();  // back to >= 0
  const auto acc = a.accessor<float, 2>();
  double sx = 0, sy = 0, s = 0;
  for (int64_t y = 0; y < a.size(0); ++y) {
    for (int64_t x = 0; x < a.size(1); ++x) {
      const double w = acc[y][x];
      sx += w * (x + 0.5);
      sy += w * (y + 0.5);
      s += w;
    }
  }
  return {sx / s, sy / s};
}

TEST(Loader, CropIntrinsicsPutTheProjectedPointOnItsPixel) {
  TempDir tmp("trainers_spot");
  SpotDataset spot;
  spot.write(tmp.path());
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  SampleOptions so;
  so.with_points = true;
  auto samples = make_samples(ds, "train", so);
  ASSERT_EQ(samples.size(), 2u);
  ASSERT_EQ(samples[0].points.size(), 1u);
  LoaderOptions lo;
  lo.batch = 2;
  lo.resize = 96;  // 200 x 150 -> 128 x 96
  lo.crop = 80;
  lo.seed = 11;
  BatchLoader loader(samples, lo);
  std::set<std::pair<float, float>> corners;
  for (int64_t it = 0; it < 6; ++it) {
    const Batch b = loader.get(it);
    for (int64_t k = 0; k < 2; ++k) {
      const PoseSample& s = samples[b.indices[k]];
      const auto kc = b.intrinsics[k];
      const double fx = kc[0].item<float>(), fy = kc[1].item<float>(), cx = kc[2].item<float>(),
                   cy = kc[3].item<float>();
      corners.insert({static_cast<float>(cx), static_cast<float>(cy)});
      // Project the batch's point with the batch's label pose and crop intrinsics.
      const auto pt = b.points[b.offsets[k].item<int64_t>()];
      const Eigen::Vector3d g(pt[0].item<float>(), pt[1].item<float>(), pt[2].item<float>());
      const sfm::Image& im = ds.scene.images.at(s.image_id);
      const Eigen::Vector3d pc = im.world_to_camera(g + ds.metadata.frame_offset);
      const Eigen::Vector2d expected(fx * pc.x() / pc.z() + cx, fy * pc.y() / pc.z() + cy);
      const Eigen::Vector2d found = spot_centroid(b.images[k]);
      EXPECT_NEAR(found.x(), expected.x(), 0.2) << "iteration " << it << " slot " << k;
      EXPECT_NEAR(found.y(), expected.y(), 0.2) << "iteration " << it << " slot " << k;
      const auto bounds = b.image_bounds[k];
      EXPECT_EQ(bounds[0].item<double>(), 0.0);
      EXPECT_EQ(bounds[1].item<double>(), 80.0);
      EXPECT_EQ(bounds[2].item<double>(), 0.0);
      EXPECT_EQ(bounds[3].item<double>(), 80.0);
    }
  }
  EXPECT_GT(corners.size(), 3u) << "random crops should move the principal point";

  // K = I (the paper's option): identity intrinsics, and the crop's border in the normalised
  // coordinates of its real camera, so the same points are clipped as with pixels. The same
  // seed gives the same crops, so the pixel batch's intrinsics are the real camera's.
  lo.identity_intrinsics = true;
  BatchLoader identity(samples, lo);
  BatchLoader pixels(samples, [&] { LoaderOptions p = lo; p.identity_intrinsics = false; return p; }());
  for (int64_t it = 0; it < 3; ++it) {
    const Batch bi = identity.get(it), bp = pixels.get(it);
    for (int64_t k = 0; k < 2; ++k) {
      EXPECT_TRUE(torch::equal(bi.intrinsics[k], torch::tensor({1.f, 1.f, 0.f, 0.f})));
      const double fx = bp.intrinsics[k][0].item<float>(), fy = bp.intrinsics[k][1].item<float>();
      const double cx = bp.intrinsics[k][2].item<float>(), cy = bp.intrinsics[k][3].item<float>();
      // Hand formula: [-cx/fx, (80 - cx)/fx] x [-cy/fy, (80 - cy)/fy].
      EXPECT_NEAR(bi.image_bounds[k][0].item<double>(), -cx / fx, 1e-6);
      EXPECT_NEAR(bi.image_bounds[k][1].item<double>(), (80 - cx) / fx, 1e-6);
      EXPECT_NEAR(bi.image_bounds[k][2].item<double>(), -cy / fy, 1e-6);
      EXPECT_NEAR(bi.image_bounds[k][3].item<double>(), (80 - cy) / fy, 1e-6);
    }
  }
}

// Which points the reprojection inputs carry (reprojection_points.h), against the label
// projections computed here from the model's own camera (Image::world_to_camera) and the crop's
// intrinsics.
TEST(Loader, ReprojectionPointsClippedByTheLabelAndBoundsOfTheWholeImage) {
  TempDir tmp("trainers_reprojection_points");
  testing::write_small_street(tmp.path(), 8, 2);
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  SampleOptions so;
  so.with_points = true;
  so.max_points_per_image = 0;
  const auto samples = make_samples(ds, "train", so);
  LoaderOptions lo;
  lo.batch = 8;
  lo.resize = 64;  // 96 x 72 -> about 85 x 64
  lo.crop = 48;
  lo.seed = 5;
  const auto with = [&](const std::string& clip, const std::string& bounds) {
    LoaderOptions o = lo;
    o.reprojection = reprojection_points(clip, bounds, "used");
    return BatchLoader(samples, o).get(0);
  };
  const Batch all = with("prediction", "crop");       // today's: every visible point, the crop's bounds
  const Batch label = with("label", "crop");          // the label's view of the crop
  const Batch both_image = with("both", "image");     // the label's view of the whole resized image
  std::size_t kept_crop = 0, kept_image = 0, total = 0;
  for (std::int64_t k = 0; k < 8; ++k) {
    ASSERT_EQ(all.crops[k], label.crops[k]);  // the same seed draws the same crops
    const auto [x0, y0] = all.crops[k];
    const double fx = all.intrinsics[k][0].item<float>(), fy = all.intrinsics[k][1].item<float>();
    const double cx = all.intrinsics[k][2].item<float>(), cy = all.intrinsics[k][3].item<float>();
    const sfm::Image& im = ds.scene.images.at(samples[all.indices[k]].image_id);
    const auto [w, h] = resized_size(samples[all.indices[k]], 64);
    ASSERT_EQ(h, 64);
    std::vector<std::array<float, 3>> inside_crop, inside_image;
    for (std::int64_t i = all.offsets[k].item<std::int64_t>(); i < all.offsets[k + 1].item<std::int64_t>(); ++i) {
      const auto p = all.points[i];
      const std::array<float, 3> xyz = {p[0].item<float>(), p[1].item<float>(), p[2].item<float>()};
      const Eigen::Vector3d pc = im.world_to_camera(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) + ds.metadata.frame_offset);
      if (pc.z() <= 0) continue;
      const double u = fx * pc.x() / pc.z() + cx, v = fy * pc.y() / pc.z() + cy;
      if (u >= 0 && u <= 48 && v >= 0 && v <= 48) inside_crop.push_back(xyz);
      if (u >= -x0 && u <= w - x0 && v >= -y0 && v <= h - y0) inside_image.push_back(xyz);
      ++total;
    }
    const auto points_of = [](const Batch& b, std::int64_t k) {
      std::vector<std::array<float, 3>> out;
      for (std::int64_t i = b.offsets[k].item<std::int64_t>(); i < b.offsets[k + 1].item<std::int64_t>(); ++i) {
        out.push_back({b.points[i][0].item<float>(), b.points[i][1].item<float>(), b.points[i][2].item<float>()});
      }
      return out;
    };
    EXPECT_EQ(points_of(label, k), inside_crop) << "slot " << k;
    EXPECT_EQ(points_of(both_image, k), inside_image) << "slot " << k;
    kept_crop += inside_crop.size();
    kept_image += inside_image.size();
    // Bounds: none for the prediction when only the label clips; the resized image, in the
    // crop's pixel coordinates, with bounds "image".
    for (int side = 0; side < 4; ++side) EXPECT_TRUE(std::isinf(label.image_bounds[k][side].item<double>()));
    EXPECT_EQ(both_image.image_bounds[k][0].item<double>(), -x0);
    EXPECT_EQ(both_image.image_bounds[k][1].item<double>(), w - x0);
    EXPECT_EQ(both_image.image_bounds[k][2].item<double>(), -y0);
    EXPECT_EQ(both_image.image_bounds[k][3].item<double>(), 64 - y0);
  }
  // The crop drops points the whole image keeps; the whole image keeps every one (the points are
  // the image's own observations, so the label projects them inside it).
  EXPECT_LT(kept_crop, kept_image);
  EXPECT_EQ(kept_image, total);
  EXPECT_GT(kept_crop, 0u);
  EXPECT_THROW(reprojection_points("predicted", "crop", "used"), std::invalid_argument);
  EXPECT_THROW(reprojection_points("label", "resized", "used"), std::invalid_argument);
  EXPECT_THROW(reprojection_points("label", "crop", "all"), std::invalid_argument);
}

TEST(Loader, LabelsAreCentredAndOnTheUpperHemisphere) {
  TempDir tmp("trainers_labels");
  SpotDataset spot;
  spot.write(tmp.path());
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  const auto samples = make_samples(ds, "train");
  ASSERT_EQ(samples.size(), 2u);
  // frame_offset is the mean training centre: (0.125, 0.05, -0.15).
  EXPECT_NEAR(samples[1].centre.x(), 0.125, 1e-12);
  EXPECT_NEAR(samples[1].centre.y(), 0.05, 1e-12);
  EXPECT_NEAR(samples[1].centre.z(), -0.15, 1e-12);
  EXPECT_NEAR(samples[1].q[0], 0.9987502603949663, 1e-12);  // negated from qw < 0
  EXPECT_NEAR(samples[1].q[2], 0.04997916927067833, 1e-12);
  LoaderOptions lo;
  lo.batch = 2;
  lo.resize = 96;
  lo.crop = 80;
  lo.random_crop = false;
  lo.shuffle = false;
  BatchLoader loader(samples, lo);
  const Batch b = loader.get(0);
  EXPECT_FLOAT_EQ(b.x[1][0].item<float>(), 0.125f);
  EXPECT_FLOAT_EQ(b.q[1][0].item<float>(), 0.9987502603949663f);
  EXPECT_FALSE(b.points.defined());
  EXPECT_THROW(make_samples(ds, "validation"), std::invalid_argument);
}

TEST(Loader, TrainingOrderIsSeededEpochPermutations) {
  const std::size_t n = 10;
  const int batch = 3;  // 3 batches per epoch, one image left out per epoch
  for (std::int64_t epoch = 0; epoch < 3; ++epoch) {
    std::set<std::size_t> seen;
    for (int b = 0; b < 3; ++b) {
      for (auto i : BatchLoader::training_indices(n, batch, 5, epoch * 3 + b)) {
        EXPECT_LT(i, n);
        EXPECT_TRUE(seen.insert(i).second) << "index " << i << " twice in epoch " << epoch;
      }
    }
    EXPECT_EQ(seen.size(), 9u);
  }
  EXPECT_EQ(BatchLoader::training_indices(n, batch, 5, 4), BatchLoader::training_indices(n, batch, 5, 4));
  EXPECT_NE(BatchLoader::training_indices(n, batch, 5, 0), BatchLoader::training_indices(n, batch, 5, 3))
      << "each epoch has its own permutation";
  EXPECT_NE(BatchLoader::training_indices(n, batch, 5, 0), BatchLoader::training_indices(n, batch, 6, 0));
  EXPECT_THROW(BatchLoader::training_indices(2, 3, 0, 0), std::invalid_argument);
}

TEST(Loader, BatchesDoNotDependOnWorkersOrOrderOfRequests) {
  TempDir tmp("trainers_street");
  testing::write_small_street(tmp.path(), 12, 4, 64, 48);
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  SampleOptions so;
  so.with_points = true;
  const auto samples = make_samples(ds, "train", so);
  LoaderOptions a;
  a.batch = 4;
  a.resize = 48;
  a.crop = 40;
  a.seed = 9;
  a.workers = 1;
  LoaderOptions c = a;
  c.workers = 3;
  c.cache_mib = 0;  // decode every time
  BatchLoader one(samples, a), three(samples, c);
  for (std::int64_t it : {0, 1, 2, 3, 7}) {
    const Batch x = one.get(it);
    const Batch y = three.get(it);
    EXPECT_EQ(x.indices, y.indices);
    EXPECT_TRUE(torch::equal(x.images, y.images)) << "iteration " << it;
    EXPECT_TRUE(torch::equal(x.intrinsics, y.intrinsics));
    EXPECT_TRUE(torch::equal(x.points, y.points));
    EXPECT_TRUE(torch::equal(x.offsets, y.offsets));
  }
  EXPECT_TRUE(torch::equal(three.get(2).images, one.get(2).images)) << "asked again, out of order";
}

// Colour jitter by hand: byte b is v = b / 255 in [0, 1] and becomes min(1, gain cast v^gamma),
// written on crop_to_tensor's scale 2 x - 1.
TEST(Pixels, PhotometricChangeByHand) {
  RgbImage im;
  im.width = 2;
  im.height = 1;
  im.rgb = {0, 64, 128, 200, 255, 30};
  Photometric p;
  p.gain = 1.2;
  p.gamma = 0.8;
  p.cast[0] = 1.0;
  p.cast[1] = 0.9;
  p.cast[2] = 1.1;
  const torch::Tensor t = crop_to_tensor(im, 0, 0, 2, 1, p);
  auto a = t.accessor<float, 3>();
  for (int x = 0; x < 2; ++x) {
    for (int c = 0; c < 3; ++c) {
      const double v = im.rgb[static_cast<std::size_t>(3 * x + c)] / 255.0;
      const double expect = 2 * std::min(1.0, 1.2 * p.cast[c] * std::pow(v, 0.8)) - 1;
      EXPECT_NEAR(a[c][0][x], expect, 1e-6) << "pixel " << x << " channel " << c;
    }
  }
  EXPECT_FLOAT_EQ(a[1][0][1], 1.0f);  // 255 in green: 1.2 x 0.9 > 1, clipped
  // The identity changes nothing (but rounding).
  EXPECT_TRUE(torch::allclose(crop_to_tensor(im, 0, 0, 2, 1, Photometric{}), crop_to_tensor(im, 0, 0, 2, 1), 0, 1e-6));
  // Strength s: u = 0 and 1 are the ends of each range, 0.5 the identity.
  const Photometric lo = photometric_from_uniforms(0.25, {0.0, 0.0, 0.0, 0.5, 1.0});
  EXPECT_DOUBLE_EQ(lo.gain, 0.75);
  EXPECT_DOUBLE_EQ(lo.gamma, std::exp(-0.25));
  EXPECT_DOUBLE_EQ(lo.cast[0], 0.9);
  EXPECT_DOUBLE_EQ(lo.cast[1], 1.0);
  EXPECT_DOUBLE_EQ(lo.cast[2], 1.1);
  const Photometric hi = photometric_from_uniforms(0.25, {1.0, 1.0, 0.5, 0.5, 0.5});
  EXPECT_DOUBLE_EQ(hi.gain, 1.25);
  EXPECT_DOUBLE_EQ(hi.gamma, std::exp(0.25));
}

// Colour jitter changes the pixels, not the images chosen or their crops; it is a pure
// function of (seed, iteration, slot), so a second loader and a data-parallel shard draw the
// same; each image of a batch gets its own change; evaluation (centre crops) gets none.
TEST(Loader, ColourJitterIsSeededPerImageAndLeavesCropsAlone) {
  TempDir tmp("trainers_jitter");
  testing::write_small_street(tmp.path(), 12, 4, 64, 48);
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  const auto samples = make_samples(ds, "train", SampleOptions{});
  LoaderOptions plain;
  plain.batch = 4;
  plain.resize = 48;
  plain.crop = 40;
  plain.seed = 5;
  plain.workers = 1;
  LoaderOptions jitter = plain;
  jitter.color_jitter = 0.25;
  LoaderOptions shard = jitter;
  shard.shards = 2;
  shard.shard = 1;
  BatchLoader a(samples, plain), b(samples, jitter), c(samples, jitter), d(samples, shard);
  for (std::int64_t it : {0, 3}) {
    const Batch x = a.get(it), y = b.get(it), z = c.get(it), w = d.get(it);
    EXPECT_EQ(x.indices, y.indices);
    EXPECT_EQ(x.crops, y.crops);
    EXPECT_TRUE(torch::equal(y.images, z.images));
    EXPECT_TRUE(torch::equal(w.images, y.images.slice(0, 2, 4))) << "shard 1 holds slots 2 and 3";
    std::vector<double> ratio;
    for (int k = 0; k < 4; ++k) {
      EXPECT_FALSE(torch::equal(x.images[k], y.images[k])) << "slot " << k;
      // Mean brightness in [0, 1] before and after: within the jitter's reach of each other.
      const double before = (x.images[k].mean().item<double>() + 1) / 2;
      const double after = (y.images[k].mean().item<double>() + 1) / 2;
      ratio.push_back(after / before);
      EXPECT_GT(after / before, 0.6);
      EXPECT_LT(after / before, 1.5);
    }
    EXPECT_NE(ratio[0], ratio[1]);
  }
  LoaderOptions eval = jitter;
  eval.random_crop = false;
  eval.shuffle = false;
  LoaderOptions eval_plain = plain;
  eval_plain.random_crop = false;
  eval_plain.shuffle = false;
  EXPECT_TRUE(torch::equal(BatchLoader(samples, eval).get(0).images, BatchLoader(samples, eval_plain).get(0).images));
}

TEST(Loader, MissingImageIsAnErrorNamingTheFile) {
  TempDir tmp("trainers_missing");
  SpotDataset spot;
  spot.write(tmp.path());
  std::filesystem::remove(tmp.path() / "images" / "spot1.png");
  const datasets::Dataset ds = datasets::read_dataset(tmp.path());
  LoaderOptions lo;
  lo.batch = 2;
  lo.resize = 96;
  lo.crop = 80;
  BatchLoader loader(make_samples(ds, "train"), lo);
  try {
    loader.get(0);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("spot1.png"));
  }
  lo.crop = 100;  // larger than --resize
  EXPECT_THROW(BatchLoader(make_samples(ds, "train"), lo), std::invalid_argument);
}

}  // namespace
}  // namespace geomloss::trainers
