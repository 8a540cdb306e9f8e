#include "geomloss/sfm/visibility.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

namespace geomloss::sfm {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t visibility_rank(std::uint64_t seed, std::uint64_t image_id, std::uint64_t point_id) {
  return splitmix64(splitmix64(splitmix64(seed) ^ image_id) ^ point_id);
}

void parallel_for_index(std::size_t n, unsigned num_threads,
                        const std::function<void(std::size_t)>& fn) {
  unsigned threads = num_threads != 0 ? num_threads : std::thread::hardware_concurrency();
  if (threads == 0) threads = 1;
  if (threads > n) threads = static_cast<unsigned>(n);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (;;) {
      if (failed.load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

PinholeIntrinsics pinhole_intrinsics(const Camera& camera, bool* distortion_ignored) {
  const CameraModel& model = camera.model_info();
  if (static_cast<int>(camera.params.size()) != model.num_params) {
    throw std::invalid_argument("camera " + std::to_string(camera.id) + " (" + model.name + ") has " +
                                std::to_string(camera.params.size()) + " parameters, expected " +
                                std::to_string(model.num_params));
  }
  const std::vector<double>& p = camera.params;
  PinholeIntrinsics k;
  k.width = camera.width;
  k.height = camera.height;
  std::size_t first_distortion = p.size();
  switch (camera.model) {
    case CameraModelId::kSimplePinhole:
    case CameraModelId::kSimpleRadial:
    case CameraModelId::kRadial:
      k.fx = k.fy = p[0];
      k.cx = p[1];
      k.cy = p[2];
      first_distortion = 3;
      break;
    case CameraModelId::kPinhole:
    case CameraModelId::kOpenCV:
      k.fx = p[0];
      k.fy = p[1];
      k.cx = p[2];
      k.cy = p[3];
      first_distortion = 4;
      break;
    default:
      throw std::invalid_argument("camera " + std::to_string(camera.id) + ": model " + model.name +
                                  " has no pinhole part for visibility (supported: SIMPLE_PINHOLE, "
                                  "PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)");
  }
  if (distortion_ignored != nullptr) {
    *distortion_ignored = false;
    for (std::size_t i = first_distortion; i < p.size(); ++i) {
      if (p[i] != 0) *distortion_ignored = true;
    }
  }
  return k;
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
  parallel_for_index(todo.size(), options.num_threads, [&](std::size_t i) {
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

}  // namespace geomloss::sfm
