// The ray-casting renderer. Per pixel: four rays on a rotated 2 x 2 grid (sub-pixel offsets
// (3/8, 1/8), (7/8, 3/8), (1/8, 5/8), (5/8, 7/8)) shaded with trilinear-filtered textures
// (bilinear on the two mip levels around the ray's footprint) and averaged, plus one ray
// through the pixel centre at the frame's pose that fills the depth and id buffers. With
// motion blur on, each pixel traces 4 * blur_samples rays, each at its own instant of the
// exposure (pose interpolated between exposure_start and exposure_end, occluders moved).
// Shading: albedo * (ambient + diffuse max(0, n . sun) + sky_light max(0, n_z)), optional
// haze; rays that escape see the sky (evaluated once per pixel) or the background.
// Rows are shared among threads; each row's sensor noise comes from its own generator seeded
// by hash_seed({seed, frame.index, row}), so the bytes do not depend on the number of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "geomloss/synthetic/scene.h"
#include "geomloss/synthetic/types.h"

namespace geomloss::synthetic {

// Each nuisance can be switched off, and then has no effect at all on the image.
struct Nuisances {
  bool lighting = true;     // the frame's Lighting (gain, gamma, colour cast)
  bool noise = true;        // sensor noise: Gaussian with variance read^2 + shot * value
  bool motion_blur = true;  // average over the exposure (poses and occluders move)
  bool occluders = true;    // the scene's moving occluders are drawn (and hide points)

  static Nuisances none() { return {false, false, false, false}; }
};

struct RenderOptions {
  Nuisances nuisances;
  double noise_read_sigma = 2.0;  // DN (of 255)
  double noise_shot = 0.04;       // DN per DN of signal
  int blur_samples = 2;           // motion blur on: 4 * blur_samples rays per pixel, each at its own instant
  int threads = 0;                // <= 0: std::thread::hardware_concurrency()
  std::uint64_t seed = 0;         // sensor-noise seed
};

struct Render {
  int width = 0, height = 0;
  Nuisances nuisances;  // the switches it was rendered with
  RgbImage image;
  // Camera depth z of the surface seen through each pixel's centre at frame.pose (metres;
  // +infinity where the ray escapes), row-major. Includes the occluders when they are on.
  std::vector<float> depth;
  // Which surface that centre ray hit: a static rectangle index, kOccluderIdBase + k for
  // occluder k, or kNoSurface.
  std::vector<std::int32_t> surface;

  float depth_at(int col, int row) const { return depth[static_cast<std::size_t>(row) * width + col]; }
  std::int32_t surface_at(int col, int row) const {
    return surface[static_cast<std::size_t>(row) * width + col];
  }
};

Render render(const Scene& scene, const Camera& camera, const Frame& frame,
              const RenderOptions& options = {});

// The ray through pixel coordinates (u, v) of a camera at `pose`: origin = pose.centre,
// direction R^T ((u - cx) / fx, (v - cy) / fy, 1), so the ray parameter is the camera depth.
Eigen::Vector3d pixel_ray(const Camera& camera, const Pose& pose, double u, double v);

// Occluder geometry at a time: every part's world-space primitive. Exposed for visibility.
struct PlacedOccluderPart {
  OccluderPart::Shape shape;
  double x, y;  // axis (cylinder) or centre (box)
  double radius, hx, hy, z0, z1;
  Colour colour;
  std::int32_t id;  // kOccluderIdBase + occluder index
};
std::vector<PlacedOccluderPart> place_occluders(const Scene& scene, double time);
// Smallest t in (t_min, t_max) at which o + t d enters one of the parts; infinity if none.
// A ray starting inside a part does not see that part. `id` receives the part's id.
double intersect_occluders(const std::vector<PlacedOccluderPart>& parts, const Eigen::Vector3d& o,
                           const Eigen::Vector3d& d, double t_min, double t_max,
                           std::int32_t* id = nullptr);

}  // namespace geomloss::synthetic
