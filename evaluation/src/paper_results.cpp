// The paper's numbers from evaluation/data/paper_results.json (paper_results.h).
#include "geomloss/evaluation/paper_results.h"

#include <cctype>
#include <fstream>
#include <sstream>

#include "geomloss/sfm/errors.h"
#include "geomloss/util/data_files.h"

namespace geomloss::evaluation {

namespace {

std::string string_field(const nlohmann::json& object, const char* key, const std::string& path,
                         const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string()) {
    throw sfm::FormatError(path, where + ": key '" + key + "': expected a string");
  }
  return it->get<std::string>();
}

double number_field(const nlohmann::json& object, const char* key, const std::string& path,
                    const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number()) {
    throw sfm::FormatError(path, where + ": key '" + key + "': expected a number");
  }
  return it->get<double>();
}

Threshold threshold_field(const nlohmann::json& object, const std::string& path,
                          const std::string& where) {
  if (!object.is_object()) throw sfm::FormatError(path, where + ": expected an object");
  return {number_field(object, "position_m", path, where),
          number_field(object, "rotation_deg", path, where)};
}

PaperEntry parse_entry(const nlohmann::json& e, const std::string& path, const std::string& where) {
  if (!e.is_object()) throw sfm::FormatError(path, where + ": expected an object");
  PaperEntry entry;
  entry.table = string_field(e, "table", path, where);
  entry.row = string_field(e, "row", path, where);
  entry.column = string_field(e, "column", path, where);
  entry.scene = string_field(e, "scene", path, where);
  entry.method = string_field(e, "method", path, where);
  entry.quantity = string_field(e, "quantity", path, where);
  if (entry.quantity != "median_position_m" && entry.quantity != "median_rotation_deg" &&
      entry.quantity != "accuracy") {
    throw sfm::FormatError(path, where + ": quantity '" + entry.quantity +
                                     "': expected median_position_m, median_rotation_deg or "
                                     "accuracy");
  }
  if (e.contains("beta")) entry.beta = number_field(e, "beta", path, where);
  if (entry.method == "beta" && !entry.beta) {
    throw sfm::FormatError(path, where + ": a \"beta\" entry needs its \"beta\" value");
  }
  if (entry.quantity == "accuracy") {
    if (!e.contains("threshold")) {
      throw sfm::FormatError(path, where + ": an accuracy entry needs its \"threshold\"");
    }
    entry.threshold = threshold_field(e["threshold"], path, where + ".threshold");
  }
  const auto nc = e.find("not_converged");
  if (nc != e.end()) {
    if (!nc->is_boolean()) {
      throw sfm::FormatError(path, where + ": key 'not_converged': expected true or false");
    }
    entry.not_converged = nc->get<bool>();
  }
  if (e.contains("value")) entry.value = number_field(e, "value", path, where);
  if (entry.not_converged == entry.value.has_value()) {
    throw sfm::FormatError(path, where + ": expected exactly one of \"value\" and "
                                         "\"not_converged\": true");
  }
  return entry;
}

}  // namespace

std::string scene_key(const std::string& scene) {
  std::string key;
  for (char c : scene) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
  }
  return key;
}

const PaperEntry* PaperResults::find(const std::string& table, const std::string& scene,
                                     const std::string& method, std::optional<double> beta,
                                     const std::string& quantity,
                                     std::optional<Threshold> threshold) const {
  const std::string key = scene_key(scene);
  for (const PaperEntry& e : entries) {
    if (e.table != table || scene_key(e.scene) != key || e.method != method ||
        e.quantity != quantity) {
      continue;
    }
    if (method == "beta" && (!beta || !e.beta || *beta != *e.beta)) continue;
    if (quantity == "accuracy" &&
        (!threshold || !e.threshold || threshold->position_m != e.threshold->position_m ||
         threshold->rotation_deg != e.threshold->rotation_deg)) {
      continue;
    }
    return &e;
  }
  return nullptr;
}

PaperResults read_paper_results(const std::filesystem::path& file) {
  const std::string path = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw sfm::FormatError(path, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw sfm::FormatError(path, sfm::FormatError::Where::kByteOffset, e.byte,
                           std::string("JSON syntax: ") + e.what());
  }
  const bool versioned = j.is_object() && j.contains("geomloss_paper_results") &&
                         j["geomloss_paper_results"] == 1;
  if (!versioned) {
    throw sfm::FormatError(path, "expected an object with \"geomloss_paper_results\": 1");
  }
  PaperResults paper;
  paper.paper = string_field(j, "paper", path, "top level");
  paper.status = j.contains("status") ? string_field(j, "status", path, "top level") : "";
  if (j.contains("scene_thresholds")) {
    const nlohmann::json& t = j["scene_thresholds"];
    if (!t.is_object()) throw sfm::FormatError(path, "scene_thresholds: expected an object");
    for (const auto& [scene, value] : t.items()) {
      paper.scene_thresholds[scene_key(scene)] =
          threshold_field(value, path, "scene_thresholds." + scene);
    }
  }
  const auto entries = j.find("entries");
  if (entries == j.end() || !entries->is_array()) {
    throw sfm::FormatError(path, "key 'entries': expected an array");
  }
  for (std::size_t i = 0; i < entries->size(); ++i) {
    paper.entries.push_back(parse_entry((*entries)[i], path, "entries[" + std::to_string(i) + "]"));
  }
  return paper;
}

std::filesystem::path default_paper_results_path() { return util::data_file("paper_results.json"); }

}  // namespace geomloss::evaluation
