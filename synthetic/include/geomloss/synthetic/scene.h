// The static scene of a synthetic world: axis-aligned textured rectangles (boxes are six, or
// fewer, rectangles), a bounding-volume hierarchy over them for ray casting, the environment
// (sun, ambient light, sky) and the moving occluders, which are drawn in the images but are
// not part of the map.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geomloss/synthetic/canvas.h"

namespace geomloss::synthetic {

// Surface ids in the id buffer: kNoSurface where a ray hits nothing (sky), [0, num_rects) for
// the static rectangles, kOccluderIdBase + k for occluder k.
constexpr std::int32_t kNoSurface = -1;
constexpr std::int32_t kOccluderIdBase = 1 << 24;

// An axis-aligned rectangle: the points p with p[axis] == offset and
// (p[u_axis], p[v_axis]) in [u0, u1] x [v0, v1], where (u_axis, v_axis) are the other two
// axes in increasing order. `facing` (+1 / -1) gives its outward normal facing * e_axis; both
// sides are rendered (with the side's own normal for shading), the outward one is the side
// its scene points are meant to be seen from.
// The texture maps onto it as: texture column s grows along u (or against it if s_flip),
// texture row t grows along v (or against it if t_flip), the texture covering the whole
// rectangle. For a wall (v = z) t_flip puts row 0 at the top.
struct Rect {
  int axis = 2;
  double offset = 0;
  int u_axis = 0, v_axis = 1;
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;
  int facing = 1;
  bool s_flip = false, t_flip = false;

  Eigen::Vector3d normal() const;  // outward unit normal
  double area() const { return (u1 - u0) * (v1 - v0); }
  // The world point at surface coordinates (a, b) in metres from the rectangle's texture
  // origin: a along the texture's columns, b along its rows (canvas coordinates).
  Eigen::Vector3d point_at(double a, double b) const;
  double width_m() const { return u1 - u0; }
  double height_m() const { return v1 - v0; }
};

// A rectangle on a box face with the texture reading upright from outside: for vertical faces
// columns run to the viewer's right and row 0 is at the top; for horizontal faces columns run
// along +x and rows along -y (for the top face: as a map with north up), the bottom face mirrored.
// face: 0 = -x, 1 = +x, 2 = -y, 3 = +y, 4 = -z (bottom), 5 = +z (top).
Rect box_face(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int face);
// An upright rectangle in the plane p[axis] == offset (axis 0 or 1), facing `facing`,
// spanning [a0, a1] on the other horizontal axis and [z0, z1] in height, reading upright
// from the side it faces.
Rect wall_rect(int axis, double offset, int facing, double a0, double a1, double z0, double z1);
// A horizontal rectangle at height z facing up (+1) or down (-1) over [x0, x1] x [y0, y1].
Rect floor_rect(double z, int facing, double x0, double x1, double y0, double y1);

// A texture with its mip pyramid (level 0 full size, each level half the last, 2 x 2 box
// filter), 8-bit RGB.
struct Texture {
  struct Level {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
  };
  std::vector<Level> levels;
  double scale_s = 1, scale_t = 1;  // level-0 texels per metre along columns and rows

  // Trilinear lookup: bilinear on the two levels around `lod` (0 = full resolution), blended.
  // (s, t) are level-0 texel coordinates (texel centres at i + 0.5); edges clamp.
  void sample(float s, float t, float lod, float out[3]) const;
  void sample_level(int level, float s, float t, float out[3]) const;  // bilinear on one level
};

// Paints one surface's texture. The canvas is the rectangle seen from its outward side.
using Painter = std::function<void(Canvas&)>;

struct Surface {
  Rect rect;
  int texture = 0;           // index into Scene::textures()
  float point_weight = 1.0;  // relative share of scene points per square metre (0: none)
  std::string material;      // a short name, for debugging and statistics
};

// One primitive of an occluder, relative to the occluder's ground position (x, y):
// a vertical cylinder of radius `radius` or a box of half-extents (hx, hy), from z0 to z1.
struct OccluderPart {
  enum class Shape { kCylinder, kBox } shape = Shape::kCylinder;
  double dx = 0, dy = 0;  // offset of the axis / centre from the occluder's position
  double radius = 0.25, hx = 0.25, hy = 0.25;
  double z0 = 0, z1 = 1.75;
  Colour colour{0.5f, 0.5f, 0.5f};
};

// A moving occluder (a pedestrian, a cart): it walks from `a` to `b` and back at `speed`
// metres per second, starting at `a` when time == -phase_s. Not part of the map: scene points
// never lie on it, and it hides the points behind it.
struct Occluder {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  double speed = 1.3;
  double phase_s = 0;
  std::vector<OccluderPart> parts;

  Eigen::Vector2d position(double time) const;
};

// Lighting and background of a world, fixed for the scene (sequence-wise changes are the
// lighting nuisance, see types.h).
struct Environment {
  Eigen::Vector3d sun_direction{0.4, -0.3, 0.85};  // towards the sun (normalised on build)
  float ambient = 0.55f;   // light on every face
  float diffuse = 0.45f;   // times max(0, n . sun)
  float sky_light = 0.1f;  // extra times max(0, n_z): up-facing faces see more sky
  bool sky = true;         // rays that hit nothing see a sky with clouds; else `background`
  Colour sky_zenith{0.32f, 0.50f, 0.82f};
  Colour sky_horizon{0.75f, 0.83f, 0.92f};
  Colour background{0.0f, 0.0f, 0.0f};
  float fog_distance = 0;  // metres; 0 = no aerial haze
};

// The closest hit of a ray o + t d, t in (t_min, t_max). With d = R^T (x_n, y_n, 1) (the
// unnormalised ray through a pixel) t is the camera depth z of the hit.
struct RayHit {
  double t = std::numeric_limits<double>::infinity();
  std::int32_t surface = kNoSurface;  // static rectangle index, or kNoSurface
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool hit() const { return surface != kNoSurface; }
};

class Scene {
 public:
  Scene() = default;

  const std::vector<Surface>& surfaces() const { return surfaces_; }
  const std::vector<Texture>& textures() const { return textures_; }
  const std::vector<Occluder>& occluders() const { return occluders_; }
  const Environment& environment() const { return environment_; }
  // Axis-aligned bounds of the static geometry.
  const Eigen::Vector3d& bounds_min() const { return bounds_min_; }
  const Eigen::Vector3d& bounds_max() const { return bounds_max_; }

  // Closest static rectangle hit by o + t d, t in (t_min, t_max), by the BVH.
  RayHit intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min = 0,
                   double t_max = std::numeric_limits<double>::infinity()) const;
  // The same by testing every rectangle (slow; a reference for tests).
  RayHit intersect_brute_force(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min = 0,
                               double t_max = std::numeric_limits<double>::infinity()) const;

  // Internal BVH node (public so the renderer's inner loop can walk it).
  struct Node {
    float lo[3], hi[3];
    std::int32_t first;  // leaf: first index into leaf_rects; inner: index of the left child
    std::int32_t count;  // leaf: number of rectangles (> 0); inner: 0 (right child = left + 1)
  };
  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<std::int32_t>& leaf_rects() const { return leaf_rects_; }
  // The rectangles in single precision, in surface order, for the renderer's inner loop.
  struct PackedRect {
    std::int32_t axis, u_axis, v_axis;
    float offset, u0, u1, v0, v1;
  };
  const std::vector<PackedRect>& packed_rects() const { return packed_; }

 private:
  friend class SceneBuilder;
  std::vector<Surface> surfaces_;
  std::vector<Texture> textures_;
  std::vector<Occluder> occluders_;
  Environment environment_;
  std::vector<Node> nodes_;
  std::vector<std::int32_t> leaf_rects_;
  std::vector<PackedRect> packed_;
  Eigen::Vector3d bounds_min_ = Eigen::Vector3d::Zero(), bounds_max_ = Eigen::Vector3d::Zero();
};

// Collects surfaces, then paints every texture (in parallel, each seeded by
// hash_seed({seed, surface index}), so the result does not depend on the thread count) and
// builds the BVH.
class SceneBuilder {
 public:
  explicit SceneBuilder(std::uint64_t seed) : seed_(seed) {}

  // Adds a rectangle painted by `painter` at `texels_per_metre`; returns its surface id.
  int add(const Rect& rect, Painter painter, double texels_per_metre, float point_weight = 1.0f,
          std::string material = {});
  // Adds the faces of box [lo, hi] selected by `face_mask` (bit f = face f of box_face());
  // painter_for_face(f) paints face f. Returns the id of the first face added.
  int add_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              const std::function<Painter(int face)>& painter_for_face, double texels_per_metre,
              float point_weight = 1.0f, std::string material = {}, unsigned face_mask = 0x2f);
  void add_occluder(Occluder occluder) { occluders_.push_back(std::move(occluder)); }
  Environment& environment() { return environment_; }
  std::size_t size() const { return jobs_.size(); }

  // Paints and indexes everything. threads <= 0: std::thread::hardware_concurrency().
  Scene build(int threads = 0);

 private:
  struct Job {
    Surface surface;
    Painter painter;
    double texels_per_metre;
  };
  std::uint64_t seed_;
  std::vector<Job> jobs_;
  std::vector<Occluder> occluders_;
  Environment environment_;
};

// Converts a painted canvas to an 8-bit texture with its mip pyramid.
Texture make_texture(const Canvas& canvas);

}  // namespace geomloss::synthetic
