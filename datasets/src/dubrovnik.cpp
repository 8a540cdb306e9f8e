// Dubrovnik 6K as distributed (dubrovnik.h, docs/formats.md).
#include "geomloss/datasets/dubrovnik.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "folder_metadata.h"
#include "geomloss/datasets/image_header.h"
#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/lowe_keys.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;
using sfm::FormatError;

// How far the observations of one image may disagree about its principal point: Bundler prints
// observations with 4 decimals and the key files positions with 2, both from the same single-
// precision floats; a key of another reconstruction is pixels away.
constexpr double kPrincipalPointTolerancePx = 0.05;

struct ListFile {
  fs::path path;
  std::vector<sfm::BundlerListEntry> entries;
};

ListFile read_dubrovnik_list(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FormatError(path.string(), fs::exists(path) ? "cannot open the list file"
                                                      : "missing (expected the Dubrovnik 6K distribution's lists)");
  }
  return {path, sfm::read_bundler_list(in, path.string())};
}

// name -> 1-based line; FormatError for a name listed twice.
std::unordered_map<std::string, std::uint64_t> index_list(const ListFile& list) {
  std::unordered_map<std::string, std::uint64_t> lines;
  for (const sfm::BundlerListEntry& e : list.entries) {
    const auto [it, fresh] = lines.emplace(e.name, e.line);
    if (!fresh) {
      throw FormatError(list.path.string(), FormatError::Where::kLine, e.line,
                        "image '" + e.name + "' is already listed on line " + std::to_string(it->second));
    }
  }
  return lines;
}

// The camera count of a bundle.out's header; std::nullopt when the header does not parse (the
// reader then reports it).
std::optional<std::uint64_t> bundle_camera_count(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int data_lines = 0;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (++data_lines == 2) {
      std::istringstream ss(line);
      std::uint64_t cameras = 0, points = 0;
      if (ss >> cameras >> points) return cameras;
      return std::nullopt;
    }
  }
  return std::nullopt;
}

// The line of a camera record (its "f k1 k2" line).
std::uint64_t record_line(const sfm::FileSource& source, std::uint64_t id) {
  const sfm::RecordSource* r = source.find(id);
  return r == nullptr ? 0 : r->position;
}

// The line of a point's view list.
std::uint64_t views_line(const sfm::Scene& scene, sfm::point3D_t id) {
  const sfm::RecordSource* r = scene.source.points3D.find(id);
  return r == nullptr ? 0 : r->elements_position;
}

// The key file of `name` under `root`; FormatError naming where it should be when missing.
fs::path key_file_of(const fs::path& root, const std::string& name) {
  if (auto found = sfm::find_lowe_key_file(root, name)) return *found;
  fs::path expected = root / name;
  expected.replace_extension(".key.gz");
  throw FormatError(expected.string(),
                    "no such key file (or .key): the other images have theirs, so every image of the lists needs "
                    "one (import with --no-keys to ignore them all)");
}

// What the key file of one image says: its keys' pixels and the principal point the image's
// observations imply.
struct ImageKeys {
  std::vector<Eigen::Vector2d> pixels;     // key k at the scene-model pixel of key k
  std::optional<Eigen::Vector2d> principal;  // none when the image has no observation
};

// The observations of `image` (points2D with their Bundler keys, at (cx + x, cy - y) for the
// camera's current cx, cy) against its key file: every observation's key must exist and lie at
// the same offset from it.
ImageKeys match_keys(const sfm::Image& image, const sfm::Camera& camera, const std::vector<std::uint64_t>& keys,
                     const fs::path& key_file, const sfm::Scene& scene, const std::string& bundle_path) {
  sfm::LoweReadOptions o;
  o.descriptors = false;
  const sfm::LoweKeyFile file = sfm::read_lowe_keys(key_file, o);
  ImageKeys out;
  out.pixels.reserve(file.keys.size());
  for (const sfm::LoweKey& k : file.keys) out.pixels.push_back(k.pixel());
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY), sum = Eigen::Vector2d::Zero();
  for (std::size_t j = 0; j < image.points2D.size(); ++j) {
    const sfm::Point2D& obs = image.points2D[j];
    const std::uint64_t k = keys[j];
    const std::uint64_t line = views_line(scene, obs.point3D_id);
    if (k >= file.keys.size()) {
      throw FormatError(bundle_path, FormatError::Where::kLine, line,
                        fmt::format("point {} (0-based) is seen by camera {} ('{}') at key {}, but {} has {} keys",
                                    obs.point3D_id - 1, image.id - 1, image.name, k, key_file.string(),
                                    file.keys.size()));
    }
    const Eigen::Vector2d offset = out.pixels[k] - obs.xy;
    lo = lo.cwiseMin(offset);
    hi = hi.cwiseMax(offset);
    sum += offset;
    if ((hi - lo).maxCoeff() > kPrincipalPointTolerancePx) {
      throw FormatError(
          bundle_path, FormatError::Where::kLine, line,
          fmt::format("point {} (0-based) is seen by camera {} ('{}') at key {}, which {} puts {:.3f} px away from "
                      "where the image's other observations put their keys (tolerance {} px): the key files do "
                      "not belong to this bundle file",
                      obs.point3D_id - 1, image.id - 1, image.name, k, key_file.string(), (hi - lo).maxCoeff(),
                      kPrincipalPointTolerancePx));
    }
  }
  if (!image.points2D.empty()) {
    out.principal = Eigen::Vector2d(camera.params[1], camera.params[2]) +
                    sum / static_cast<double>(image.points2D.size());
  }
  return out;
}

// Image i's observations re-laid one per key (point2D index = key index) at the keys' pixels.
void relay_by_key(sfm::Image& image, const std::vector<std::uint64_t>& keys, const ImageKeys& k,
                  const fs::path& key_file) {
  std::vector<sfm::Point2D> by_key(k.pixels.size());
  for (std::size_t i = 0; i < k.pixels.size(); ++i) by_key[i].xy = k.pixels[i];
  for (std::size_t j = 0; j < image.points2D.size(); ++j) {
    sfm::Point2D& slot = by_key[keys[j]];
    if (slot.has_point3D()) {
      throw FormatError(key_file.string(), fmt::format("key {} is observed by points {} and {} (0-based) of camera "
                                                       "'{}': one key is one observation",
                                                       keys[j], slot.point3D_id - 1, image.points2D[j].point3D_id - 1,
                                                       image.name));
    }
    slot.point3D_id = image.points2D[j].point3D_id;
  }
  image.points2D = std::move(by_key);
}

void rebuild_tracks(sfm::Scene& scene) {
  for (auto& [id, point] : scene.points3D) point.track.clear();
  for (const auto& [id, image] : scene.images) {
    for (std::size_t j = 0; j < image.points2D.size(); ++j) {
      if (image.points2D[j].has_point3D()) {
        scene.points3D.at(image.points2D[j].point3D_id).track.push_back({id, static_cast<sfm::point2D_t>(j)});
      }
    }
  }
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

ImportedScene read_dubrovnik(const fs::path& root, const DubrovnikOptions& options) {
  if (!fs::is_directory(root)) {
    throw FormatError(root.string(), "not a folder (expected the Dubrovnik 6K distribution: list.db.txt, "
                                     "list.query.txt, bundle/)");
  }
  const ListFile db_list = read_dubrovnik_list(root / "list.db.txt");
  const ListFile query_list = read_dubrovnik_list(root / "list.query.txt");
  const ListFile orig_list = read_dubrovnik_list(root / "bundle" / "list.orig.txt");
  const auto db_lines = index_list(db_list);
  const auto query_lines = index_list(query_list);
  const auto orig_lines = index_list(orig_list);
  for (const sfm::BundlerListEntry& e : query_list.entries) {
    if (const auto it = db_lines.find(e.name); it != db_lines.end()) {
      throw FormatError(query_list.path.string(), FormatError::Where::kLine, e.line,
                        fmt::format("image '{}' is also a database image ({} line {})", e.name,
                                    db_list.path.string(), it->second));
    }
  }
  for (const ListFile* list : {&db_list, &query_list}) {
    for (const sfm::BundlerListEntry& e : list->entries) {
      if (orig_lines.count(e.name) == 0) {
        throw FormatError(list->path.string(), FormatError::Where::kLine, e.line,
                          "image '" + e.name + "' is not in " + orig_list.path.string() +
                              " (every image of the lists is a camera of bundle.orig.out)");
      }
    }
  }

  ImportedScene out;
  out.metadata = detail::metric_folder_metadata(SourceFormat::kDubrovnik, root, options.images_dir);
  DatasetMetadata& meta = out.metadata;
  meta.accuracy_threshold = AccuracyThreshold{10, 10};
  const fs::path images(meta.images_dir);

  sfm::BundlerReadOptions read_options;
  for (const sfm::BundlerListEntry& e : orig_list.entries) {
    if (const auto size = read_image_size(images / e.name)) read_options.image_sizes[e.name] = *size;
  }

  // bundle.db.out's cameras: list.db.txt's lines, or (a file keeping every camera) list.orig.txt's.
  const fs::path db_bundle = root / "bundle" / "bundle.db.out";
  const fs::path orig_bundle = root / "bundle" / "bundle.orig.out";
  const std::optional<std::uint64_t> db_cameras = bundle_camera_count(db_bundle);
  const bool db_named_by_orig = db_cameras && *db_cameras != db_list.entries.size() &&
                                *db_cameras == orig_list.entries.size();
  if (db_cameras && *db_cameras != db_list.entries.size() && !db_named_by_orig) {
    throw FormatError(db_bundle.string(), FormatError::Where::kLine, 2,
                      fmt::format("{} cameras, but {} names {} images and {} names {}: bundle.db.out's cameras are "
                                  "list.db.txt's lines in order",
                                  *db_cameras, db_list.path.string(), db_list.entries.size(),
                                  orig_list.path.string(), orig_list.entries.size()));
  }
  std::vector<std::string> db_names;
  for (const sfm::BundlerListEntry& e : (db_named_by_orig ? orig_list : db_list).entries) db_names.push_back(e.name);
  sfm::BundlerModel db = [&] {
    std::ifstream in(db_bundle, std::ios::binary);
    if (!in) throw FormatError(db_bundle.string(), "missing (expected the database reconstruction)");
    return sfm::read_bundler(in, db_bundle.string(), db_names, read_options);
  }();
  sfm::BundlerModel orig = sfm::read_bundler(orig_bundle, orig_list.path, read_options);

  // Training images: the registered cameras of bundle.db.out that list.db.txt names.
  sfm::Scene& scene = out.scene;
  scene = std::move(db.scene);
  for (auto it = scene.images.begin(); it != scene.images.end();) {
    if (query_lines.count(it->second.name) != 0) {
      throw FormatError(db_bundle.string(), FormatError::Where::kLine,
                        record_line(scene.source.images, it->first),
                        fmt::format("camera {} (0-based) is query image '{}', registered in the training geometry "
                                    "(bundle.db.out must not hold the query images)",
                                    it->first - 1, it->second.name));
    }
    if (db_lines.count(it->second.name) == 0) {
      // Named by list.orig.txt: an image of neither list.
      throw FormatError(db_bundle.string(), FormatError::Where::kLine, record_line(scene.source.images, it->first),
                        "camera " + std::to_string(it->first - 1) + " is '" + it->second.name +
                            "', which list.db.txt does not list");
    }
    ++it;
  }
  std::uint64_t unregistered_db = 0;
  for (const sfm::BundlerUnregistered& u : db.unregistered) {
    if (query_lines.count(u.name) != 0) continue;  // the query cameras of an all-camera file
    ++unregistered_db;
    out.details.push_back(fmt::format("{}: camera {} ({}) is unregistered (all zeros): not a training image",
                                      db_bundle.string(), u.index, u.name));
  }
  if (unregistered_db > 0) meta.skipped["database image unregistered in bundle.db.out"] = unregistered_db;

  // Test images: their bundle.orig.out cameras and poses, without observations.
  std::unordered_map<std::string, sfm::image_t> orig_by_name;
  for (const auto& [id, image] : orig.scene.images) orig_by_name.emplace(image.name, id);
  sfm::image_t next_id = static_cast<sfm::image_t>(db_names.size());
  std::vector<std::pair<sfm::image_t, sfm::image_t>> test_ids;  // (dataset id, orig id)
  std::uint64_t unregistered_query = 0;
  SplitNames& split = out.split;
  for (const sfm::BundlerListEntry& e : query_list.entries) {
    const auto it = orig_by_name.find(e.name);
    if (it == orig_by_name.end()) {
      ++unregistered_query;
      out.details.push_back(fmt::format("{}: query image {} (line {}) is unregistered in {}: no label, left out",
                                        query_list.path.string(), e.name, e.line, orig_bundle.string()));
      continue;
    }
    const sfm::image_t id = ++next_id;
    sfm::Image image = orig.scene.images.at(it->second);
    sfm::Camera camera = orig.scene.cameras.at(image.camera_id);
    image.id = id;
    image.camera_id = id;
    image.points2D.clear();
    camera.id = id;
    scene.cameras.emplace(id, std::move(camera));
    scene.images.emplace(id, std::move(image));
    test_ids.emplace_back(id, it->second);
    split.test.push_back(e.name);
  }
  if (unregistered_query > 0) meta.skipped["query image unregistered in bundle.orig.out"] = unregistered_query;
  std::vector<sfm::image_t> train_ids;
  {
    std::unordered_map<std::string, sfm::image_t> by_name;
    for (const auto& [id, image] : scene.images) by_name.emplace(image.name, id);
    for (const sfm::BundlerListEntry& e : db_list.entries) {
      const auto it = by_name.find(e.name);
      if (it == by_name.end()) continue;  // unregistered: counted above
      split.train.push_back(e.name);
      train_ids.push_back(it->second);
    }
  }

  // Key files: principal points from them, and observations one per key.
  const bool keys = options.use_keys && (fs::is_directory(root / "db") || fs::is_directory(root / "query"));
  std::uint64_t without_principal_point = 0;
  if (keys) {
    std::vector<ImageKeys> train_keys(train_ids.size()), test_keys(test_ids.size());
    std::vector<fs::path> train_files(train_ids.size());
    util::parallel_for(train_ids.size(), options.threads, [&](std::size_t i) {
      const sfm::Image& image = scene.images.at(train_ids[i]);
      train_files[i] = key_file_of(root, image.name);
      train_keys[i] = match_keys(image, scene.cameras.at(image.camera_id), db.keys.at(train_ids[i]), train_files[i],
                                 scene, db_bundle.string());
    });
    util::parallel_for(test_ids.size(), options.threads, [&](std::size_t i) {
      const sfm::Image& image = orig.scene.images.at(test_ids[i].second);
      test_keys[i] = match_keys(image, orig.scene.cameras.at(image.camera_id), orig.keys.at(test_ids[i].second),
                                key_file_of(root, image.name), orig.scene, orig_bundle.string());
    });
    auto set_principal = [&](sfm::image_t id, const ImageKeys& k) {
      sfm::Camera& camera = scene.cameras.at(scene.images.at(id).camera_id);
      if (!k.principal) {
        ++without_principal_point;
        return;
      }
      camera.params[1] = k.principal->x();
      camera.params[2] = k.principal->y();
    };
    for (std::size_t i = 0; i < train_ids.size(); ++i) {
      sfm::Image& image = scene.images.at(train_ids[i]);
      relay_by_key(image, db.keys.at(train_ids[i]), train_keys[i], train_files[i]);
      set_principal(train_ids[i], train_keys[i]);
    }
    for (std::size_t i = 0; i < test_ids.size(); ++i) set_principal(test_ids[i].first, test_keys[i]);
    rebuild_tracks(scene);
    meta.keys_dir = meta.source_path;
    meta.notes["keys"] =
        "Lowe SIFT keys in db/ and query/: training observations one per key (point2D index = key index, at "
        "the key's pixel); principal points from the keys and the observations (checked to 0.05 px)";
    if (without_principal_point > 0) {
      meta.notes["principal_point"] =
          fmt::format("{} images without observations: principal point not recovered from the keys",
                      without_principal_point);
    }
  } else {
    std::uint64_t unknown = 0;
    for (const auto& [id, camera] : scene.cameras) unknown += camera.width == 0 ? 1 : 0;
    meta.notes["keys"] = options.use_keys ? "no db/ or query/ key files: observations as in bundle.db.out"
                                          : "key files ignored (--no-keys): observations as in bundle.db.out";
    if (unknown > 0) {
      meta.notes["principal_point"] =
          fmt::format("{} images of unknown size: principal point (0, 0), observations centred", unknown);
    }
  }

  // Points no training image sees any more (all their views were in unregistered cameras) go.
  std::uint64_t unseen = 0;
  for (auto it = scene.points3D.begin(); it != scene.points3D.end();) {
    if (it->second.track.empty()) {
      it = scene.points3D.erase(it);
      ++unseen;
    } else {
      ++it;
    }
  }
  if (unseen > 0) meta.skipped["point without a training observation"] = unseen;

  // The two files are registered: the training cameras' centres in both, compared.
  std::vector<double> moved;
  for (sfm::image_t id : train_ids) {
    const sfm::Image& image = scene.images.at(id);
    if (const auto it = orig_by_name.find(image.name); it != orig_by_name.end()) {
      moved.push_back((image.centre() - orig.scene.images.at(it->second).centre()).norm());
    }
  }
  meta.notes["registration"] = fmt::format(
      "test labels from bundle.orig.out; training cameras' centres there differ from bundle.db.out's by "
      "median {:.3g}, max {:.3g} (model units, ~metres)",
      median_of(moved), moved.empty() ? 0.0 : *std::max_element(moved.begin(), moved.end()));
  meta.notes["split"] = fmt::format("list.db.txt train ({} registered), list.query.txt test ({} with a "
                                    "bundle.orig.out pose)",
                                    split.train.size(), split.test.size());
  meta.notes["cameras"] = db_named_by_orig ? "bundle.db.out's cameras named by bundle/list.orig.txt (query "
                                             "cameras unregistered)"
                                           : "bundle.db.out's cameras named by list.db.txt, in order";
  meta.notes["units"] = "approximately metres (the distribution's README: aligned to a map, not georegistered)";
  return out;
}

}  // namespace geomloss::datasets
