// Folder-level reading and writing, write-side validation and the COLMAP order emulation.
#include <algorithm>
#include <fstream>
#include <limits>
#include <unordered_map>

#include "colmap_internal.h"

namespace geomloss::sfm {

namespace detail {

void check_writable(const Camera& camera) {
  const CameraModel* model = find_camera_model(static_cast<int>(camera.model));
  if (model == nullptr) {
    throw std::invalid_argument("cannot write camera " + std::to_string(camera.id) +
                                ": unknown camera model id " +
                                std::to_string(static_cast<int>(camera.model)));
  }
  if (camera.params.size() != static_cast<std::size_t>(model->num_params)) {
    throw std::invalid_argument("cannot write camera " + std::to_string(camera.id) + ": model " +
                                model->name + " takes " + std::to_string(model->num_params) +
                                " parameters (" + model->params_info + "), it has " +
                                std::to_string(camera.params.size()));
  }
  for (double p : camera.params) require_finite(p, "a parameter of camera " + std::to_string(camera.id));
}

void check_writable(const Image& image) {
  const std::string what = "image " + std::to_string(image.id);
  for (double v : image.q) require_finite(v, "the quaternion of " + what);
  for (int i = 0; i < 3; ++i) require_finite(image.t[i], "the translation of " + what);
  for (const Point2D& p : image.points2D) {
    require_finite(p.xy.x(), "an observation of " + what);
    require_finite(p.xy.y(), "an observation of " + what);
  }
}

void check_writable(const Point3D& point) {
  const std::string what = "point3D " + std::to_string(point.id);
  for (int i = 0; i < 3; ++i) require_finite(point.xyz[i], "the position of " + what);
  require_finite(point.error, "the error of " + what);
}

void check_stream(const std::ostream& out, const std::string& path) {
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace detail

std::vector<std::uint64_t> unordered_map_iteration_order(
    const std::vector<std::uint64_t>& insertion_order) {
  std::unordered_map<std::uint64_t, char> map;
  for (std::uint64_t id : insertion_order) map.emplace(id, 0);
  std::vector<std::uint64_t> out;
  out.reserve(map.size());
  for (const auto& kv : map) out.push_back(kv.first);
  return out;
}

namespace {

const char* extension(ColmapFormat format) { return format == ColmapFormat::kBinary ? ".bin" : ".txt"; }

std::string part_path(const std::filesystem::path& folder, const char* part, ColmapFormat format) {
  return (folder / (std::string(part) + extension(format))).string();
}

bool all_exist(const std::filesystem::path& folder, ColmapFormat format) {
  std::error_code ec;
  for (const char* part : {"cameras", "images", "points3D"}) {
    if (!std::filesystem::is_regular_file(part_path(folder, part, format), ec)) return false;
  }
  return true;
}

using Reader = void (*)(std::istream&, const std::string&, Scene&);

void read_part(const std::string& path, Reader reader, Scene& scene) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path, "cannot open the file for reading");
  reader(in, path, scene);
}

}  // namespace

std::optional<ColmapFormat> detect_colmap_format(const std::filesystem::path& folder) {
  if (all_exist(folder, ColmapFormat::kBinary)) return ColmapFormat::kBinary;
  if (all_exist(folder, ColmapFormat::kText)) return ColmapFormat::kText;
  return std::nullopt;
}

Scene read_colmap_model(const std::filesystem::path& folder) {
  const std::optional<ColmapFormat> format = detect_colmap_format(folder);
  if (!format) {
    // The mapper's output folder (sparse/) holds one model folder per reconstruction: name them.
    std::vector<std::string> models;
    std::error_code ec;
    if (std::filesystem::is_directory(folder, ec)) {
      for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
        if (entry.is_directory(ec) && detect_colmap_format(entry.path())) models.push_back(entry.path().filename().string());
      }
    }
    std::sort(models.begin(), models.end());
    std::string hint;
    if (!models.empty()) {
      hint = "; it holds the model folder" + std::string(models.size() > 1 ? "s " : " ");
      for (std::size_t i = 0; i < models.size(); ++i) hint += (i > 0 ? ", " : "") + models[i];
      hint += ": give " + (folder / models.front()).string() +
              (models.size() > 1 ? " (COLMAP's mapper numbers its models from 0; inspect each to find the largest)" : "");
    }
    throw FormatError(folder.string(),
                      "expected a COLMAP model folder holding cameras, images and points3D, "
                      "all .bin or all .txt; neither set is complete" + hint);
  }
  return read_colmap_model(folder, *format);
}

Scene read_colmap_model(const std::filesystem::path& folder, ColmapFormat format) {
  Scene scene;
  const bool bin = format == ColmapFormat::kBinary;
  read_part(part_path(folder, "cameras", format),
            bin ? read_colmap_cameras_binary : read_colmap_cameras_text, scene);
  read_part(part_path(folder, "images", format),
            bin ? read_colmap_images_binary : read_colmap_images_text, scene);
  read_part(part_path(folder, "points3D", format),
            bin ? read_colmap_points3D_binary : read_colmap_points3D_text, scene);
  check_consistency(scene);
  return scene;
}

Scene read_colmap(ColmapFormat format, std::istream& cameras, std::istream& images,
                  std::istream& points3D, const std::string& folder) {
  Scene scene;
  const std::filesystem::path dir(folder);
  if (format == ColmapFormat::kBinary) {
    read_colmap_cameras_binary(cameras, part_path(dir, "cameras", format), scene);
    read_colmap_images_binary(images, part_path(dir, "images", format), scene);
    read_colmap_points3D_binary(points3D, part_path(dir, "points3D", format), scene);
  } else {
    read_colmap_cameras_text(cameras, part_path(dir, "cameras", format), scene);
    read_colmap_images_text(images, part_path(dir, "images", format), scene);
    read_colmap_points3D_text(points3D, part_path(dir, "points3D", format), scene);
  }
  check_consistency(scene);
  return scene;
}

void write_colmap_model(const Scene& scene, const std::filesystem::path& folder,
                        ColmapFormat format, const WriteOptions& options) {
  std::filesystem::create_directories(folder);
  using Writer = void (*)(const Scene&, std::ostream&, const std::string&, const WriteOptions&);
  const bool bin = format == ColmapFormat::kBinary;
  const std::pair<const char*, Writer> parts[] = {
      {"cameras", bin ? write_colmap_cameras_binary : write_colmap_cameras_text},
      {"images", bin ? write_colmap_images_binary : write_colmap_images_text},
      {"points3D", bin ? write_colmap_points3D_binary : write_colmap_points3D_text},
  };
  for (const auto& [part, writer] : parts) {
    const std::string path = part_path(folder, part, format);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open the file for writing");
    writer(scene, out, path, options);
    out.close();
    detail::check_stream(out, path);
  }
}

}  // namespace geomloss::sfm
