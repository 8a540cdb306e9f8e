#include "geomloss/sfm/scene_statistics.h"

#include <algorithm>
#include <fstream>
#include <istream>
#include <utility>
#include <vector>

#include "colmap_binary_records.h"
#include "geomloss/sfm/binary_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "id_table.h"

namespace geomloss::sfm {

void Extent::add(const Eigen::Vector3d& p) {
  if (empty) {
    min = max = p;
    empty = false;
    return;
  }
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

SceneStatistics compute_statistics(const Scene& scene) {
  SceneStatistics s;
  s.cameras = scene.cameras.size();
  s.images = scene.images.size();
  s.registered_images = scene.images.size();
  s.points = scene.points3D.size();

  std::vector<std::size_t> visible;
  visible.reserve(scene.images.size());
  for (const auto& [id, image] : scene.images) {
    visible.push_back(image.num_points3D());
    s.centre_extent.add(image.centre());
  }
  for (const std::size_t n : visible) s.observations += n;

  std::size_t track_sum = 0;
  double error_sum = 0;
  std::size_t errors = 0;
  for (const auto& [id, point] : scene.points3D) {
    track_sum += point.track.size();
    s.point_extent.add(point.xyz);
    if (point.error != -1) {  // COLMAP's "no error" marker
      error_sum += point.error;
      ++errors;
    }
  }
  finish_statistics(s, track_sum, error_sum, errors, std::move(visible));
  return s;
}

void finish_statistics(SceneStatistics& s, std::size_t track_sum, double error_sum, std::size_t errors,
                       std::vector<std::size_t> visible) {
  if (s.points > 0) s.mean_track_length = static_cast<double>(track_sum) / s.points;
  if (s.registered_images > 0) {
    s.mean_observations_per_image = static_cast<double>(s.observations) / s.registered_images;
  }
  if (errors > 0) s.mean_reprojection_error = error_sum / errors;
  if (!visible.empty()) {
    std::sort(visible.begin(), visible.end());
    s.min_visible_per_image = visible.front();
    s.max_visible_per_image = visible.back();
    const std::size_t n = visible.size();
    s.median_visible_per_image =
        n % 2 == 1 ? static_cast<double>(visible[n / 2])
                   : 0.5 * (static_cast<double>(visible[n / 2 - 1]) + visible[n / 2]);
  }
}

}  // namespace geomloss::sfm

// ---- compute_colmap_binary_statistics: one pass over the files, no Scene --------------------

namespace geomloss::sfm {
namespace {

// The streaming pass found a model that read_colmap() would reject (a check failed, or a
// record parser threw); the caller reads it with read_colmap() for the exact error.
struct NotAccepted {};

// Ids of one file in file order, and whether they ascend (then they are distinct).
template <typename Id>
struct IdList {
  std::vector<Id> ids;
  bool ascending = true;

  void add(Id id) {
    if (!ids.empty() && id <= ids.back()) ascending = false;
    ids.push_back(id);
  }
  void reject_duplicates() const {
    if (ascending) return;
    std::vector<Id> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) throw NotAccepted{};
  }
};

// Sinks (colmap_binary_records.h) that reuse one record and keep what the checks and the
// statistics need.
struct CameraSink {
  Camera scratch;
  IdList<camera_t> ids;

  void reserve(std::uint64_t n) { ids.ids.reserve(static_cast<std::size_t>(n)); }
  Camera& claim(camera_t id, std::uint64_t) {
    ids.add(id);
    return scratch;
  }
  void done(const Camera&, std::uint64_t, std::uint64_t) {}
};

struct ImageSink {
  Image scratch;
  IdList<image_t> ids;
  std::vector<camera_t> camera_ids;
  std::vector<Eigen::Vector3d> centres;
  std::vector<std::size_t> visible;      // observations with a 3-D point
  std::vector<std::size_t> first;        // of each image's observations in point_ids
  std::vector<point3D_t> point_ids;      // every observation's point3D id, image by image

  explicit ImageSink(std::uint64_t file_bytes) {
    // Reserved, not touched: the file holds at most this many observations.
    point_ids.reserve(static_cast<std::size_t>(file_bytes / detail::kPoint2DBytes));
  }
  void reserve(std::uint64_t n) {
    const auto k = static_cast<std::size_t>(n);
    ids.ids.reserve(k);
    camera_ids.reserve(k);
    centres.reserve(k);
    visible.reserve(k);
    first.reserve(k + 1);
  }
  Image& claim(image_t id, std::uint64_t) {
    ids.add(id);
    return scratch;
  }
  void done(const Image& image, std::uint64_t, std::uint64_t) {
    camera_ids.push_back(image.camera_id);
    centres.push_back(image.centre());
    first.push_back(point_ids.size());
    std::size_t n = 0;
    for (const Point2D& p : image.points2D) {
      point_ids.push_back(p.point3D_id);
      n += p.has_point3D() ? 1 : 0;
    }
    visible.push_back(n);
  }
};

// Checks each track as check_consistency() does (the image exists, the observation is in
// range, refers back to the point and is listed once) and sums the point statistics.
// Points refer to observations all over images.point_ids, so each look-up there misses the
// cache: they are prefetched when the point is read and checked kLag elements later, which
// overlaps the misses (any failure only means NotAccepted, so checking late is fine).
struct PointSink {
  static constexpr std::size_t kLag = 64;  // a power of two

  const ImageSink& images;
  detail::IdTable image_table;
  std::vector<bool> listed;  // per observation in images.point_ids
  Point3D scratch;
  IdList<point3D_t> ids;
  std::vector<double> errors;  // in file order, -1 included
  std::size_t track_sum = 0;
  Extent extent;
  struct Pending {
    std::size_t slot;
    point3D_t point;
  };
  Pending pending[kLag];
  std::size_t queued = 0;  // elements queued so far

  explicit PointSink(const ImageSink& sink)
      : images(sink), image_table(sink.ids.ids), listed(sink.point_ids.size(), false) {}

  void reserve(std::uint64_t n) {
    ids.ids.reserve(static_cast<std::size_t>(n));
    errors.reserve(static_cast<std::size_t>(n));
  }
  Point3D& claim(point3D_t id, std::uint64_t) {
    ids.add(id);
    return scratch;
  }
  void done(const Point3D& point, std::uint64_t, std::uint64_t) {
    for (const TrackElement& el : point.track) {
      const std::size_t pos = image_table.find(el.image_id);
      if (pos == detail::IdTable::kNone) throw NotAccepted{};
      const std::size_t begin = images.first[pos];
      const std::size_t end = pos + 1 < images.first.size() ? images.first[pos + 1]
                                                            : images.point_ids.size();
      if (el.point2D_idx >= end - begin) throw NotAccepted{};
      const std::size_t slot = begin + el.point2D_idx;
      __builtin_prefetch(&images.point_ids[slot]);
      Pending& p = pending[queued % kLag];
      if (queued >= kLag) check(p);
      p = {slot, point.id};
      ++queued;
    }
    track_sum += point.track.size();
    extent.add(point.xyz);
    errors.push_back(point.error);
  }
  // Checks the elements still queued.
  void finish() {
    for (std::size_t i = queued > kLag ? queued - kLag : 0; i < queued; ++i) check(pending[i % kLag]);
  }

 private:
  void check(const Pending& p) {
    if (images.point_ids[p.slot] != p.point || listed[p.slot]) throw NotAccepted{};
    listed[p.slot] = true;
  }
};

// The statistics when the three files pass every check; throws NotAccepted or the record
// parsers' FormatError otherwise.
SceneStatistics stream_statistics(std::istream& cameras_in, std::istream& images_in,
                                  std::istream& points_in, const std::string& folder) {
  const std::filesystem::path dir(folder);
  CameraSink cameras;
  {
    BinaryReader r(cameras_in, (dir / "cameras.bin").string());
    detail::parse_cameras_binary(r, cameras);
  }
  cameras.ids.reject_duplicates();

  BinaryReader image_reader(images_in, (dir / "images.bin").string());
  ImageSink images(image_reader.size());
  detail::parse_images_binary(image_reader, images);
  images.ids.reject_duplicates();
  {
    std::vector<camera_t> known = cameras.ids.ids;
    std::sort(known.begin(), known.end());
    for (const camera_t id : images.camera_ids) {
      if (!std::binary_search(known.begin(), known.end(), id)) throw NotAccepted{};
    }
  }

  PointSink points(images);
  {
    BinaryReader r(points_in, (dir / "points3D.bin").string());
    detail::parse_points3D_binary(r, points);
  }
  points.finish();
  points.ids.reject_duplicates();
  for (std::size_t i = 0; i < images.point_ids.size(); ++i) {
    if (images.point_ids[i] != kInvalidPoint3DId && !points.listed[i]) throw NotAccepted{};
  }

  // As compute_statistics() on the Scene, whose maps iterate in id order: the floating-point
  // sums and the extents are taken in id order too, so the results are identical.
  SceneStatistics s;
  s.cameras = cameras.ids.ids.size();
  s.images = s.registered_images = images.ids.ids.size();
  s.points = points.ids.ids.size();

  std::vector<std::size_t> image_order(images.ids.ids.size());
  for (std::size_t i = 0; i < image_order.size(); ++i) image_order[i] = i;
  if (!images.ids.ascending) {
    std::sort(image_order.begin(), image_order.end(), [&](std::size_t a, std::size_t b) {
      return images.ids.ids[a] < images.ids.ids[b];
    });
  }
  for (const std::size_t i : image_order) {
    s.observations += images.visible[i];
    s.centre_extent.add(images.centres[i]);
  }

  std::vector<std::size_t> point_order;
  if (!points.ids.ascending) {
    point_order.resize(points.ids.ids.size());
    for (std::size_t i = 0; i < point_order.size(); ++i) point_order[i] = i;
    std::sort(point_order.begin(), point_order.end(), [&](std::size_t a, std::size_t b) {
      return points.ids.ids[a] < points.ids.ids[b];
    });
  }
  double error_sum = 0;
  std::size_t errors = 0;
  for (std::size_t k = 0; k < points.errors.size(); ++k) {
    const double e = points.errors[point_order.empty() ? k : point_order[k]];
    if (e != -1) {  // COLMAP's "no error" marker
      error_sum += e;
      ++errors;
    }
  }
  s.point_extent = points.extent;  // min / max: the order does not matter
  finish_statistics(s, points.track_sum, error_sum, errors, images.visible);
  return s;
}

}  // namespace

std::optional<SceneStatistics> try_colmap_binary_statistics(std::istream& cameras,
                                                            std::istream& images,
                                                            std::istream& points3D,
                                                            const std::string& folder) {
  for (std::istream* in : {&cameras, &images, &points3D}) {
    if (in->tellg() == std::istream::pos_type(-1)) return std::nullopt;
  }
  try {
    return stream_statistics(cameras, images, points3D, folder);
  } catch (const NotAccepted&) {
  } catch (const FormatError&) {
  }
  return std::nullopt;
}

SceneStatistics compute_colmap_binary_statistics(std::istream& cameras, std::istream& images,
                                                 std::istream& points3D,
                                                 const std::string& folder) {
  std::istream* const streams[3] = {&cameras, &images, &points3D};
  std::istream::pos_type starts[3];
  for (int i = 0; i < 3; ++i) starts[i] = streams[i]->tellg();
  if (std::optional<SceneStatistics> s = try_colmap_binary_statistics(cameras, images, points3D, folder)) {
    return *s;
  }
  for (int i = 0; i < 3; ++i) {
    streams[i]->clear();
    if (starts[i] != std::istream::pos_type(-1)) streams[i]->seekg(starts[i]);
  }
  // Throws read_colmap()'s error; the statistics are reached only for a model that the
  // streaming pass rejected but read_colmap() accepts (an unseekable stream, or a bug).
  return compute_statistics(read_colmap(ColmapFormat::kBinary, cameras, images, points3D, folder));
}

SceneStatistics compute_colmap_binary_statistics(const std::filesystem::path& folder) {
  std::ifstream cameras(folder / "cameras.bin", std::ios::binary);
  std::ifstream images(folder / "images.bin", std::ios::binary);
  std::ifstream points(folder / "points3D.bin", std::ios::binary);
  if (!cameras || !images || !points) {
    return compute_statistics(read_colmap_model(folder, ColmapFormat::kBinary));  // throws
  }
  return compute_colmap_binary_statistics(cameras, images, points, folder.string());
}

}  // namespace geomloss::sfm
