// The presets' layout, trajectories and scene points.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include <gtest/gtest.h>

#include "synthetic_test_util.h"

namespace gs = geomloss::synthetic;
using namespace synthetic_test;

namespace {

double yaw_deg(const gs::Pose& p) {
  const Eigen::Vector3d forward = rotation_of(p).row(2).transpose();  // optical axis in the world
  return std::atan2(forward.y(), forward.x()) * 180.0 / M_PI;
}

void expect_points_on_their_surfaces(const gs::SyntheticDataset& ds) {
  for (const auto& p : ds.points) {
    ASSERT_GE(p.surface, 0);
    const gs::Rect& r = ds.scene.surfaces()[static_cast<std::size_t>(p.surface)].rect;
    ASSERT_EQ(p.position[r.axis], r.offset);
    ASSERT_GE(p.position[r.u_axis], r.u0);
    ASSERT_LE(p.position[r.u_axis], r.u1);
    ASSERT_GE(p.position[r.v_axis], r.v0);
    ASSERT_LE(p.position[r.v_axis], r.v1);
  }
}

void expect_cameras_in_free_space(const gs::SyntheticDataset& ds, double clearance) {
  const Eigen::Vector3d dirs[6] = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  for (const auto& f : all_frames(ds)) {
    for (const auto& d : dirs) {
      const gs::RayHit h = ds.scene.intersect(f.pose.centre, d);
      ASSERT_TRUE(!h.hit() || h.t > clearance) << "camera " << f.index << " at " << f.pose.centre.transpose()
                                               << " is " << h.t << " m from surface " << h.surface;
    }
  }
}

void expect_frames_well_formed(const gs::SyntheticDataset& ds) {
  int index = 0;
  for (std::size_t s = 0; s < ds.sequences.size(); ++s) {
    for (const auto& f : ds.sequences[s].frames) {
      ASSERT_EQ(f.index, index++);
      ASSERT_EQ(f.sequence, static_cast<int>(s));
      const double qn = std::sqrt(f.pose.q[0] * f.pose.q[0] + f.pose.q[1] * f.pose.q[1] + f.pose.q[2] * f.pose.q[2] +
                                  f.pose.q[3] * f.pose.q[3]);
      ASSERT_NEAR(qn, 1.0, 1e-12);
      ASSERT_GE(f.pose.q[0], 0.0);
      // The exposure brackets the pose.
      ASSERT_LT((f.exposure_start.centre - f.pose.centre).norm(), 0.1);
      ASSERT_LT((f.exposure_end.centre - f.pose.centre).norm(), 0.1);
      ASSERT_GT(f.exposure_s, 0.0);
    }
  }
}

TEST(SyntheticPresets, StreetLayout) {
  const auto& ds = small_street();
  EXPECT_EQ(ds.name, "street");
  EXPECT_EQ(ds.camera.width, 160);
  EXPECT_EQ(ds.camera.height, 120);
  EXPECT_NEAR(ds.camera.hfov_deg(), 80, 1e-9);  // the wide lens (synth's default --hfov)
  // About 100 m x 50 m of square inside the facades.
  EXPECT_LE(ds.scene.bounds_min().x(), -50);
  EXPECT_GE(ds.scene.bounds_max().x(), 50);
  EXPECT_NEAR(ds.scene.bounds_min().z(), 0, 1e-12);
  EXPECT_GE(ds.points.size(), 20000u);  // tens of thousands
  expect_points_on_their_surfaces(ds);
  expect_frames_well_formed(ds);
  expect_cameras_in_free_space(ds, 0.5);
  ASSERT_EQ(ds.sequences.size(), 9u);
  int train = 0, test = 0;
  for (const auto& s : ds.sequences) (s.test ? test : train)++;
  EXPECT_EQ(train, 6);
  EXPECT_EQ(test, 3);
  EXPECT_GE(ds.scene.occluders().size(), 10u);
}

TEST(SyntheticPresets, StreetCamerasWalkAtEyeHeightPanningToBothSidesOnSeparatePaths) {
  const auto& ds = small_street();
  std::vector<Eigen::Vector3d> train;
  int sideways = 0, frames = 0;
  for (const auto& s : ds.sequences) {
    // The walking direction: from the sequence's first centre to its last.
    const Eigen::Vector3d walk = s.frames.back().pose.centre - s.frames.front().pose.centre;
    const double heading = std::atan2(walk.y(), walk.x()) * 180 / M_PI;
    double most_left = 0, most_right = 0;
    for (const auto& f : s.frames) {
      ASSERT_GT(f.pose.centre.z(), 1.45);
      ASSERT_LT(f.pose.centre.z(), 1.8);
      // The view's angle from the walking direction, signed (positive to the left).
      const double off = std::remainder(yaw_deg(f.pose) - heading, 360.0);
      // The pan reaches 55-70 deg, plus up to 6 deg of jitter and the walk's small sway.
      EXPECT_LT(std::abs(off), 80.0) << s.name << ": never turned further than the pan reaches";
      most_left = std::max(most_left, off);
      most_right = std::min(most_right, off);
      sideways += std::abs(off) > 40.0;
      ++frames;
      if (!s.test) train.push_back(f.pose.centre);
    }
    // Every walk looks at the facades on both sides (SfM's parallax, and ties between the sides).
    EXPECT_GT(most_left, 40.0) << s.name;
    EXPECT_LT(most_right, -40.0) << s.name;
  }
  // A sine pan of 55-70 deg spends about half its time beyond 40 deg.
  EXPECT_GT(static_cast<double>(sideways) / frames, 0.35) << "looking at the facades beside the walk";
  // Test frames lie on other paths: far from every training frame, except where a test path
  // crosses one of the transverse training paths.
  int near = 0, test_frames = 0;
  for (const auto& s : ds.sequences) {
    if (!s.test) continue;
    for (const auto& f : s.frames) {
      double best = 1e9;
      for (const auto& c : train) best = std::min(best, (c - f.pose.centre).head<2>().norm());
      near += best < 1.0;
      ++test_frames;
    }
  }
  EXPECT_LT(static_cast<double>(near) / test_frames, 0.1);
}

// Lighting: each sequence its own, close to the identity (the first is the identity), and a slow
// drift within the sequence, so lighting varies within every walk more than between walks.
TEST(SyntheticPresets, LightingDriftsWithinASequenceAndDiffersLittleBetweenThem) {
  for (const gs::SyntheticDataset* ds : {&small_street(), &small_room()}) {
    SCOPED_TRACE(ds->name);
    const auto& first = ds->sequences.at(0).lighting;
    EXPECT_EQ(first.gain, 1.0);
    EXPECT_EQ(first.gamma, 1.0);
    for (const auto& s : ds->sequences) {
      EXPECT_NEAR(s.lighting.gain, 1.0, 0.04 + 1e-12) << s.name;
      EXPECT_NEAR(s.lighting.gamma, 1.0, 0.04 + 1e-12) << s.name;
      for (double c : s.lighting.cast) EXPECT_NEAR(c, 1.0, 0.02 + 1e-12) << s.name;
      double lo = 1e9, hi = -1e9;
      for (const auto& f : s.frames) {
        // Drift bounds: gain * (1 +- 0.15), gamma * e^(+-0.1), cast * (1 +- 0.04).
        EXPECT_LE(std::abs(f.lighting.gain / s.lighting.gain - 1), 0.15 + 1e-12) << s.name;
        EXPECT_LE(std::abs(std::log(f.lighting.gamma / s.lighting.gamma)), 0.1 + 1e-12) << s.name;
        for (int c = 0; c < 3; ++c) {
          EXPECT_LE(std::abs(f.lighting.cast[static_cast<std::size_t>(c)] / s.lighting.cast[static_cast<std::size_t>(c)] - 1),
                    0.04 + 1e-12);
        }
        lo = std::min(lo, f.lighting.gain);
        hi = std::max(hi, f.lighting.gain);
      }
      // Over a sequence (40 s and more) the gain drifts by more than the sequences differ.
      EXPECT_GT(hi - lo, 0.08) << s.name << ": the lighting does not drift";
    }
  }
}

// The room's sequences are loops around its middle; each test loop lies between training
// loops: its frames are 0.1 m and more from every training frame.
TEST(SyntheticPresets, RoomTestLoopsRunBetweenTrainingLoops) {
  const auto& ds = small_room();
  std::vector<Eigen::Vector3d> train;
  for (const auto& s : ds.sequences) {
    if (!s.test) {
      for (const auto& f : s.frames) train.push_back(f.pose.centre);
    }
  }
  std::vector<double> nearest;
  for (const auto& s : ds.sequences) {
    if (!s.test) continue;
    for (const auto& f : s.frames) {
      double best = 1e9;
      for (const auto& c : train) best = std::min(best, (c - f.pose.centre).norm());
      nearest.push_back(best);
    }
  }
  ASSERT_FALSE(nearest.empty());
  std::sort(nearest.begin(), nearest.end());
  EXPECT_GT(nearest[nearest.size() / 2], 0.11) << "median distance of a test camera to the training ones";
}

TEST(SyntheticPresets, RoomLayoutAndHandHeldSequences) {
  const auto& ds = small_room();
  EXPECT_EQ(ds.name, "room");
  EXPECT_NEAR(ds.camera.hfov_deg(), 60, 1e-9);
  EXPECT_NEAR(ds.scene.bounds_min().x(), 0, 1e-12);
  EXPECT_NEAR(ds.scene.bounds_max().x(), 4, 1e-12);
  EXPECT_NEAR(ds.scene.bounds_max().y(), 3, 1e-12);
  EXPECT_NEAR(ds.scene.bounds_max().z(), 2.5, 1e-12);
  EXPECT_GE(ds.points.size(), 2000u);
  expect_points_on_their_surfaces(ds);
  expect_frames_well_formed(ds);
  expect_cameras_in_free_space(ds, 0.3);
  ASSERT_EQ(ds.sequences.size(), 10u);  // 8 training loops, 2 test loops
  // Loops around (2, 1.25) of radii up to 1.05 x 1.2 and 0.65 x 1.2 (4 % wobble): clear of the
  // cabinet (x < 0.35), the sideboard and plant (x > 3.5) and the desk (y > 2.3).
  for (const auto& f : all_frames(ds)) {
    ASSERT_GE(f.pose.centre.x(), 0.65);
    ASSERT_LE(f.pose.centre.x(), 3.35);
    ASSERT_GE(f.pose.centre.y(), 0.4);
    ASSERT_LE(f.pose.centre.y(), 2.1);
    ASSERT_GE(f.pose.centre.z(), 1.05);
    ASSERT_LE(f.pose.centre.z(), 1.75);
  }
  // Sequences are distinct trajectories: no two start at the same place or view.
  std::set<std::pair<long, long>> starts;
  for (const auto& s : ds.sequences) {
    starts.insert({std::lround(s.frames[0].pose.centre.x() * 100), std::lround(yaw_deg(s.frames[0].pose))});
  }
  EXPECT_EQ(starts.size(), ds.sequences.size());
  // Hand-held: the camera moves at walking-in-a-room speeds (under 0.5 m/s between frames).
  for (const auto& s : ds.sequences) {
    for (std::size_t k = 1; k < s.frames.size(); ++k) {
      const double dt = s.frames[k].time - s.frames[k - 1].time;
      ASSERT_LT((s.frames[k].pose.centre - s.frames[k - 1].pose.centre).norm() / dt, 0.5);
    }
  }
}

TEST(SyntheticPresets, PresetNames) {
  EXPECT_EQ(gs::preset_names(), (std::vector<std::string>{"street", "room"}));
  try {
    gs::make_preset("forest");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("forest"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("street, room"), std::string::npos);
  }
}

TEST(SyntheticPresets, PointsSitOnTextureCorners) {
  // A point's neighbourhood on its texture has contrast: the colours around it differ.
  const auto& ds = small_room();
  int contrasted = 0;
  for (const auto& p : ds.points) {
    const gs::Surface& s = ds.scene.surfaces()[static_cast<std::size_t>(p.surface)];
    const gs::Texture& t = ds.scene.textures()[static_cast<std::size_t>(s.texture)];
    const gs::Rect& r = s.rect;
    const double a = r.s_flip ? r.u1 - p.position[r.u_axis] : p.position[r.u_axis] - r.u0;
    const double b = r.t_flip ? r.v1 - p.position[r.v_axis] : p.position[r.v_axis] - r.v0;
    float lo = 1, hi = 0;
    for (int dj = -3; dj <= 3; ++dj) {
      for (int di = -3; di <= 3; ++di) {
        float c[3];
        t.sample_level(0, static_cast<float>(a * t.scale_s + di), static_cast<float>(b * t.scale_t + dj), c);
        const float l = 0.3f * c[0] + 0.6f * c[1] + 0.1f * c[2];
        lo = std::min(lo, l);
        hi = std::max(hi, l);
      }
    }
    contrasted += hi - lo > 0.08f;
  }
  EXPECT_GT(static_cast<double>(contrasted) / ds.points.size(), 0.8);
}

}  // namespace
