// Camera model table (ids, names, parameter counts as in COLMAP's documentation), the
// projection of each implemented model against hand-computed values, and the pose
// conventions of Image (q world-to-camera, t = -R c).
#include <gtest/gtest.h>

#include <cmath>

#include "geomloss/sfm/camera_models.h"
#include "geomloss/sfm/scene.h"

namespace geomloss::sfm {
namespace {

TEST(sfm_camera_models, TableMatchesColmap) {
  struct Expected {
    int id;
    const char* name;
    int num_params;
  };
  const Expected expected[] = {
      {0, "SIMPLE_PINHOLE", 3}, {1, "PINHOLE", 4},         {2, "SIMPLE_RADIAL", 4},
      {3, "RADIAL", 5},         {4, "OPENCV", 8},          {5, "OPENCV_FISHEYE", 8},
      {6, "FULL_OPENCV", 12},   {7, "FOV", 5},             {8, "SIMPLE_RADIAL_FISHEYE", 4},
      {9, "RADIAL_FISHEYE", 5}, {10, "THIN_PRISM_FISHEYE", 12},
  };
  ASSERT_EQ(camera_models().size(), 11u);
  for (const Expected& e : expected) {
    const CameraModel* by_id = find_camera_model(e.id);
    ASSERT_NE(by_id, nullptr) << e.id;
    EXPECT_EQ(static_cast<int>(by_id->id), e.id);
    EXPECT_STREQ(by_id->name, e.name);
    EXPECT_EQ(by_id->num_params, e.num_params) << e.name;
    EXPECT_EQ(find_camera_model(e.name), by_id);
    // params_info lists exactly num_params names.
    int commas = 0;
    for (const char* c = by_id->params_info; *c; ++c) commas += *c == ',';
    EXPECT_EQ(commas + 1, e.num_params) << e.name;
    EXPECT_EQ(by_id->can_project, e.id <= 4) << e.name;
  }
  EXPECT_EQ(find_camera_model(-1), nullptr);
  EXPECT_EQ(find_camera_model(11), nullptr);
  EXPECT_EQ(find_camera_model("simple_pinhole"), nullptr);  // names are case-sensitive
  EXPECT_EQ(find_camera_model("RAD_TAN_THIN_PRISM_FISHEYE"), nullptr);  // not in COLMAP 3.8
}

Eigen::Vector2d px(CameraModelId m, std::vector<double> params, double u, double v) {
  return project_normalized(m, params, Eigen::Vector2d(u, v));
}

TEST(sfm_camera_models, SimplePinholeAndPinhole) {
  // SIMPLE_PINHOLE f=100, c=(50, 40); (u, v) = (0.2, -0.1) -> (70, 30).
  const Eigen::Vector2d a = px(CameraModelId::kSimplePinhole, {100, 50, 40}, 0.2, -0.1);
  EXPECT_DOUBLE_EQ(a.x(), 70);
  EXPECT_DOUBLE_EQ(a.y(), 30);
  // PINHOLE fx=100, fy=200, c=(50, 40) -> (70, 20).
  const Eigen::Vector2d b = px(CameraModelId::kPinhole, {100, 200, 50, 40}, 0.2, -0.1);
  EXPECT_DOUBLE_EQ(b.x(), 70);
  EXPECT_DOUBLE_EQ(b.y(), 20);
}

TEST(sfm_camera_models, SimpleRadialAndRadial) {
  // r2 = 0.04 + 0.01 = 0.05. SIMPLE_RADIAL k=0.1: radial = 0.005, factor 1.005:
  // x = 100 * 0.2 * 1.005 + 50 = 70.1, y = 100 * -0.1 * 1.005 + 40 = 29.95.
  const Eigen::Vector2d a = px(CameraModelId::kSimpleRadial, {100, 50, 40, 0.1}, 0.2, -0.1);
  EXPECT_NEAR(a.x(), 70.1, 1e-12);
  EXPECT_NEAR(a.y(), 29.95, 1e-12);
  // RADIAL k1=0.1, k2=2: radial = 0.005 + 2 * 0.0025 = 0.01, factor 1.01:
  // x = 20.2 + 50 = 70.2, y = -10.1 + 40 = 29.9.
  const Eigen::Vector2d b = px(CameraModelId::kRadial, {100, 50, 40, 0.1, 2}, 0.2, -0.1);
  EXPECT_NEAR(b.x(), 70.2, 1e-12);
  EXPECT_NEAR(b.y(), 29.9, 1e-12);
}

TEST(sfm_camera_models, OpenCV) {
  // fx=100, fy=200, c=(50, 40), k1=0.1, k2=2, p1=0.01, p2=-0.02 at (u, v) = (0.2, -0.1):
  // r2 = 0.05, radial = 0.01, uv = -0.02.
  // du = 0.2*0.01 + 2*0.01*(-0.02) + (-0.02)*(0.05 + 2*0.04) = 0.002 - 0.0004 - 0.0026 = -0.001
  // dv = -0.1*0.01 + 2*(-0.02)*(-0.02) + 0.01*(0.05 + 2*0.01) = -0.001 + 0.0008 + 0.0007 = 0.0005
  // x = 100 * (0.2 - 0.001) + 50 = 69.9; y = 200 * (-0.1 + 0.0005) + 40 = 20.1.
  const Eigen::Vector2d a =
      px(CameraModelId::kOpenCV, {100, 200, 50, 40, 0.1, 2, 0.01, -0.02}, 0.2, -0.1);
  EXPECT_NEAR(a.x(), 69.9, 1e-12);
  EXPECT_NEAR(a.y(), 20.1, 1e-12);
  // Tangential terms alone: k = 0, p1 = 0.01, p2 = 0 at (0.2, -0.1):
  // du = 2*0.01*(-0.02) = -0.0004, dv = 0.01*(0.05 + 0.02) = 0.0007.
  const Eigen::Vector2d b =
      px(CameraModelId::kOpenCV, {100, 200, 50, 40, 0, 0, 0.01, 0}, 0.2, -0.1);
  EXPECT_NEAR(b.x(), 100 * (0.2 - 0.0004) + 50, 1e-12);
  EXPECT_NEAR(b.y(), 200 * (-0.1 + 0.0007) + 40, 1e-12);
}

TEST(sfm_camera_models, OtherModelsSayProjectionIsNotImplemented) {
  for (int id = 5; id <= 10; ++id) {
    const CameraModel& m = *find_camera_model(id);
    const std::vector<double> params(static_cast<std::size_t>(m.num_params), 1.0);
    try {
      project_normalized(m.id, params, Eigen::Vector2d(0.1, 0.1));
      ADD_FAILURE() << m.name << " projected";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("projection not implemented for model ") + m.name);
    }
  }
}

TEST(sfm_camera_models, WrongParameterCountIsAnError) {
  EXPECT_THROW(px(CameraModelId::kPinhole, {100, 50, 40}, 0, 0), std::invalid_argument);
  EXPECT_THROW(px(CameraModelId::kOpenCV, {1, 2, 3, 4}, 0, 0), std::invalid_argument);
}

// A camera rotated 90 degrees about +z: q = (cos 45, 0, 0, sin 45), R = [[0,-1,0],[1,0,0],[0,0,1]].
Image rotated_image() {
  Image im;
  im.id = 4;
  im.camera_id = 9;
  const double h = std::sqrt(0.5);
  im.q = {h, 0, 0, h};
  im.set_centre(Eigen::Vector3d(1, 2, 3));
  return im;
}

TEST(sfm_camera_models, PoseConventions) {
  const Image im = rotated_image();
  const Eigen::Matrix3d R = im.rotation();
  EXPECT_NEAR(R(0, 1), -1, 1e-15);
  EXPECT_NEAR(R(1, 0), 1, 1e-15);
  EXPECT_NEAR(R(2, 2), 1, 1e-15);
  // t = -R c = -(-2, 1, 3) = (2, -1, -3).
  EXPECT_NEAR(im.t.x(), 2, 1e-15);
  EXPECT_NEAR(im.t.y(), -1, 1e-15);
  EXPECT_NEAR(im.t.z(), -3, 1e-15);
  EXPECT_NEAR((im.centre() - Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-15);
  // The centre maps to the camera origin; -q is the same rotation.
  EXPECT_NEAR(im.world_to_camera(Eigen::Vector3d(1, 2, 3)).norm(), 0, 1e-15);
  Image neg = im;
  for (double& v : neg.q) v = -v;
  EXPECT_NEAR((neg.centre() - im.centre()).norm(), 0, 1e-15);
  // A non-unit q is the rotation of q / |q|.
  Image scaled = im;
  for (double& v : scaled.q) v *= 3;
  EXPECT_NEAR((scaled.rotation() - R).norm(), 0, 1e-15);
  Image zero = im;
  zero.q = {0, 0, 0, 0};
  EXPECT_THROW(zero.rotation(), std::invalid_argument);
}

TEST(sfm_camera_models, ProjectWorldPoint) {
  const Image im = rotated_image();
  Camera cam;
  cam.id = 9;
  cam.model = CameraModelId::kPinhole;
  cam.params = {100, 200, 50, 40};
  // g = c + R^T (0.2, -0.1, 1) * 2 is seen at (u, v) = (0.2, -0.1) -> (70, 20).
  const Eigen::Vector3d g = im.centre() + im.rotation().transpose() * Eigen::Vector3d(0.4, -0.2, 2);
  const std::optional<Eigen::Vector2d> uv = project(cam, im, g);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 70, 1e-12);
  EXPECT_NEAR(uv->y(), 20, 1e-12);
  // Behind the camera and at the centre: no pixel.
  const Eigen::Vector3d behind = im.centre() - im.rotation().transpose() * Eigen::Vector3d(0, 0, 1);
  EXPECT_FALSE(project(cam, im, behind).has_value());
  EXPECT_FALSE(project(cam, im, im.centre()).has_value());
  // The camera must be the image's.
  Camera other = cam;
  other.id = 10;
  EXPECT_THROW(project(other, im, g), std::invalid_argument);
  // A model without projection.
  Camera fisheye = cam;
  fisheye.model = CameraModelId::kOpenCVFisheye;
  fisheye.params.assign(8, 1.0);
  EXPECT_THROW(project(fisheye, im, g), std::invalid_argument);
}

}  // namespace
}  // namespace geomloss::sfm
