// Per-image visibility (visibility.h): pinhole intrinsics of each supported model, the
// visible points of hand-made scenes, and the seeded cap that must not depend on threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "geomloss/datasets/visibility.h"

namespace geomloss::datasets {

using namespace geomloss::sfm;
namespace {

Camera make_camera(CameraModelId model, std::vector<double> params) {
  Camera c;
  c.id = 1;
  c.model = model;
  c.width = 100;
  c.height = 80;
  c.params = std::move(params);
  return c;
}

TEST(sfm_visibility, PinholeIntrinsicsOfEachModel) {
  bool distorted = true;
  sfm::PinholeIntrinsics k = pinhole_intrinsics(make_camera(CameraModelId::kSimplePinhole, {7, 3, 4}), &distorted);
  EXPECT_EQ(k.fx, 7);
  EXPECT_EQ(k.fy, 7);
  EXPECT_EQ(k.cx, 3);
  EXPECT_EQ(k.cy, 4);
  EXPECT_EQ(k.width, 100u);
  EXPECT_EQ(k.height, 80u);
  EXPECT_FALSE(distorted);
  k = pinhole_intrinsics(make_camera(CameraModelId::kPinhole, {7, 8, 3, 4}), &distorted);
  EXPECT_EQ(k.fy, 8);
  EXPECT_EQ(k.cx, 3);
  EXPECT_FALSE(distorted);
  k = pinhole_intrinsics(make_camera(CameraModelId::kSimpleRadial, {7, 3, 4, 0.1}), &distorted);
  EXPECT_EQ(k.fx, 7);
  EXPECT_EQ(k.cy, 4);
  EXPECT_TRUE(distorted);
  k = pinhole_intrinsics(make_camera(CameraModelId::kSimpleRadial, {7, 3, 4, 0}), &distorted);
  EXPECT_FALSE(distorted);
  k = pinhole_intrinsics(make_camera(CameraModelId::kRadial, {7, 3, 4, 0, 0.2}), &distorted);
  EXPECT_EQ(k.fy, 7);
  EXPECT_TRUE(distorted);
  k = pinhole_intrinsics(make_camera(CameraModelId::kOpenCV, {7, 8, 3, 4, 0, 0, 0, 1e-9}), &distorted);
  EXPECT_EQ(k.fx, 7);
  EXPECT_EQ(k.fy, 8);
  EXPECT_EQ(k.cx, 3);
  EXPECT_EQ(k.cy, 4);
  EXPECT_TRUE(distorted);
  EXPECT_THROW(pinhole_intrinsics(make_camera(CameraModelId::kOpenCVFisheye, {7, 8, 3, 4, 0, 0, 0, 0})),
               std::invalid_argument);
  EXPECT_THROW(pinhole_intrinsics(make_camera(CameraModelId::kPinhole, {7, 8, 3})), std::invalid_argument);
}

// Two images: image 5 sees points 30, 10 (twice) and has an observation without a point;
// image 2 sees point 20 only.
Scene hand_scene() {
  Scene s;
  s.cameras[1] = make_camera(CameraModelId::kSimpleRadial, {50, 40, 30, 0.01});
  s.cameras[2] = make_camera(CameraModelId::kPinhole, {60, 61, 50, 40});
  Image a;
  a.id = 5;
  a.name = "a";
  a.camera_id = 1;
  a.points2D = {{Eigen::Vector2d(1, 2), 30}, {Eigen::Vector2d(3, 4), 10},
                {Eigen::Vector2d(5, 6), kInvalidPoint3DId}, {Eigen::Vector2d(7, 8), 10}};
  Image b;
  b.id = 2;
  b.name = "b";
  b.camera_id = 2;
  b.points2D = {{Eigen::Vector2d(9, 9), 20}};
  s.images[a.id] = a;
  s.images[b.id] = b;
  auto point = [&](point3D_t id, Eigen::Vector3d xyz, std::vector<TrackElement> track) {
    Point3D p;
    p.id = id;
    p.xyz = xyz;
    p.track = std::move(track);
    s.points3D[id] = p;
  };
  point(10, {1, 2, 3}, {{5, 1}, {5, 3}});
  point(20, {4, 5, 6}, {{2, 0}});
  point(30, {7, 8, 9}, {{5, 0}});
  point(40, {0, 0, 0}, {});
  return s;
}

TEST(sfm_visibility, VisiblePointsFromObservations) {
  const Scene s = hand_scene();
  VisibilityOptions options;
  options.frame_offset = Eigen::Vector3d(1, 1, 1);
  const std::vector<ImageVisibility> all = compute_visibility(s, {}, options);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].image_id, 2u);  // ascending ids
  EXPECT_EQ(all[0].name, "b");
  EXPECT_EQ(all[0].ids, (std::vector<point3D_t>{20}));
  EXPECT_EQ(all[0].xyz[0], Eigen::Vector3d(3, 4, 5));
  EXPECT_EQ(all[0].intrinsics.fy, 61);
  EXPECT_FALSE(all[0].distortion_ignored);
  const ImageVisibility& a = all[1];
  EXPECT_EQ(a.image_id, 5u);
  EXPECT_EQ(a.ids, (std::vector<point3D_t>{10, 30}));  // distinct, ascending
  EXPECT_EQ(a.num_visible, 2u);
  EXPECT_EQ(a.xyz[0], Eigen::Vector3d(0, 1, 2));
  EXPECT_EQ(a.xyz[1], Eigen::Vector3d(6, 7, 8));
  EXPECT_EQ(a.xy[0], Eigen::Vector2d(3, 4));  // the first observation of point 10
  EXPECT_EQ(a.xy[1], Eigen::Vector2d(1, 2));
  EXPECT_EQ(a.intrinsics.fx, 50);
  EXPECT_EQ(a.intrinsics.cx, 40);
  EXPECT_TRUE(a.distortion_ignored);

  const std::vector<ImageVisibility> some = compute_visibility(s, {5, 2});
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].image_id, 5u);  // the order asked for
  EXPECT_EQ(some[0].xyz[0], Eigen::Vector3d(1, 2, 3));  // no offset by default
  EXPECT_THROW(compute_visibility(s, {3}), std::invalid_argument);
  Scene broken = s;
  broken.points3D.erase(30);
  EXPECT_THROW(compute_visibility(broken, {5}), std::invalid_argument);
  Scene fisheye = s;
  fisheye.cameras[1] = make_camera(CameraModelId::kFOV, {1, 1, 1, 1, 0.1});
  EXPECT_THROW(compute_visibility(fisheye), std::invalid_argument);
}

// Many images seeing many points, observations in a shuffled order.
Scene big_scene(int images, int points) {
  Scene s;
  s.cameras[1] = make_camera(CameraModelId::kPinhole, {100, 100, 50, 40});
  for (int p = 0; p < points; ++p) {
    Point3D pt;
    pt.id = static_cast<point3D_t>(1000 + 7 * p);
    pt.xyz = Eigen::Vector3d(p, -p, 2 * p);
    s.points3D[pt.id] = pt;
  }
  for (int i = 0; i < images; ++i) {
    Image im;
    im.id = static_cast<image_t>(i + 1);
    im.name = std::to_string(i);
    im.camera_id = 1;
    for (int p = 0; p < points; ++p) {
      const int q = (p * 37 + i * 11) % points;  // a permutation of the points
      if ((q + i) % 3 == 0) continue;
      Point3D& pt = s.points3D.at(static_cast<point3D_t>(1000 + 7 * q));
      pt.track.push_back({im.id, static_cast<point2D_t>(im.points2D.size())});
      im.points2D.push_back({Eigen::Vector2d(q, i), pt.id});
    }
    s.images[im.id] = im;
  }
  return s;
}

TEST(sfm_visibility, CapIsSeededAndIndependentOfThreads) {
  const Scene s = big_scene(24, 300);
  VisibilityOptions options;
  options.max_points_per_image = 50;
  options.seed = 17;
  options.num_threads = 1;
  const auto one = compute_visibility(s, {}, options);
  options.num_threads = 4;
  const auto four = compute_visibility(s, {}, options);
  options.num_threads = 13;
  const auto many = compute_visibility(s, {}, options);
  ASSERT_EQ(one.size(), 24u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].ids.size(), 50u);
    EXPECT_EQ(one[i].num_visible, 200u);
    EXPECT_EQ(one[i].ids, four[i].ids);
    EXPECT_EQ(one[i].ids, many[i].ids);
    EXPECT_TRUE(std::is_sorted(one[i].ids.begin(), one[i].ids.end()));
    // The kept ones are the 50 of smallest rank (computed here independently).
    std::vector<std::pair<std::uint64_t, point3D_t>> ranked;
    for (const Point2D& p : s.images.at(one[i].image_id).points2D) {
      ranked.emplace_back(visibility_rank(17, one[i].image_id, p.point3D_id), p.point3D_id);
    }
    std::sort(ranked.begin(), ranked.end());
    std::vector<point3D_t> expected;
    for (int k = 0; k < 50; ++k) expected.push_back(ranked[static_cast<std::size_t>(k)].second);
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(one[i].ids, expected);
    // xyz and xy follow their ids.
    for (std::size_t k = 0; k < one[i].ids.size(); ++k) {
      EXPECT_EQ(one[i].xyz[k], s.points3D.at(one[i].ids[k]).xyz);
      EXPECT_EQ(one[i].xy[k].x(), static_cast<double>((one[i].ids[k] - 1000) / 7));
    }
  }
  // A larger cap keeps a superset; another seed another subset; no cap keeps all.
  options.max_points_per_image = 80;
  const auto larger = compute_visibility(s, {}, options);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_TRUE(std::includes(larger[i].ids.begin(), larger[i].ids.end(), one[i].ids.begin(), one[i].ids.end()));
  }
  options.max_points_per_image = 50;
  options.seed = 18;
  const auto other = compute_visibility(s, {}, options);
  EXPECT_NE(other[0].ids, one[0].ids);
  options.max_points_per_image = 0;
  const auto all = compute_visibility(s, {}, options);
  EXPECT_EQ(all[0].ids.size(), 200u);
}

}  // namespace
}  // namespace geomloss::datasets
