#include "geomloss/datasets/visibility.h"

#include "geomloss/util/hashing.h"
#include "geomloss/util/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace geomloss::datasets {

using sfm::Image;
using sfm::PinholeIntrinsics;
using sfm::Scene;
using sfm::camera_t;
using sfm::image_t;
using sfm::point3D_t;
using sfm::pinhole_intrinsics;
std::uint64_t visibility_rank(std::uint64_t seed, std::uint64_t image_id, std::uint64_t point_id) {
  using util::splitmix64;
  return splitmix64(splitmix64(splitmix64(seed) ^ image_id) ^ point_id);
}

std::vector<ImageVisibility> compute_visibility(const Scene& scene,
                                                const std::vector<image_t>& images,
                                                const VisibilityOptions& options) {
  std::vector<const Image*> todo;
  if (images.empty()) {
    for (const auto& kv : scene.images) todo.push_back(&kv.second);
  } else {
    for (image_t id : images) {
      const auto it = scene.images.find(id);
      if (it == scene.images.end()) {
        throw std::invalid_argument("compute_visibility: no image " + std::to_string(id));
      }
      todo.push_back(&it->second);
    }
  }
  // Intrinsics per camera, once (and their errors before any thread starts).
  std::map<camera_t, std::pair<PinholeIntrinsics, bool>> intrinsics;
  for (const Image* image : todo) {
    if (intrinsics.count(image->camera_id) != 0) continue;
    const auto cam = scene.cameras.find(image->camera_id);
    if (cam == scene.cameras.end()) {
      throw std::invalid_argument("compute_visibility: image " + std::to_string(image->id) +
                                  " names camera " + std::to_string(image->camera_id) +
                                  ", which is not in the scene");
    }
    bool distorted = false;
    const PinholeIntrinsics k = pinhole_intrinsics(cam->second, &distorted);
    intrinsics[image->camera_id] = {k, distorted};
  }

  std::vector<ImageVisibility> out(todo.size());
  util::parallel_for(todo.size(), static_cast<int>(options.num_threads), [&](std::size_t i) {
    const Image& image = *todo[i];
    ImageVisibility& v = out[i];
    v.image_id = image.id;
    v.name = image.name;
    v.intrinsics = intrinsics.at(image.camera_id).first;
    v.distortion_ignored = intrinsics.at(image.camera_id).second;
    // (point id, observation index), first observation of each point.
    std::vector<std::pair<point3D_t, std::size_t>> seen;
    seen.reserve(image.points2D.size());
    for (std::size_t j = 0; j < image.points2D.size(); ++j) {
      if (image.points2D[j].has_point3D()) seen.emplace_back(image.points2D[j].point3D_id, j);
    }
    std::stable_sort(seen.begin(), seen.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    seen.erase(std::unique(seen.begin(), seen.end(),
                           [](const auto& a, const auto& b) { return a.first == b.first; }),
               seen.end());
    v.num_visible = seen.size();
    const std::size_t cap = options.max_points_per_image;
    if (cap != 0 && seen.size() > cap) {
      std::vector<std::pair<std::uint64_t, std::size_t>> ranked(seen.size());
      for (std::size_t k = 0; k < seen.size(); ++k) {
        ranked[k] = {visibility_rank(options.seed, image.id, seen[k].first), k};
      }
      // Ties in the hash fall back to the position, i.e. the point id (seen is sorted).
      std::nth_element(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(cap), ranked.end());
      std::vector<std::size_t> keep(cap);
      for (std::size_t k = 0; k < cap; ++k) keep[k] = ranked[k].second;
      std::sort(keep.begin(), keep.end());
      std::vector<std::pair<point3D_t, std::size_t>> kept;
      kept.reserve(cap);
      for (std::size_t k : keep) kept.push_back(seen[k]);
      seen.swap(kept);
    }
    v.ids.reserve(seen.size());
    v.xyz.reserve(seen.size());
    v.xy.reserve(seen.size());
    for (const auto& [pid, j] : seen) {
      const auto pt = scene.points3D.find(pid);
      if (pt == scene.points3D.end()) {
        throw std::invalid_argument("compute_visibility: image " + std::to_string(image.id) +
                                    " observes point " + std::to_string(pid) +
                                    ", which is not in the scene");
      }
      v.ids.push_back(pid);
      v.xyz.push_back(pt->second.xyz - options.frame_offset);
      v.xy.push_back(image.points2D[j].xy);
    }
  });
  return out;
}

}  // namespace geomloss::datasets
