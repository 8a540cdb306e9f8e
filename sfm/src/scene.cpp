#include "geomloss/sfm/scene.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "geomloss/quaternion.h"
#include "id_table.h"

namespace geomloss::sfm {

std::optional<Eigen::Vector2d> Camera::camera_to_pixel(const Eigen::Vector3d& p_cam) const {
  if (!(p_cam.z() > 0)) return std::nullopt;
  return project_normalized(model, params, Eigen::Vector2d(p_cam.x() / p_cam.z(),
                                                           p_cam.y() / p_cam.z()));
}

Eigen::Matrix3d Image::rotation() const {
  double R[9];
  quaternion_to_rotation_matrix(q.data(), R);  // throws on a zero quaternion
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M(r, c) = R[3 * r + c];
  }
  return M;
}

Eigen::Vector3d Image::centre() const { return -(rotation().transpose() * t); }

void Image::set_centre(const Eigen::Vector3d& c) { t = -(rotation() * c); }

Eigen::Vector3d Image::world_to_camera(const Eigen::Vector3d& g) const {
  return rotation() * g + t;
}

std::size_t Image::num_points3D() const {
  std::size_t n = 0;
  for (const Point2D& p : points2D) n += p.has_point3D() ? 1 : 0;
  return n;
}

const RecordSource* FileSource::find(std::uint64_t id) const {
  for (const RecordSource& r : records) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

std::size_t Scene::num_observations() const {
  std::size_t n = 0;
  for (const auto& [id, image] : images) n += image.num_points3D();
  return n;
}

std::optional<Eigen::Vector2d> project(const Camera& camera, const Image& image,
                                       const Eigen::Vector3d& g) {
  if (camera.id != image.camera_id) {
    throw std::invalid_argument("project: image " + std::to_string(image.id) + " uses camera " +
                                std::to_string(image.camera_id) + ", not camera " +
                                std::to_string(camera.id));
  }
  return camera.camera_to_pixel(image.world_to_camera(g));
}

namespace {

// Throws a FormatError at record `id` of `file` (its sub-element `element` when given).
[[noreturn]] void fail_at(const FileSource& file, std::uint64_t id, std::optional<std::uint64_t> element,
                          const std::string& what) {
  const std::string path = file.path.empty() ? std::string("<scene in memory>") : file.path;
  if (const RecordSource* r = file.find(id)) {
    std::uint64_t pos = r->position;
    if (element) pos = r->elements_position + (file.binary ? *element * file.element_stride : 0);
    throw FormatError(path, file.where(), pos, what);
  }
  throw FormatError(path, what);
}

std::string file_name_or(const FileSource& file, const char* fallback) {
  return file.path.empty() ? std::string(fallback) : file.path;
}

// The images by id (detail::IdTable), with one "listed by a track" flag per observation.
class ImageIndex {
 public:
  explicit ImageIndex(const std::map<image_t, Image>& images) : table_(ids_of(images)) {
    images_.reserve(images.size());
    first_seen_.reserve(images.size());
    std::size_t total = 0;
    for (const auto& [id, image] : images) {
      images_.push_back(&image);
      first_seen_.push_back(total);
      total += image.points2D.size();
    }
    seen_.assign(total, false);
  }

  static constexpr std::size_t kNone = detail::IdTable::kNone;

  // The position of image `id` in id order, or kNone.
  std::size_t find(image_t id) const { return table_.find(id); }
  const Image& image(std::size_t pos) const { return *images_[pos]; }
  // The flag of observation `idx` of the image at `pos`.
  std::vector<bool>::reference seen(std::size_t pos, std::size_t idx) {
    return seen_[first_seen_[pos] + idx];
  }

 private:
  static std::vector<image_t> ids_of(const std::map<image_t, Image>& images) {
    std::vector<image_t> ids;
    ids.reserve(images.size());
    for (const auto& kv : images) ids.push_back(kv.first);
    return ids;
  }

  detail::IdTable table_;
  std::vector<const Image*> images_;
  std::vector<std::size_t> first_seen_;
  std::vector<bool> seen_;
};

}  // namespace

void check_consistency(const Scene& scene) {
  const SceneSource& src = scene.source;
  const std::string cameras_name = file_name_or(src.cameras, "the cameras");
  const std::string points_name = file_name_or(src.points3D, "the points3D");

  for (const auto& [id, image] : scene.images) {
    if (scene.cameras.count(image.camera_id) == 0) {
      fail_at(src.images, id, std::nullopt,
              "image " + std::to_string(id) + " '" + image.name + "' uses camera " +
                  std::to_string(image.camera_id) + ", which is not in " + cameras_name);
    }
  }

  ImageIndex index(scene.images);
  for (const auto& [pid, point] : scene.points3D) {
    for (std::size_t k = 0; k < point.track.size(); ++k) {
      const TrackElement& el = point.track[k];
      // The message prefix, built only on failure (building it for every element was most
      // of the time this check took on large models).
      const auto here = [&el, k, id = pid] {  // (C++17 lambdas cannot capture a binding)
        return "point3D " + std::to_string(id) + ", track element " + std::to_string(k) +
               " (image " + std::to_string(el.image_id) + ", point2D " +
               std::to_string(el.point2D_idx) + "): ";
      };
      const std::size_t pos = index.find(el.image_id);
      if (pos == ImageIndex::kNone) {
        fail_at(src.points3D, pid, k, here() + "image " + std::to_string(el.image_id) +
                                          " is not in " + file_name_or(src.images, "the images"));
      }
      const Image& image = index.image(pos);
      if (el.point2D_idx >= image.points2D.size()) {
        fail_at(src.points3D, pid, k,
                here() + "image " + std::to_string(el.image_id) + " has only " +
                    std::to_string(image.points2D.size()) + " observations");
      }
      const point3D_t back = image.points2D[el.point2D_idx].point3D_id;
      if (back != pid) {
        fail_at(src.points3D, pid, k,
                here() + "that observation refers to " +
                    (back == kInvalidPoint3DId ? std::string("no point3D (-1)")
                                               : "point3D " + std::to_string(back)) +
                    ", not to this point");
      }
      auto seen = index.seen(pos, el.point2D_idx);
      if (seen) fail_at(src.points3D, pid, k, here() + "the track lists this observation twice");
      seen = true;
    }
  }

  std::size_t pos = 0;
  for (const auto& [id, image] : scene.images) {
    for (std::size_t i = 0; i < image.points2D.size(); ++i) {
      const point3D_t pid = image.points2D[i].point3D_id;
      if (pid == kInvalidPoint3DId || index.seen(pos, i)) continue;
      const std::string here = "image " + std::to_string(id) + " '" + image.name +
                               "', point2D " + std::to_string(i) + " refers to point3D " +
                               std::to_string(pid);
      if (scene.points3D.count(pid) == 0) {
        fail_at(src.images, id, i, here + ", which is not in " + points_name);
      }
      fail_at(src.images, id, i, here + ", whose track does not list this observation");
    }
    ++pos;
  }
}

}  // namespace geomloss::sfm
