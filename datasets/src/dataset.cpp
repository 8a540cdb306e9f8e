#include "geomloss/datasets/dataset.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "geomloss/sfm/bundler_io.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/util/hashing.h"
#include "geomloss/util/text_files.h"

namespace geomloss::datasets {

using sfm::ColmapFormat;
using sfm::FormatError;
using sfm::Scene;
using sfm::image_t;
using sfm::read_colmap_model;
using sfm::write_colmap_model;
namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;


std::string read_text_file(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw FormatError(path.string(), "cannot open the file (missing or unreadable)");
  try {
    return util::read_text(path);
  } catch (const std::runtime_error&) {
    throw FormatError(path.string(), "cannot open the file (missing or unreadable)");
  }
}

// name -> image id; FormatError naming the model's images file for a name used twice.
std::unordered_map<std::string, image_t> index_names(const Scene& scene,
                                                     const std::string& images_path) {
  std::unordered_map<std::string, image_t> by_name;
  for (const auto& [id, image] : scene.images) {
    const auto [it, inserted] = by_name.emplace(image.name, id);
    if (!inserted) {
      throw FormatError(images_path, "image name '" + image.name + "' is used by images " +
                                         std::to_string(it->second) + " and " +
                                         std::to_string(id));
    }
  }
  return by_name;
}

// The 1-based line of the first occurrence of "k1", then of "k2" after it, ...; 0 when one
// is missing. For messages only (JSON keys are not located by the parser).
std::uint64_t locate_key(const std::string& text, std::initializer_list<const char*> keys) {
  std::size_t pos = 0;
  for (const char* key : keys) {
    const std::string quoted = std::string("\"") + key + "\"";
    pos = text.find(quoted, pos);
    if (pos == std::string::npos) return 0;
    pos += quoted.size();
  }
  return 1 + static_cast<std::uint64_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

[[noreturn]] void fail_key(const std::string& path, const std::string& text,
                           std::initializer_list<const char*> keys, const std::string& what) {
  const std::uint64_t line = locate_key(text, keys);
  if (line == 0) throw FormatError(path, what);
  throw FormatError(path, FormatError::Where::kLine, line, what);
}

struct Lines {
  std::vector<std::string> names;
  std::vector<std::uint64_t> line_numbers;
};

Lines read_list(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path.string(), "cannot open the file (missing or unreadable)");
  Lines out;
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    out.names.push_back(line);
    out.line_numbers.push_back(n);
  }
  return out;
}


}  // namespace

std::string source_format_name(SourceFormat format) {
  switch (format) {
    case SourceFormat::kColmap: return "colmap";
    case SourceFormat::kNvm: return "nvm";
    case SourceFormat::kBundler: return "bundler";
    case SourceFormat::kCambridge: return "cambridge";
    case SourceFormat::kSevenScenes: return "7scenes";
    case SourceFormat::kDubrovnik: return "dubrovnik";
    case SourceFormat::kSynthetic: return "synthetic";
    case SourceFormat::kKapture: return "kapture";
  }
  return "colmap";
}

std::optional<SourceFormat> parse_source_format(const std::string& name) {
  for (SourceFormat f : {SourceFormat::kColmap, SourceFormat::kNvm, SourceFormat::kBundler, SourceFormat::kCambridge,
                         SourceFormat::kSevenScenes, SourceFormat::kDubrovnik, SourceFormat::kSynthetic,
                         SourceFormat::kKapture}) {
    if (source_format_name(f) == name) return f;
  }
  return std::nullopt;
}

void link_images(const fs::path& dir, const std::vector<std::pair<std::string, fs::path>>& links) {
  for (const auto& [name, file] : links) {
    const fs::path link = dir / name;
    std::error_code ec;
    if (fs::is_symlink(link, ec) && fs::read_symlink(link, ec) == fs::absolute(file)) continue;
    fs::create_directories(link.parent_path(), ec);
    fs::create_symlink(fs::absolute(file), link, ec);
    if (ec) throw std::runtime_error(link.string() + ": cannot link to " + file.string() + ": " + ec.message());
  }
}

std::string dataset_fingerprint(const Dataset& dataset) {
  std::string text;
  auto number = [&](double v) { text += fmt::format("{:.17g} ", v); };
  for (const auto* split : {&dataset.train, &dataset.test}) {
    text += split == &dataset.train ? "train\n" : "test\n";
    for (image_t id : *split) {
      const sfm::Image& image = dataset.scene.images.at(id);
      text += image.name + "\n";
      const Eigen::Vector3d c = image.centre();
      for (int k = 0; k < 3; ++k) number(c[k]);
      for (double q : image.q) number(q);
      text += "\n";
    }
  }
  for (int k = 0; k < 3; ++k) number(dataset.metadata.frame_offset[k]);
  // A scaled import is other data (its centres are scaled too); datasets without one keep their print.
  if (dataset.metadata.scale) text += fmt::format("scale {:.17g}\n", *dataset.metadata.scale);
  return fmt::format("{:016x}", util::hash_bytes(text));
}

std::string length_unit(const std::string& units) { return units == "metres" ? "m" : "units"; }

std::string dataset_name(const fs::path& dir) {
  fs::path p = dir.lexically_normal();
  while (!p.empty() && (p.filename().empty() || p.filename() == ".")) p = p.parent_path();
  return p.filename().string();
}

fs::path Dataset::images_path() const {
  const fs::path images(metadata.images_dir);
  if (images.is_absolute()) return images;
  return dir / images;
}

fs::path Dataset::keys_path() const {
  if (metadata.keys_dir.empty()) return {};
  const fs::path keys(metadata.keys_dir);
  if (keys.is_absolute()) return keys;
  return dir / keys;
}

Eigen::Vector3d Dataset::label_centre(image_t id) const {
  const auto it = scene.images.find(id);
  if (it == scene.images.end()) {
    throw std::invalid_argument("label_centre: no image " + std::to_string(id));
  }
  return it->second.centre() - metadata.frame_offset;
}

SplitNames split_every_nth(const Scene& scene, std::size_t n) {
  std::vector<std::string> names;
  names.reserve(scene.images.size());
  for (const auto& kv : scene.images) names.push_back(kv.second.name);
  std::sort(names.begin(), names.end());
  SplitNames split;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (n != 0 && i % n == 0) {
      split.test.push_back(names[i]);
    } else {
      split.train.push_back(names[i]);
    }
  }
  return split;
}

SplitNames split_from_test_list(const Scene& scene, const fs::path& test_list) {
  std::set<std::string> names;
  for (const auto& kv : scene.images) names.insert(kv.second.name);
  std::ifstream in(test_list, std::ios::binary);
  if (!in) throw FormatError(test_list.string(), "cannot open the file (missing or unreadable)");
  std::map<std::string, std::uint64_t> test;
  for (const sfm::BundlerListEntry& entry : sfm::read_bundler_list(in, test_list.string())) {
    if (names.count(entry.name) == 0) {
      throw FormatError(test_list.string(), FormatError::Where::kLine, entry.line,
                        "image '" + entry.name + "' is not in the model");
    }
    const auto [it, inserted] = test.emplace(entry.name, entry.line);
    if (!inserted) {
      throw FormatError(test_list.string(), FormatError::Where::kLine, entry.line,
                        "image '" + entry.name + "' is already listed on line " + std::to_string(it->second));
    }
  }
  SplitNames split;
  for (const std::string& name : names) {
    (test.count(name) != 0 ? split.test : split.train).push_back(name);
  }
  return split;
}

Eigen::Vector3d mean_centre(const Scene& scene, const std::vector<image_t>& ids) {
  if (ids.empty()) throw std::invalid_argument("mean_centre: no images");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (image_t id : ids) {
    const auto it = scene.images.find(id);
    if (it == scene.images.end()) {
      throw std::invalid_argument("mean_centre: no image " + std::to_string(id));
    }
    sum += it->second.centre();
  }
  return sum / static_cast<double>(ids.size());
}

DatasetMetadata write_dataset(const fs::path& dir, const Scene& scene,
                              const std::vector<std::string>& train,
                              const std::vector<std::string>& test, DatasetMetadata metadata,
                              const WriteDatasetOptions& options) {
  std::unordered_map<std::string, image_t> by_name;
  for (const auto& [id, image] : scene.images) {
    if (!by_name.emplace(image.name, id).second) {
      throw std::invalid_argument("write_dataset: two images are named '" + image.name + "'");
    }
  }
  std::unordered_map<std::string, const char*> listed;
  auto resolve = [&](const std::vector<std::string>& names, const char* list) {
    std::vector<image_t> ids;
    ids.reserve(names.size());
    for (const std::string& name : names) {
      if (name.find('\n') != std::string::npos ||
          (!name.empty() && name.back() == '\r') ||
          name.find_first_not_of(" \t") == std::string::npos) {
        throw std::invalid_argument("write_dataset: image name '" + name +
                                    "' cannot be written in a list (blank, line break or final CR)");
      }
      const auto it = by_name.find(name);
      if (it == by_name.end()) {
        throw std::invalid_argument(std::string("write_dataset: ") + list + " names '" + name +
                                    "', which is not an image of the scene");
      }
      const auto [prev, inserted] = listed.emplace(name, list);
      if (!inserted) {
        throw std::invalid_argument("write_dataset: '" + name + "' is listed in " + prev->second +
                                    " and again in " + list);
      }
      ids.push_back(it->second);
    }
    return ids;
  };
  const std::vector<image_t> train_ids = resolve(train, "train");
  resolve(test, "test");
  if (train_ids.empty()) throw std::invalid_argument("write_dataset: the train split is empty");

  metadata.frame_offset = mean_centre(scene, train_ids);
  metadata.counts.cameras = scene.cameras.size();
  metadata.counts.images = scene.images.size();
  metadata.counts.train = train.size();
  metadata.counts.test = test.size();
  metadata.counts.points = scene.points3D.size();
  metadata.counts.observations = scene.num_observations();
  if (metadata.units != "metres" && metadata.units != "unknown") {
    throw std::invalid_argument("write_dataset: units must be 'metres' or 'unknown', not '" +
                                metadata.units + "'");
  }
  if (metadata.accuracy_threshold &&
      !(metadata.accuracy_threshold->position_m > 0 && metadata.accuracy_threshold->rotation_deg > 0 &&
        std::isfinite(metadata.accuracy_threshold->position_m) &&
        std::isfinite(metadata.accuracy_threshold->rotation_deg))) {
    throw std::invalid_argument("write_dataset: the accuracy threshold must be two positive finite numbers");
  }
  if (!metadata.frame_offset.allFinite()) {
    throw std::invalid_argument("write_dataset: the mean training centre is not finite");
  }
  if (metadata.scale && !(*metadata.scale > 0 && std::isfinite(*metadata.scale))) {
    throw std::invalid_argument("write_dataset: the scale must be a positive finite number");
  }

  const fs::path meta_path = dir / "metadata.json";
  if (!options.overwrite && (fs::exists(meta_path) || fs::exists(dir / "model"))) {
    throw std::runtime_error(dir.string() +
                             " already holds a dataset (metadata.json or model/): choose another --out, or pass "
                             "--overwrite to replace it");
  }
  fs::create_directories(dir);
  write_colmap_model(scene, dir / "model", ColmapFormat::kBinary);

  const auto write_file = [](const fs::path& path, const std::string& bytes) { util::write_text(path, bytes); };
  auto list_text = [](const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += n + "\n";
    return s;
  };
  write_file(dir / "train.txt", list_text(train));
  write_file(dir / "test.txt", list_text(test));

  ordered_json j;
  j["geomloss_dataset"] = kDatasetVersion;
  j["source_format"] = source_format_name(metadata.source_format);
  j["source_path"] = metadata.source_path;
  j["images_dir"] = metadata.images_dir;
  j["frame_offset"] = {metadata.frame_offset.x(), metadata.frame_offset.y(),
                       metadata.frame_offset.z()};
  j["units"] = metadata.units;
  if (metadata.scale) j["scale"] = *metadata.scale;
  const DatasetCounts& c = metadata.counts;
  j["counts"] = {{"cameras", c.cameras}, {"images", c.images},          {"train", c.train},
                 {"test", c.test},       {"points", c.points}, {"observations", c.observations}};
  j["skipped"] = ordered_json::object();
  for (const auto& [reason, count] : metadata.skipped) j["skipped"][reason] = count;
  j["notes"] = ordered_json::object();
  for (const auto& [key, value] : metadata.notes) j["notes"][key] = value;
  if (metadata.accuracy_threshold) {
    j["accuracy_threshold"] = {{"position_m", metadata.accuracy_threshold->position_m},
                               {"rotation_deg", metadata.accuracy_threshold->rotation_deg}};
  }
  if (!metadata.keys_dir.empty()) j["keys_dir"] = metadata.keys_dir;
  write_file(meta_path, j.dump(2) + "\n");
  return metadata;
}

DatasetMetadata read_dataset_metadata(const fs::path& metadata_json) {
  const std::string path = metadata_json.string();
  const std::string text = read_text_file(metadata_json);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based; the line holding it.
    const std::size_t byte = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const std::uint64_t line =
        1 + static_cast<std::uint64_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(byte), '\n'));
    throw FormatError(path, FormatError::Where::kLine, line,
                      std::string("not valid JSON: ") + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double ("1e999") is out_of_range.406, not a parse_error, and
    // carries no position.
    throw FormatError(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw FormatError(path, "expected a JSON object at the top level");

  auto require = [&](const char* key) -> const nlohmann::json& {
    const auto it = j.find(key);
    if (it == j.end()) throw FormatError(path, std::string("missing key '") + key + "'");
    return *it;
  };
  auto string_at = [&](const char* key) {
    const nlohmann::json& v = require(key);
    if (!v.is_string()) fail_key(path, text, {key}, std::string("'") + key + "' must be a string");
    return v.get<std::string>();
  };

  const nlohmann::json& version = require("geomloss_dataset");
  if (!version.is_number_integer() || version.get<std::int64_t>() != kDatasetVersion) {
    fail_key(path, text, {"geomloss_dataset"},
             "unsupported 'geomloss_dataset' version " + version.dump() + " (this build reads " +
                 std::to_string(kDatasetVersion) + ")");
  }
  DatasetMetadata m;
  const std::string format = string_at("source_format");
  const std::optional<SourceFormat> parsed = parse_source_format(format);
  if (!parsed) {
    fail_key(path, text, {"source_format"},
             "unknown source_format '" + format +
                 "' (expected colmap, nvm, bundler, cambridge, 7scenes, dubrovnik or synthetic)");
  }
  m.source_format = *parsed;
  m.source_path = string_at("source_path");
  m.images_dir = string_at("images_dir");
  m.units = string_at("units");
  if (m.units != "metres" && m.units != "unknown") {
    fail_key(path, text, {"units"}, "units must be \"metres\" or \"unknown\", not \"" + m.units + "\"");
  }
  if (const auto scale = j.find("scale"); scale != j.end()) {
    if (!scale->is_number() || !(scale->get<double>() > 0) || !std::isfinite(scale->get<double>())) {
      fail_key(path, text, {"scale"}, "'scale' must be a positive finite number");
    }
    m.scale = scale->get<double>();
  }

  const nlohmann::json& offset = require("frame_offset");
  if (!offset.is_array() || offset.size() != 3) {
    fail_key(path, text, {"frame_offset"}, "'frame_offset' must be an array of 3 numbers");
  }
  for (int i = 0; i < 3; ++i) {
    const nlohmann::json& v = offset[static_cast<std::size_t>(i)];
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      fail_key(path, text, {"frame_offset"}, "'frame_offset' must be an array of 3 finite numbers");
    }
    m.frame_offset[i] = v.get<double>();
  }

  const nlohmann::json& counts = require("counts");
  if (!counts.is_object()) fail_key(path, text, {"counts"}, "'counts' must be an object");
  auto count_at = [&](const char* key) -> std::uint64_t {
    const auto it = counts.find(key);
    if (it == counts.end()) {
      fail_key(path, text, {"counts"}, std::string("'counts' has no '") + key + "'");
    }
    if (!it->is_number_unsigned()) {
      fail_key(path, text, {"counts", key},
               std::string("'counts.") + key + "' must be a non-negative integer");
    }
    return it->get<std::uint64_t>();
  };
  m.counts.cameras = count_at("cameras");
  m.counts.images = count_at("images");
  m.counts.train = count_at("train");
  m.counts.test = count_at("test");
  m.counts.points = count_at("points");
  m.counts.observations = count_at("observations");

  const nlohmann::json& skipped = require("skipped");
  if (!skipped.is_object()) fail_key(path, text, {"skipped"}, "'skipped' must be an object");
  for (const auto& [reason, v] : skipped.items()) {
    if (!v.is_number_unsigned()) {
      fail_key(path, text, {"skipped", reason.c_str()},
               "'skipped' value for '" + reason + "' must be a non-negative integer");
    }
    m.skipped[reason] = v.get<std::uint64_t>();
  }
  const auto notes = j.find("notes");
  if (notes != j.end()) {
    if (!notes->is_object()) fail_key(path, text, {"notes"}, "'notes' must be an object");
    for (const auto& [key, v] : notes->items()) {
      m.notes[key] = v.is_string() ? v.get<std::string>() : v.dump();
    }
  }
  if (const auto t = j.find("accuracy_threshold"); t != j.end()) {
    auto positive = [&](const char* key) {
      const auto v = t->is_object() ? t->find(key) : t->end();
      if (v == t->end() || !v->is_number() || !(v->get<double>() > 0) || !std::isfinite(v->get<double>())) {
        fail_key(path, text, {"accuracy_threshold"},
                 std::string("'accuracy_threshold' must be an object with a positive number '") + key + "'");
      }
      return v->get<double>();
    };
    m.accuracy_threshold = AccuracyThreshold{positive("position_m"), positive("rotation_deg")};
  }
  if (j.contains("keys_dir")) m.keys_dir = string_at("keys_dir");
  return m;
}

Dataset read_dataset(const fs::path& dir) {
  Dataset ds;
  ds.dir = dir;
  const fs::path meta_path = dir / "metadata.json";
  if (!fs::is_regular_file(meta_path)) {
    throw FormatError(meta_path.string(),
                      "missing: " + dir.string() + " is not a geomloss dataset directory");
  }
  ds.metadata = read_dataset_metadata(meta_path);
  const fs::path model = dir / "model";
  if (!fs::is_directory(model)) throw FormatError(model.string(), "missing model folder");
  ds.scene = read_colmap_model(model);
  const std::string images_file =
      ds.scene.source.images.path.empty() ? (model / "images.bin").string() : ds.scene.source.images.path;
  const auto by_name = index_names(ds.scene, images_file);

  std::unordered_map<image_t, std::pair<std::string, std::uint64_t>> listed;  // id -> list, line
  auto resolve = [&](const char* file, std::vector<image_t>* ids) {
    const fs::path path = dir / file;
    const Lines lines = read_list(path);
    for (std::size_t i = 0; i < lines.names.size(); ++i) {
      const std::string& name = lines.names[i];
      const std::uint64_t line = lines.line_numbers[i];
      const auto it = by_name.find(name);
      if (it == by_name.end()) {
        throw FormatError(path.string(), FormatError::Where::kLine, line,
                          "image '" + name + "' is not in the model (" + model.string() + ")");
      }
      const auto [prev, inserted] = listed.emplace(it->second, std::make_pair(std::string(file), line));
      if (!inserted) {
        const std::string where = prev->second.first == file
                                      ? "line " + std::to_string(prev->second.second)
                                      : prev->second.first + " line " + std::to_string(prev->second.second);
        throw FormatError(path.string(), FormatError::Where::kLine, line,
                          "image '" + name + "' is already listed (" + where + ")");
      }
      ids->push_back(it->second);
    }
  };
  resolve("train.txt", &ds.train);
  resolve("test.txt", &ds.test);

  const std::string meta = meta_path.string();
  const std::string text = read_text_file(meta_path);
  auto check = [&](const char* key, std::uint64_t stated, std::uint64_t actual, const char* what) {
    if (stated != actual) {
      fail_key(meta, text, {"counts", key},
               std::string("counts.") + key + " is " + std::to_string(stated) + ", but " + what +
                   " holds " + std::to_string(actual) + " (the metadata is stale)");
    }
  };
  const DatasetCounts& c = ds.metadata.counts;
  check("cameras", c.cameras, ds.scene.cameras.size(), "model/");
  check("images", c.images, ds.scene.images.size(), "model/");
  check("points", c.points, ds.scene.points3D.size(), "model/");
  check("observations", c.observations, ds.scene.num_observations(), "model/");
  check("train", c.train, ds.train.size(), "train.txt");
  check("test", c.test, ds.test.size(), "test.txt");
  return ds;
}

}  // namespace geomloss::datasets
