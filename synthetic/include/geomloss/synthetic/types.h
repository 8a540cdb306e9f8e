// Plain value types shared by the synthetic scene generator: poses, the pinhole camera,
// images, per-sequence lighting and the frames of a trajectory.
//
// Conventions (as everywhere in geomloss, docs/formats.md):
//  - A pose is (centre, q): centre is the camera centre in world coordinates (metres), q is a
//    Hamilton quaternion stored (w, x, y, z) that rotates world into camera coordinates.
//    A world point g is seen at camera coordinates R(q) (g - centre), pixels K R(q) (g - centre).
//  - The camera frame is COLMAP's: it looks down +z, x points right, y points down.
//  - Pixel (col, row) covers [col, col + 1) x [row, row + 1); its centre is (col + 0.5,
//    row + 0.5), as in COLMAP. cx = width / 2, cy = height / 2 is the image centre.
//  - The synthetic worlds are metric with z up (see presets.h for each preset's layout).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/projection.h"

namespace geomloss::synthetic {

struct Pose {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::array<double, 4> q{1.0, 0.0, 0.0, 0.0};  // w, x, y, z; world -> camera

  // Row-major world-to-camera rotation R(q) (q is normalised first; throws on a zero q).
  std::array<double, 9> rotation() const;
  // R(q) (g - centre).
  Eigen::Vector3d to_camera(const Eigen::Vector3d& g) const;
};

// The pose of a camera at `centre` whose optical axis points along `forward` (world, any
// length) with image "up" as close as possible to world `up`, then rolled by `roll_rad`
// about the optical axis (the camera's x axis turns towards its y axis).
// Throws std::invalid_argument when forward is zero or parallel to up.
Pose look_along(const Eigen::Vector3d& centre, const Eigen::Vector3d& forward,
                const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(), double roll_rad = 0.0);

// Pose at fraction s in [0, 1] between a and b: centre linear, rotation by slerp.
Pose interpolate(const Pose& a, const Pose& b, double s);

// Pinhole camera without distortion (COLMAP's PINHOLE model).
struct Camera {
  int width = 160;
  int height = 120;
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // Square pixels, principal point at the image centre, the given horizontal field of view.
  static Camera with_hfov(int width, int height, double hfov_deg = 60.0);
  double hfov_deg() const;  // horizontal field of view (degrees)
  PinholeIntrinsics intrinsics() const { return {fx, fy, cx, cy}; }
};

// 8-bit RGB, row-major, interleaved (r, g, b), no padding.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
  std::uint8_t* pixel(int col, int row) { return &rgb[(static_cast<std::size_t>(row) * width + col) * 3]; }
  const std::uint8_t* pixel(int col, int row) const {
    return &rgb[(static_cast<std::size_t>(row) * width + col) * 3];
  }
};

// A global photometric change, drawn once per sequence: every display value v in [0, 1]
// becomes clamp(gain * cast[c] * v) ^ gamma. The identity is gain 1, gamma 1, cast (1, 1, 1).
struct Lighting {
  double gain = 1.0;
  double gamma = 1.0;
  std::array<double, 3> cast{1.0, 1.0, 1.0};
};

// One image to render. `pose` is the pose at the middle of the exposure: the depth and id
// buffers and the visible points refer to it. exposure_start / exposure_end are the poses
// when the shutter opens and closes; the motion-blur nuisance averages over the path between
// them (a still camera has all three equal).
struct Frame {
  int index = 0;     // global image index: seeds the sensor noise together with the render seed
  int sequence = 0;  // index into the dataset's sequences
  double time = 0;   // seconds; drives the moving occluders
  double exposure_s = 0;  // shutter open time (occluders move during it too)
  Pose pose;
  Pose exposure_start;
  Pose exposure_end;
  Lighting lighting;  // this frame's (used when the lighting nuisance is on)
};

// A run of frames along one path: training sequences and test sequences are disjoint paths.
struct Sequence {
  std::string name;
  bool test = false;
  Lighting lighting;  // the sequence's own; its frames' lighting drifts about it over time
  std::vector<Frame> frames;
};

}  // namespace geomloss::synthetic
