// COLMAP's camera models (src/base/camera_models.h in COLMAP 3.8): every model id 0-10 is
// known by id, name and parameter count, so any COLMAP model reads and writes unchanged.
// Projection (camera frame -> pixel, with distortion) is implemented for SIMPLE_PINHOLE,
// PINHOLE, SIMPLE_RADIAL, RADIAL and OPENCV; the others throw
// std::invalid_argument("projection not implemented for model X").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "geomloss/projection.h"

namespace geomloss::sfm {

struct Camera;

enum class CameraModelId : int {
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
  kFOV = 7,
  kSimpleRadialFisheye = 8,
  kRadialFisheye = 9,
  kThinPrismFisheye = 10,
};

struct CameraModel {
  CameraModelId id;
  const char* name;        // as COLMAP writes it in cameras.txt, e.g. "SIMPLE_RADIAL"
  int num_params;          // the length of Camera::params
  const char* params_info; // the parameter order, e.g. "f, cx, cy, k"
  bool can_project;        // project_normalized() is implemented for it
  // Where the pinhole part sits in Camera::params, as COLMAP's focal_length_idxs,
  // principal_point_idxs and extra_params_idxs: fx and fy share an index for one-focal
  // models; the parameters from first_extra_param on are distortion (or other extras).
  int fx_param, fy_param, cx_param, cy_param, first_extra_param;
};

inline constexpr int kNumCameraModels = 11;

// The table, indexed by model id.
const std::array<CameraModel, kNumCameraModels>& camera_models();
// nullptr when the id or the name is not one of COLMAP's models.
const CameraModel* find_camera_model(int id);
const CameraModel* find_camera_model(std::string_view name);
// The entry of a valid id.
const CameraModel& camera_model(CameraModelId id);

// Pixel of the normalised image point (u, v) = (X/Z, Y/Z) under the model's distortion
// and intrinsics, exactly as COLMAP's WorldToImage: (u, v) -> (u + du, v + dv) ->
// (fx (u + du) + cx, fy (v + dv) + cy). Throws std::invalid_argument for a model that
// cannot project, or when params has the wrong length.
Eigen::Vector2d project_normalized(CameraModelId model, const std::vector<double>& params,
                                   const Eigen::Vector2d& uv);

// The pinhole part of a camera: fx, fy, cx, cy from the model's parameter indices (above)
// and the image size. Distortion is not part of it.
struct PinholeIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::uint64_t width = 0, height = 0;

  // The intrinsics alone, as the core's projection functions take them.
  geomloss::PinholeIntrinsics pinhole() const { return {fx, fy, cx, cy}; }
};

// The pinhole part of a camera of a model that can project (ids 0-4); distortion_ignored
// (optional) is set true when the model has a non-zero distortion parameter.
// std::invalid_argument for other models or a wrong parameter count.
PinholeIntrinsics pinhole_intrinsics(const Camera& camera, bool* distortion_ignored = nullptr);

// True when the camera has a non-zero distortion parameter.
bool has_distortion(const Camera& camera);

}  // namespace geomloss::sfm
