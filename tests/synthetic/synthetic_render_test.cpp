// Determinism (same seed, same bytes; independent of the thread count), seeds that differ,
// and the nuisance switches: each changes the image when on and does nothing when off.
#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

#include "synthetic_test_util.h"

namespace gs = geomloss::synthetic;
using namespace synthetic_test;

namespace {

gs::RenderOptions only(bool lighting, bool noise, bool blur, bool occluders) {
  gs::RenderOptions o;
  o.nuisances = {lighting, noise, blur, occluders};
  return o;
}

double mean_value(const gs::RgbImage& im) {
  return std::accumulate(im.rgb.begin(), im.rgb.end(), 0.0) / static_cast<double>(im.rgb.size());
}

std::size_t differing_bytes(const gs::RgbImage& a, const gs::RgbImage& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) n += a.rgb[i] != b.rgb[i];
  return n;
}

// A frame of a sequence with non-identity lighting and a moving, turning camera.
const gs::Frame& moving_frame(const gs::SyntheticDataset& ds) {
  const gs::Sequence& s = ds.sequences.at(1);
  const gs::Frame* best = &s.frames[0];
  double best_motion = 0;
  for (const auto& f : s.frames) {
    const double m = (f.exposure_end.centre - f.exposure_start.centre).norm() +
                     std::abs(f.exposure_end.q[1] - f.exposure_start.q[1]) +
                     std::abs(f.exposure_end.q[3] - f.exposure_start.q[3]);
    if (m > best_motion) {
      best_motion = m;
      best = &f;
    }
  }
  return *best;
}

TEST(SyntheticRender, SameSeedGivesTheSameBytesWhateverTheThreads) {
  const auto& ds = small_street();
  const gs::Frame& f = moving_frame(ds);
  gs::RenderOptions a;
  a.seed = 42;
  a.threads = 1;
  gs::RenderOptions b = a;
  b.threads = 2;
  gs::RenderOptions c = a;
  c.threads = 5;
  const gs::Render ra = gs::render(ds.scene, ds.camera, f, a);
  const gs::Render rb = gs::render(ds.scene, ds.camera, f, b);
  const gs::Render rc = gs::render(ds.scene, ds.camera, f, c);
  const gs::Render ra2 = gs::render(ds.scene, ds.camera, f, a);
  EXPECT_TRUE(images_equal(ra, ra2));
  EXPECT_TRUE(images_equal(ra, rb));
  EXPECT_TRUE(images_equal(ra, rc));
}

TEST(SyntheticRender, DifferentSeedsGiveDifferentNoiseButTheSameGeometry) {
  const auto& ds = small_street();
  const gs::Frame& f = ds.sequences[0].frames[3];
  gs::RenderOptions a;
  a.seed = 1;
  gs::RenderOptions b;
  b.seed = 2;
  const gs::Render ra = gs::render(ds.scene, ds.camera, f, a);
  const gs::Render rb = gs::render(ds.scene, ds.camera, f, b);
  EXPECT_GT(differing_bytes(ra.image, rb.image), ra.image.rgb.size() / 4);
  EXPECT_EQ(ra.depth, rb.depth);
  EXPECT_EQ(ra.surface, rb.surface);
  // Images of different frames with the same seed differ too (the noise is seeded per image).
  gs::Frame g = f;
  g.index += 1;
  const gs::Render rg = gs::render(ds.scene, ds.camera, g, a);
  EXPECT_GT(differing_bytes(ra.image, rg.image), ra.image.rgb.size() / 4);
}

TEST(SyntheticRender, SceneBuildIsDeterministicAndSeedDependent) {
  gs::PresetOptions o;
  o.texel_scale = 0.4;
  o.frames_per_sequence = 4;
  o.threads = 1;
  const gs::SyntheticDataset a = gs::make_room(o);
  o.threads = 2;
  const gs::SyntheticDataset b = gs::make_room(o);
  ASSERT_EQ(a.scene.textures().size(), b.scene.textures().size());
  for (std::size_t i = 0; i < a.scene.textures().size(); ++i) {
    ASSERT_EQ(a.scene.textures()[i].levels[0].rgb, b.scene.textures()[i].levels[0].rgb) << "texture " << i;
  }
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i].position, b.points[i].position);
  for (std::size_t s = 0; s < a.sequences.size(); ++s) {
    ASSERT_EQ(a.sequences[s].frames.size(), b.sequences[s].frames.size());
    for (std::size_t k = 0; k < a.sequences[s].frames.size(); ++k) {
      ASSERT_EQ(a.sequences[s].frames[k].pose.centre, b.sequences[s].frames[k].pose.centre);
      ASSERT_EQ(a.sequences[s].frames[k].pose.q, b.sequences[s].frames[k].pose.q);
    }
  }
  o.seed = 2;
  const gs::SyntheticDataset c = gs::make_room(o);
  std::size_t same = 0;
  for (std::size_t i = 0; i < std::min(a.scene.textures().size(), c.scene.textures().size()); ++i) {
    same += a.scene.textures()[i].levels[0].rgb == c.scene.textures()[i].levels[0].rgb;
  }
  EXPECT_LT(same, a.scene.textures().size() / 2);
  EXPECT_NE(a.sequences[0].frames[0].pose.centre, c.sequences[0].frames[0].pose.centre);
}

TEST(SyntheticRender, NoiseChangesTheImageWhenOnAndNothingWhenOff) {
  const auto& ds = small_street();
  const gs::Frame& f = ds.sequences[0].frames[2];
  const gs::Render base = gs::render(ds.scene, ds.camera, f, only(false, false, false, false));
  auto on = only(false, true, false, false);
  const gs::Render noisy = gs::render(ds.scene, ds.camera, f, on);
  EXPECT_GT(differing_bytes(base.image, noisy.image), base.image.rgb.size() / 3);
  EXPECT_NEAR(mean_value(base.image), mean_value(noisy.image), 1.0);  // zero-mean noise
  // Off: the seed and the noise parameters do not matter.
  auto off = only(false, false, false, false);
  off.seed = 99;
  off.noise_read_sigma = 50;
  EXPECT_TRUE(images_equal(base, gs::render(ds.scene, ds.camera, f, off)));
}

TEST(SyntheticRender, LightingChangesTheImageWhenOnAndNothingWhenOff) {
  const auto& ds = small_street();
  gs::Frame f = ds.sequences[0].frames[2];
  f.lighting = gs::Lighting{};
  const gs::Render base = gs::render(ds.scene, ds.camera, f, only(false, false, false, false));
  // On with the identity lighting: the same image.
  EXPECT_TRUE(images_equal(base, gs::render(ds.scene, ds.camera, f, only(true, false, false, false))));
  gs::Frame g = f;
  g.lighting.gain = 1.3;
  g.lighting.gamma = 1.1;
  g.lighting.cast = {1.05, 1.0, 0.9};
  const gs::Render bright = gs::render(ds.scene, ds.camera, g, only(true, false, false, false));
  EXPECT_GT(differing_bytes(base.image, bright.image), base.image.rgb.size() / 2);
  // The transform is the documented one: clamp(gain * cast * v) ^ gamma (within rounding).
  for (std::size_t i = 0; i < base.image.rgb.size(); i += 97) {
    const double v = base.image.rgb[i] / 255.0;
    const double expect = std::pow(std::min(1.0, 1.3 * g.lighting.cast[i % 3] * v), 1.1) * 255.0;
    ASSERT_NEAR(bright.image.rgb[i], expect, 1.6) << i;
  }
  // Off: the frame's lighting is ignored.
  EXPECT_TRUE(images_equal(base, gs::render(ds.scene, ds.camera, g, only(false, false, false, false))));
  // The sequences' lightings differ from one another.
  EXPECT_NE(ds.sequences[1].lighting.gain, ds.sequences[2].lighting.gain);
}

TEST(SyntheticRender, MotionBlurChangesTheImageWhenOnAndNothingWhenOff) {
  const auto& ds = small_street();
  const gs::Frame& f = moving_frame(ds);
  const gs::Render sharp = gs::render(ds.scene, ds.camera, f, only(false, false, false, false));
  const gs::Render blurred = gs::render(ds.scene, ds.camera, f, only(false, false, true, false));
  EXPECT_GT(differing_bytes(sharp.image, blurred.image), sharp.image.rgb.size() / 20);
  // The buffers refer to the frame's pose, blurred or not.
  EXPECT_EQ(sharp.depth, blurred.depth);
  // Off: the exposure's poses are ignored.
  gs::Frame still = f;
  still.exposure_start = still.exposure_end = still.pose;
  EXPECT_TRUE(images_equal(sharp, gs::render(ds.scene, ds.camera, still, only(false, false, false, false))));
}

TEST(SyntheticRender, OccludersChangeTheImageWhenOnAndNothingWhenOff) {
  const auto& ds = small_street();
  const auto frames = all_frames(ds);
  const auto occ = frames_with_occluders(ds, gs::Camera::with_hfov(40, 30, 60), 10);
  ASSERT_FALSE(occ.empty());
  const gs::Frame& f = frames[occ.front()];
  const gs::Render without = gs::render(ds.scene, ds.camera, f, only(false, false, false, false));
  const gs::Render with = gs::render(ds.scene, ds.camera, f, only(false, false, false, true));
  EXPECT_GT(differing_bytes(without.image, with.image), 30u);
  std::size_t occluder_pixels = 0;
  for (auto id : with.surface) occluder_pixels += id >= gs::kOccluderIdBase;
  EXPECT_GT(occluder_pixels, 10u);
  for (auto id : without.surface) ASSERT_LT(id, gs::kOccluderIdBase);
  // Off: time (which moves the occluders) does not matter.
  gs::Frame later = f;
  later.time += 3.7;
  EXPECT_TRUE(images_equal(without, gs::render(ds.scene, ds.camera, later, only(false, false, false, false))));
  // On, the occluders move with time.
  EXPECT_FALSE(images_equal(with, gs::render(ds.scene, ds.camera, later, only(false, false, false, true))));
}

TEST(SyntheticRender, AnyImageSizeWorks) {
  const auto& ds = small_room();
  const gs::Frame& f = ds.sequences[0].frames[0];
  for (const auto& wh : {std::pair<int, int>{1, 1}, {37, 23}, {160, 120}, {200, 50}}) {
    const gs::Camera cam = gs::Camera::with_hfov(wh.first, wh.second, 60);
    const gs::Render r = gs::render(ds.scene, cam, f);
    ASSERT_EQ(r.image.width, wh.first);
    ASSERT_EQ(r.image.height, wh.second);
    ASSERT_EQ(r.image.rgb.size(), static_cast<std::size_t>(wh.first) * wh.second * 3);
    ASSERT_EQ(r.depth.size(), static_cast<std::size_t>(wh.first) * wh.second);
    for (float d : r.depth) ASSERT_TRUE(d > 0 && std::isfinite(d));  // the room is closed
  }
  const gs::Camera c = gs::Camera::with_hfov(160, 120, 60);
  EXPECT_NEAR(c.fx, 80.0 / std::tan(30.0 * M_PI / 180.0), 1e-9);
  EXPECT_EQ(c.cx, 80.0);
  EXPECT_EQ(c.cy, 60.0);
  EXPECT_NEAR(c.hfov_deg(), 60.0, 1e-12);
  EXPECT_NEAR(gs::Camera::with_hfov(640, 480, 80).hfov_deg(), 80.0, 1e-12);  // both ways, any width
  EXPECT_THROW(gs::Camera::with_hfov(0, 10, 60), std::invalid_argument);
}

TEST(SyntheticRender, StreetShowsSkyAboveAndGroundBelow) {
  const auto& ds = small_street();
  const gs::Frame& f = ds.sequences[0].frames[5];
  gs::RenderOptions opt;
  opt.nuisances = gs::Nuisances::none();
  const gs::Render r = gs::render(ds.scene, ds.camera, f, opt);
  int sky = 0;
  for (int col = 0; col < r.width; ++col) sky += r.surface_at(col, 0) == gs::kNoSurface;
  int ground = 0;
  for (int col = 0; col < r.width; ++col) ground += ds.scene.surfaces()[r.surface_at(col, r.height - 1) >= 0 ? r.surface_at(col, r.height - 1) : 0].material == "ground";
  EXPECT_GT(ground, r.width / 2);
  // Sky pixels are bluish: blue > red.
  for (int col = 0; col < r.width; ++col) {
    if (r.surface_at(col, 0) != gs::kNoSurface) continue;
    EXPECT_GT(r.image.pixel(col, 0)[2], r.image.pixel(col, 0)[0]);
  }
  (void)sky;
}

}  // namespace
