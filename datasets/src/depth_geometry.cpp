#include "depth_geometry.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "geomloss/datasets/visibility.h"
#include "geomloss/sfm/camera_models.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::datasets::detail {
namespace {

using sfm::Image;
using sfm::Point2D;
using sfm::Point3D;
using sfm::image_t;
using sfm::point2D_t;
using sfm::point3D_t;

struct VoxelKey {
  std::int64_t x, y, z;
  friend bool operator==(const VoxelKey& a, const VoxelKey& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
  friend bool operator<(const VoxelKey& a, const VoxelKey& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9e3779b97f4a7c15ULL;
    h ^= static_cast<std::uint64_t>(k.y) * 0xc2b2ae3d27d4eb4fULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667b19e3779f9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

struct VoxelAccum {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::uint64_t count = 0;
  std::uint64_t rgb_sum[3] = {0, 0, 0};
  std::uint64_t rgb_count = 0;
};

struct Sample {
  Eigen::Vector3d g;
  std::uint8_t rgb[3];
  bool has_rgb;
};

using VoxelMap = std::unordered_map<VoxelKey, VoxelAccum, VoxelKeyHash>;

bool has_depth(double d) { return d > 0 && std::isfinite(d); }

// Every pixel_stride-th valid pixel of a map in world coordinates, with the colour of its colour
// image when it has one.
std::vector<Sample> back_project(const DepthMap& map, std::size_t pixel_stride) {
  const cv::Mat depth = map.read();
  const cv::Mat colour = map.read_colour ? map.read_colour() : cv::Mat();
  const Eigen::Matrix3d r_wc = map.rotation.transpose();
  const Eigen::Vector3d c = -(map.rotation.transpose() * map.t);  // as Image::centre(), to the last bit
  std::vector<Sample> s;
  for (int v = 0; v < depth.rows; v += static_cast<int>(pixel_stride)) {
    const double* row = depth.ptr<double>(v);
    for (int u = 0; u < depth.cols; u += static_cast<int>(pixel_stride)) {
      if (!has_depth(row[u])) continue;
      const double z = row[u];
      const Eigen::Vector3d p((u + 0.5 - map.cx) / map.fx * z, (v + 0.5 - map.cy) / map.fy * z, z);
      Sample smp;
      smp.g = r_wc * p + c;
      smp.has_rgb = false;
      if (!colour.empty()) {
        const int cu = static_cast<int>(static_cast<long>(u) * colour.cols / depth.cols);
        const int cv_ = static_cast<int>(static_cast<long>(v) * colour.rows / depth.rows);
        const cv::Vec3b bgr = colour.at<cv::Vec3b>(cv_, cu);
        smp.rgb[0] = bgr[2];
        smp.rgb[1] = bgr[1];
        smp.rgb[2] = bgr[0];
        smp.has_rgb = true;
      }
      s.push_back(smp);
    }
  }
  return s;
}

// A cell index that an int64 holds: a sample farther than 2^62 cells (a corrupt depth of 1e30 m)
// has none and is left out.
bool cell_of(double coordinate, double voxel_size, std::int64_t* cell) {
  const double c = std::floor(coordinate / voxel_size);
  if (!(std::abs(c) < 4.6e18)) return false;
  *cell = static_cast<std::int64_t>(c);
  return true;
}

void add_to_voxels(const std::vector<Sample>& samples, double voxel_size, VoxelMap* voxels) {
  for (const Sample& smp : samples) {
    VoxelKey key{};
    if (!cell_of(smp.g.x(), voxel_size, &key.x) || !cell_of(smp.g.y(), voxel_size, &key.y) ||
        !cell_of(smp.g.z(), voxel_size, &key.z)) {
      continue;
    }
    VoxelAccum& a = (*voxels)[key];
    a.sum += smp.g;
    ++a.count;
    if (smp.has_rgb) {
      for (int ch = 0; ch < 3; ++ch) a.rgb_sum[ch] += smp.rgb[ch];
      ++a.rgb_count;
    }
  }
}

// The geometry maps back-projected and pooled in voxels: read in parallel in chunks, merged in
// map order, so the sums do not depend on the thread count.
VoxelMap pool_in_voxels(const std::vector<DepthMap>& maps, const std::vector<std::size_t>& geometry,
                        const DepthGeometryOptions& options) {
  VoxelMap voxels;
  const std::size_t chunk = 32;
  for (std::size_t begin = 0; begin < geometry.size(); begin += chunk) {
    const std::size_t end = std::min(geometry.size(), begin + chunk);
    std::vector<std::vector<Sample>> samples(end - begin);
    util::parallel_for(end - begin, static_cast<int>(options.num_threads), [&](std::size_t k) {
      samples[k] = back_project(maps[geometry[begin + k]], options.pixel_stride);
    });
    for (const auto& map_samples : samples) add_to_voxels(map_samples, options.voxel_size, &voxels);
  }
  return voxels;
}

// A point at the sample mean of every voxel with at least min_samples samples, coloured with
// their mean colour, ids 1, 2, ... in voxel order; *sparse_cells counts the voxels left out.
std::vector<Point3D> voxel_points(const VoxelMap& voxels, std::size_t min_samples, std::uint64_t* sparse_cells) {
  std::vector<std::pair<VoxelKey, const VoxelAccum*>> cells;
  cells.reserve(voxels.size());
  for (const auto& [key, acc] : voxels) {
    if (acc.count < min_samples) {
      ++*sparse_cells;
      continue;
    }
    cells.emplace_back(key, &acc);
  }
  std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Point3D> points(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const VoxelAccum& a = *cells[i].second;
    Point3D& p = points[i];
    p.id = static_cast<point3D_t>(i + 1);
    p.xyz = a.sum / static_cast<double>(a.count);
    if (a.rgb_count != 0) {
      for (int ch = 0; ch < 3; ++ch) {
        p.rgb[static_cast<std::size_t>(ch)] = static_cast<std::uint8_t>((a.rgb_sum[ch] + a.rgb_count / 2) / a.rgb_count);
      }
    }
  }
  return points;
}

struct Observation {
  std::size_t point;  // index into the points
  Eigen::Vector2d xy;
};

// Whether a point agrees with a depth map: in front of its sensor, inside it, and at the depth the
// map has at that pixel within the tolerance.
bool agrees_with_depth(const DepthMap& map, const cv::Mat& depth, const Eigen::Vector3d& xyz, double tolerance) {
  const Eigen::Vector3d p = map.rotation * xyz + map.t;
  if (!(p.z() > 0)) return false;
  const double u = map.fx * p.x() / p.z() + map.cx;
  const double v = map.fy * p.y() / p.z() + map.cy;
  if (!(u >= 0 && v >= 0 && u < map.width && v < map.height)) return false;
  const int iu = std::min(static_cast<int>(u), depth.cols - 1);
  const int iv = std::min(static_cast<int>(v), depth.rows - 1);
  const double d = depth.at<double>(iv, iu);
  return has_depth(d) && std::abs(p.z() - d) <= tolerance;
}

// The points that project inside an image, in front of it, and agree with its depth map.
std::vector<Observation> depth_checked_observations(const Image& image, const sfm::PinholeIntrinsics& k,
                                                    const DepthMap& map, const std::vector<Eigen::Vector3d>& xyz,
                                                    double tolerance) {
  const cv::Mat depth = map.read();
  const Eigen::Matrix3d r = image.rotation();
  const Eigen::Vector3d t = image.t;
  const double w = static_cast<double>(k.width), h = static_cast<double>(k.height);
  std::vector<Observation> obs;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d p = r * xyz[i] + t;
    if (!(p.z() > 0)) continue;
    const double u = k.fx * p.x() / p.z() + k.cx;
    const double v = k.fy * p.y() / p.z() + k.cy;
    if (!(u >= 0 && v >= 0 && u < w && v < h)) continue;
    if (!agrees_with_depth(map, depth, xyz[i], tolerance)) continue;
    obs.push_back({i, Eigen::Vector2d(u, v)});
  }
  return obs;
}

// At most `cap` of an image's observations (0: all): those of the points of lowest
// visibility_rank, in their order.
void cap_observations(std::size_t cap, std::uint64_t seed, image_t image_id, const std::vector<Point3D>& points,
                      std::vector<Observation>* obs) {
  if (cap == 0 || obs->size() <= cap) return;
  std::vector<std::pair<std::uint64_t, std::size_t>> ranked(obs->size());
  for (std::size_t k = 0; k < obs->size(); ++k) {
    ranked[k] = {visibility_rank(seed, image_id, points[(*obs)[k].point].id), k};
  }
  std::nth_element(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(cap), ranked.end());
  std::vector<std::size_t> keep(cap);
  for (std::size_t k = 0; k < cap; ++k) keep[k] = ranked[k].second;
  std::sort(keep.begin(), keep.end());
  std::vector<Observation> kept;
  kept.reserve(cap);
  for (std::size_t k : keep) kept.push_back((*obs)[k]);
  obs->swap(kept);
}

}  // namespace

DepthGeometryCounts add_depth_geometry(const std::vector<DepthMap>& maps, const std::vector<std::size_t>& geometry,
                                       const std::vector<DepthObserver>& observers,
                                       const DepthGeometryOptions& options, sfm::Scene* scene) {
  DepthGeometryCounts counts;
  std::vector<Point3D> points =
      voxel_points(pool_in_voxels(maps, geometry, options), options.min_voxel_samples, &counts.sparse_cells);
  std::vector<Eigen::Vector3d> xyz(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) xyz[i] = points[i].xyz;

  std::vector<std::vector<Observation>> kept(observers.size());
  std::vector<std::size_t> visible(observers.size(), 0);
  util::parallel_for(observers.size(), static_cast<int>(options.num_threads), [&](std::size_t oi) {
    const DepthObserver& o = observers[oi];
    if (!o.depth_map || xyz.empty()) return;
    const Image& image = scene->images.at(o.image_id);
    const sfm::PinholeIntrinsics k = sfm::pinhole_intrinsics(scene->cameras.at(image.camera_id));
    kept[oi] = depth_checked_observations(image, k, maps.at(*o.depth_map), xyz, options.depth_tolerance);
    visible[oi] = kept[oi].size();
    cap_observations(options.max_observations_per_image, options.seed, image.id, points, &kept[oi]);
  });

  for (std::size_t oi = 0; oi < observers.size(); ++oi) {
    if (visible[oi] > kept[oi].size()) ++counts.capped_images;
    Image& image = scene->images.at(observers[oi].image_id);
    for (const Observation& o : kept[oi]) {
      Point3D& point = points[o.point];
      Point2D p2;
      p2.xy = o.xy;
      p2.point3D_id = point.id;
      point.track.push_back({image.id, static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p2);
    }
  }
  for (Point3D& p : points) {
    if (p.track.empty()) {
      ++counts.unobserved;
      continue;
    }
    const point3D_t id = p.id;
    scene->points3D[id] = std::move(p);
  }
  return counts;
}

}  // namespace geomloss::datasets::detail
