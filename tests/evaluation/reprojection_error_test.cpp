// The reprojection error of evaluation (reprojection_error.h) and the errors in the label
// camera's axes (error_directions.h), against values computed by hand.
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "geomloss/evaluation/error_directions.h"
#include "geomloss/evaluation/reprojection_error.h"
#include "geomloss/testing/evaluations.h"

namespace geomloss::evaluation {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const Eigen::Vector4d kIdentity(1, 0, 0, 0);

// A 100 x 80 image, f = 100, principal point (50, 40); the label camera at the origin looking
// down +z sees (0,0,10) at (50, 40), (1,0,10) at (60, 40) and (0,1,5) at (50, 60); (0,0,-5) is
// behind it and never counted.
sfm::PinholeIntrinsics camera() {
  sfm::PinholeIntrinsics k;
  k.fx = k.fy = 100;
  k.cx = 50;
  k.cy = 40;
  k.width = 100;
  k.height = 80;
  return k;
}
const std::vector<Eigen::Vector3d> kPoints = {{0, 0, 10}, {1, 0, 10}, {0, 1, 5}, {0, 0, -5}};

ReprojectionError at(const Eigen::Vector3d& centre, const Eigen::Vector4d& q = kIdentity, bool localized = true) {
  return reprojection_error(kPoints, camera(), localized, centre, q, Eigen::Vector3d::Zero(), kIdentity);
}

TEST(evaluation_reprojection_error, HandComputed) {
  // The label pose itself: zero everywhere, every point in view.
  ReprojectionError e = at(Eigen::Vector3d::Zero());
  EXPECT_EQ(e.visible, 3u);
  EXPECT_EQ(e.in_view, 3u);
  EXPECT_DOUBLE_EQ(e.mean_px, 0);
  EXPECT_DOUBLE_EQ(e.median_px, 0);
  // 0.5 to the right: the points move left by f 0.5 / Z = 5, 5 and 10 pixels.
  e = at({0.5, 0, 0});
  EXPECT_EQ(e.in_view, 3u);
  EXPECT_DOUBLE_EQ(e.mean_px, 20.0 / 3);
  EXPECT_DOUBLE_EQ(e.median_px, 5);
  EXPECT_FALSE(e.failed());
  // 7 forward: (0,0,10) stays at (50,40), (1,0,10) goes to u = 100/3 + 50 (70/3 px from 60),
  // (0,1,5) is behind the camera: +inf for the median, not in the mean.
  e = at({0, 0, 7});
  EXPECT_EQ(e.visible, 3u);
  EXPECT_EQ(e.in_view, 2u);
  EXPECT_NEAR(e.median_px, 70.0 / 3, 1e-12);
  EXPECT_NEAR(e.mean_px, 35.0 / 3, 1e-12);
}

TEST(evaluation_reprojection_error, FailuresAndNotAvailable) {
  // Turned round (180 degrees about y): every point behind the camera, none in view: a failure.
  ReprojectionError e = at(Eigen::Vector3d::Zero(), Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_EQ(e.visible, 3u);
  EXPECT_EQ(e.in_view, 0u);
  EXPECT_EQ(e.median_px, kInf);
  EXPECT_EQ(e.mean_px, kInf);
  EXPECT_TRUE(e.failed());
  // No pose at all.
  e = at(Eigen::Vector3d::Zero(), kIdentity, false);
  EXPECT_EQ(e.visible, 3u);
  EXPECT_EQ(e.in_view, 0u);
  EXPECT_TRUE(e.failed());
  // No observed point: not available, not a failure.
  e = reprojection_error({}, camera(), true, Eigen::Vector3d::Zero(), kIdentity, Eigen::Vector3d::Zero(), kIdentity);
  EXPECT_FALSE(e.available());
  EXPECT_FALSE(e.failed());
  EXPECT_TRUE(std::isnan(e.median_px));
  // A camera without an image size cannot say what is in view: not available either.
  sfm::PinholeIntrinsics no_size = camera();
  no_size.width = 0;
  EXPECT_FALSE(reprojection_error(kPoints, no_size, true, Eigen::Vector3d::Zero(), kIdentity, Eigen::Vector3d::Zero(),
                                  kIdentity)
                   .available());
  // Two of the three points behind the predicted camera: an infinite median, yet not a failure
  // while a point is in view. At z = 7.5 turned round (180 degrees about y), the camera sees
  // (0,1,5) at depth 2.5, (u, v) = (50, 80) on the image's edge, 20 px from the label's (50, 60);
  // the two at z = 10 are behind it.
  e = at({0, 0, 7.5}, Eigen::Vector4d(0, 0, 1, 0));
  EXPECT_EQ(e.visible, 3u);
  EXPECT_EQ(e.in_view, 1u);
  EXPECT_FALSE(e.failed());
  EXPECT_EQ(e.median_px, kInf);
  EXPECT_NEAR(e.mean_px, 20, 1e-9);
  e = at({0, 0, 11});  // beyond every point, looking away from them all
  EXPECT_TRUE(e.failed());
}

TEST(evaluation_reprojection_error, InViewCountsOnlyPointsInsideTheImage) {
  // 10 to the left: u = 150 (0,0,10), 160 (1,0,10) and 250 (0,1,5): all in front, none inside.
  const ReprojectionError e = at({-10, 0, 0});
  EXPECT_EQ(e.in_view, 0u);
  EXPECT_TRUE(e.failed());
  // 0.2 to the left: 2, 2 and 4 pixels right, all inside.
  const ReprojectionError near = at({-0.2, 0, 0});
  EXPECT_EQ(near.in_view, 3u);
  EXPECT_NEAR(near.median_px, 2, 1e-12);
}

PoseResult result(const Eigen::Vector3d& predicted_centre, const Eigen::Vector4d& predicted_q,
                  const Eigen::Vector3d& label_centre, const Eigen::Vector4d& label_q) {
  return testing::pose_result(label_centre, label_q, predicted_centre, predicted_q);
}

TEST(evaluation_error_directions, InTheLabelCamerasAxes) {
  // The label camera turned 90 degrees about y: q = (cos 45, 0, sin 45, 0), R = [[0,0,1],[0,1,0],
  // [-1,0,0]]: world +x is its backward direction (camera -z), world +z its right (camera +x).
  const double h = std::sqrt(0.5);
  const Eigen::Vector4d label(h, 0, h, 0);
  const Eigen::Vector3d c(1, 2, 3);
  ErrorDirections d = error_directions(result(c + Eigen::Vector3d(1, 0, 0), label, c, label));
  EXPECT_NEAR(d.position[0], 0, 1e-15);
  EXPECT_NEAR(d.position[1], 0, 1e-15);
  EXPECT_NEAR(d.position[2], -1, 1e-15);
  d = error_directions(result(c + Eigen::Vector3d(0, 0, 2), label, c, label));
  EXPECT_NEAR(d.position[0], 2, 1e-15);
  // The prediction turned a further 10 degrees about the camera's x axis: R_pred = R_x R_label,
  // so R_pred R_label^T = R_x(10 deg): pitch 10, yaw and roll 0. q_x = (cos 5, sin 5, 0, 0).
  const double a = 5 * M_PI / 180;
  const Eigen::Vector4d qx(std::cos(a), std::sin(a), 0, 0);
  // q_x * label (Hamilton).
  const Eigen::Vector4d predicted(qx[0] * label[0] - qx[1] * label[1] - qx[2] * label[2] - qx[3] * label[3],
                                  qx[0] * label[1] + qx[1] * label[0] + qx[2] * label[3] - qx[3] * label[2],
                                  qx[0] * label[2] - qx[1] * label[3] + qx[2] * label[0] + qx[3] * label[1],
                                  qx[0] * label[3] + qx[1] * label[2] - qx[2] * label[1] + qx[3] * label[0]);
  d = error_directions(result(c, predicted, c, label));
  EXPECT_NEAR(d.rotation_deg[0], 10, 1e-12);
  EXPECT_NEAR(d.rotation_deg[1], 0, 1e-12);
  EXPECT_NEAR(d.rotation_deg[2], 0, 1e-12);
  // -q is the same rotation; the norm is the geodesic rotation error.
  d = error_directions(result(c, -predicted, c, label));
  EXPECT_NEAR(d.rotation_deg[0], 10, 1e-12);
  EXPECT_NEAR(d.rotation_deg.norm(), rotation_error_deg(result(c, predicted, c, label)), 1e-9);
  // A yaw of -30 degrees: the rotation about y, negative.
  const double b = -15 * M_PI / 180;
  d = error_directions(result(c, Eigen::Vector4d(std::cos(b), 0, std::sin(b), 0), c, kIdentity));
  EXPECT_NEAR(d.rotation_deg[1], -30, 1e-12);
  // No pose: NaN.
  PoseResult failed = result(c, label, c, label);
  failed.localized = false;
  EXPECT_TRUE(std::isnan(error_directions(failed).position[0]));
}

TEST(evaluation_error_directions, PearsonCorrelation) {
  EXPECT_NEAR(pearson_correlation({1, 2, 3}, {2, 4, 6}), 1, 1e-15);
  EXPECT_NEAR(pearson_correlation({1, 2, 3}, {3, 2, 1}), -1, 1e-15);
  // dx = dy = (-1.5, -0.5, 0.5, 1.5) but for the middle two swapped: 4 / 5.
  EXPECT_NEAR(pearson_correlation({1, 2, 3, 4}, {1, 3, 2, 4}), 0.8, 1e-15);
  EXPECT_TRUE(std::isnan(pearson_correlation({1, 2}, {1, 2})));
  EXPECT_TRUE(std::isnan(pearson_correlation({1, 1, 1}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(pearson_correlation({1, kInf, 1}, {1, 2, 3})));
  EXPECT_THROW(pearson_correlation({1, 2, 3}, {1, 2}), std::invalid_argument);
  // Over results: right against yaw. Label at the origin, identity; each prediction moved right
  // by t and turned about y by 2t degrees, so the correlation is 1; down against pitch is
  // undefined (no vertical error).
  std::vector<PoseResult> rs;
  for (double t : {0.1, 0.5, -0.3, 0.8}) {
    const double half = t * M_PI / 180;  // (2t degrees) / 2
    rs.push_back(result({t, 0, 0}, Eigen::Vector4d(std::cos(half), 0, std::sin(half), 0), Eigen::Vector3d::Zero(),
                        kIdentity));
  }
  const ErrorCorrelations c = error_correlations(rs);
  EXPECT_NEAR(c.right_yaw, 1, 1e-12);
  EXPECT_TRUE(std::isnan(c.down_pitch));
}

}  // namespace
}  // namespace geomloss::evaluation
