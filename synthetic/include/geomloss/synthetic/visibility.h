// Scene points on the textured surfaces and, per image, the points that are truly visible.
//
// Points are placed where the textures have corners: Harris responses on a coarse mip level
// (about `feature_size_m` per texel), local maxima, the strongest per surface, each surface
// getting a share proportional to area * point_weight.
//
// A point is visible in a frame when all of these hold (checked in this order):
//  1. it is in front of the camera (camera z > min_depth);
//  2. it projects inside the image, 0 <= u < width, 0 <= v < height;
//  3. the segment from the camera centre to it hits no other static rectangle (exact ray
//     cast against the scene; the point's own rectangle is planar and cannot hide it);
//  4. if the render drew the occluders, no occluder (at frame.time) crosses that segment;
//  5. its pixel (floor(u), floor(v)) shows a static surface at its depth: the render's depth
//     buffer there satisfies |z - depth| <= depth_tolerance_abs + depth_tolerance_rel * z and
//     its id buffer is not an occluder. This rejects points at depth edges and at grazing
//     angles (e.g. the ground far away), whose pixel shows something else.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/scene.h"
#include "geomloss/synthetic/types.h"

namespace geomloss::synthetic {

struct ScenePoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, metres, on the surface
  std::int32_t surface = kNoSurface;
  std::array<std::uint8_t, 3> colour{0, 0, 0};  // texture colour at the point
  float score = 0;                              // Harris response it was chosen by
};

struct PointSamplingOptions {
  int count = 20000;              // total number of points wanted (fewer if corners run out)
  double feature_size_m = 0.05;   // texel size of the mip level the corners are found on
  int suppression_radius = 2;     // non-maximum suppression radius, texels of that level
  // Smallest Harris response det - 0.04 tr^2 of the 5 x 5 structure tensor of luminance in
  // [0, 1] (Sobel / 8): a sharp corner of contrast c reaches about 5e-3 c^4.
  double min_response = 5e-8;
  double edge_margin_m = 0.02;    // points keep this far from their rectangle's edges
  int threads = 0;
};

// Deterministic for a given scene and options (independent of the thread count). Points are
// ordered by surface, then by texture row and column.
std::vector<ScenePoint> sample_scene_points(const Scene& scene, const PointSamplingOptions& options = {});

struct VisibilityOptions {
  double min_depth = 0.05;
  double depth_tolerance_rel = 0.01;
  double depth_tolerance_abs = 0.005;
};

enum class PointStatus : std::uint8_t {
  kVisible = 0,
  kBehindCamera,
  kOutsideImage,
  kOccluded,          // another static surface is in the way
  kHiddenByOccluder,  // a moving occluder is in the way
  kDepthMismatch,     // unoccluded, but its pixel shows something else (edge, grazing angle)
};

struct Observation {
  std::uint32_t point = 0;  // index into the point list
  double u = 0, v = 0;      // exact projection, pixels (pixel centres at i + 0.5)
  double depth = 0;         // camera z, metres
};

// The status of every point (size points.size()). `render` must be the render of `frame`
// with `camera` (its depth buffer is test 5).
std::vector<PointStatus> classify_points(const Scene& scene, const std::vector<ScenePoint>& points,
                                         const Camera& camera, const Frame& frame,
                                         const Render& render, const VisibilityOptions& options = {});

// The visible points with their exact projections, ordered by point index.
std::vector<Observation> visible_points(const Scene& scene, const std::vector<ScenePoint>& points,
                                        const Camera& camera, const Frame& frame,
                                        const Render& render, const VisibilityOptions& options = {});

}  // namespace geomloss::synthetic
