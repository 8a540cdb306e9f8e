#include "geomloss/sfm/camera_models.h"

#include "geomloss/sfm/scene.h"

#include <stdexcept>

namespace geomloss::sfm {

const std::array<CameraModel, kNumCameraModels>& camera_models() {
  // Ids, names, parameter counts and the indices of fx, fy, cx, cy and the first extra
  // parameter, as in COLMAP's camera model definitions.
  static const std::array<CameraModel, kNumCameraModels> table = {{
      {CameraModelId::kSimplePinhole, "SIMPLE_PINHOLE", 3, "f, cx, cy", true, 0, 0, 1, 2, 3},
      {CameraModelId::kPinhole, "PINHOLE", 4, "fx, fy, cx, cy", true, 0, 1, 2, 3, 4},
      {CameraModelId::kSimpleRadial, "SIMPLE_RADIAL", 4, "f, cx, cy, k", true, 0, 0, 1, 2, 3},
      {CameraModelId::kRadial, "RADIAL", 5, "f, cx, cy, k1, k2", true, 0, 0, 1, 2, 3},
      {CameraModelId::kOpenCV, "OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2", true, 0, 1, 2, 3, 4},
      {CameraModelId::kOpenCVFisheye, "OPENCV_FISHEYE", 8, "fx, fy, cx, cy, k1, k2, k3, k4",
       false, 0, 1, 2, 3, 4},
      {CameraModelId::kFullOpenCV, "FULL_OPENCV", 12,
       "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6", false, 0, 1, 2, 3, 4},
      {CameraModelId::kFOV, "FOV", 5, "fx, fy, cx, cy, omega", false, 0, 1, 2, 3, 4},
      {CameraModelId::kSimpleRadialFisheye, "SIMPLE_RADIAL_FISHEYE", 4, "f, cx, cy, k", false, 0, 0, 1, 2, 3},
      {CameraModelId::kRadialFisheye, "RADIAL_FISHEYE", 5, "f, cx, cy, k1, k2", false, 0, 0, 1, 2, 3},
      {CameraModelId::kThinPrismFisheye, "THIN_PRISM_FISHEYE", 12,
       "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1", false, 0, 1, 2, 3, 4},
  }};
  return table;
}

const CameraModel* find_camera_model(int id) {
  if (id < 0 || id >= kNumCameraModels) return nullptr;
  return &camera_models()[static_cast<std::size_t>(id)];
}

const CameraModel* find_camera_model(std::string_view name) {
  for (const CameraModel& m : camera_models()) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

const CameraModel& camera_model(CameraModelId id) {
  const CameraModel* m = find_camera_model(static_cast<int>(id));
  if (m == nullptr) {
    throw std::invalid_argument("unknown camera model id " + std::to_string(static_cast<int>(id)));
  }
  return *m;
}

Eigen::Vector2d project_normalized(CameraModelId model, const std::vector<double>& params,
                                   const Eigen::Vector2d& uv) {
  const CameraModel& m = camera_model(model);
  if (!m.can_project) {
    throw std::invalid_argument(std::string("projection not implemented for model ") + m.name);
  }
  if (params.size() != static_cast<std::size_t>(m.num_params)) {
    throw std::invalid_argument(std::string("camera model ") + m.name + " takes " +
                                std::to_string(m.num_params) + " parameters (" + m.params_info +
                                "), got " + std::to_string(params.size()));
  }
  const double u = uv.x(), v = uv.y();
  const double* p = params.data();
  switch (model) {
    case CameraModelId::kSimplePinhole:  // f, cx, cy
      return {p[0] * u + p[1], p[0] * v + p[2]};
    case CameraModelId::kPinhole:  // fx, fy, cx, cy
      return {p[0] * u + p[2], p[1] * v + p[3]};
    case CameraModelId::kSimpleRadial: {  // f, cx, cy, k
      const double radial = p[3] * (u * u + v * v);
      return {p[0] * (u + u * radial) + p[1], p[0] * (v + v * radial) + p[2]};
    }
    case CameraModelId::kRadial: {  // f, cx, cy, k1, k2
      const double r2 = u * u + v * v;
      const double radial = p[3] * r2 + p[4] * r2 * r2;
      return {p[0] * (u + u * radial) + p[1], p[0] * (v + v * radial) + p[2]};
    }
    case CameraModelId::kOpenCV: {  // fx, fy, cx, cy, k1, k2, p1, p2
      const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7];
      const double u2 = u * u, v2 = v * v, uv2 = u * v, r2 = u2 + v2;
      const double radial = k1 * r2 + k2 * r2 * r2;
      const double du = u * radial + 2 * p1 * uv2 + p2 * (r2 + 2 * u2);
      const double dv = v * radial + 2 * p2 * uv2 + p1 * (r2 + 2 * v2);
      return {p[0] * (u + du) + p[2], p[1] * (v + dv) + p[3]};
    }
    default:
      break;
  }
  throw std::invalid_argument(std::string("projection not implemented for model ") + m.name);
}

PinholeIntrinsics pinhole_intrinsics(const Camera& camera, bool* distortion_ignored) {
  const CameraModel& model = camera.model_info();
  if (static_cast<int>(camera.params.size()) != model.num_params) {
    throw std::invalid_argument("camera " + std::to_string(camera.id) + " (" + model.name + ") has " +
                                std::to_string(camera.params.size()) + " parameters, expected " +
                                std::to_string(model.num_params));
  }
  if (!model.can_project) {
    throw std::invalid_argument("camera " + std::to_string(camera.id) + ": model " + model.name +
                                " has no pinhole part for visibility (supported: SIMPLE_PINHOLE, "
                                "PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)");
  }
  const std::vector<double>& p = camera.params;
  PinholeIntrinsics k;
  k.fx = p[static_cast<std::size_t>(model.fx_param)];
  k.fy = p[static_cast<std::size_t>(model.fy_param)];
  k.cx = p[static_cast<std::size_t>(model.cx_param)];
  k.cy = p[static_cast<std::size_t>(model.cy_param)];
  k.width = camera.width;
  k.height = camera.height;
  if (distortion_ignored != nullptr) *distortion_ignored = has_distortion(camera);
  return k;
}

bool has_distortion(const Camera& camera) {
  const CameraModel& model = camera.model_info();
  for (std::size_t i = static_cast<std::size_t>(model.first_extra_param); i < camera.params.size(); ++i) {
    if (camera.params[i] != 0) return true;
  }
  return false;
}

}  // namespace geomloss::sfm
