// The paper's numbers from evaluation/data/paper_results.json (paper_results.h).
#include "geomloss/evaluation/paper_results.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "geomloss/sfm/errors.h"
#include "geomloss/util/data_files.h"

namespace geomloss::evaluation {

namespace {

constexpr int kPaperResultsVersion = 2;

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string string_field(const nlohmann::json& object, const char* key, const std::string& path,
                         const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string() || it->get<std::string>().empty()) {
    throw sfm::FormatError(path, where + ": key '" + key + "': expected a non-empty string");
  }
  return it->get<std::string>();
}

double number_field(const nlohmann::json& object, const char* key, const std::string& path,
                    const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
    throw sfm::FormatError(path, where + ": key '" + key + "': expected a finite number");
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
  static const std::set<std::string> keys = {"table", "row",       "column", "scene", "method",        "beta",
                                             "quantity", "threshold", "value", "text", "not_converged"};
  for (const auto& [key, value] : e.items()) {
    if (keys.count(key) == 0) {
      throw sfm::FormatError(path, where + ": unknown key '" + key +
                                       "' (an entry holds table, row, column, scene, method, beta, quantity, "
                                       "threshold and one of value, not_converged, text)");
    }
  }
  PaperEntry entry;
  entry.table = string_field(e, "table", path, where);
  entry.row = string_field(e, "row", path, where);
  entry.column = string_field(e, "column", path, where);
  entry.scene = string_field(e, "scene", path, where);
  entry.quantity = string_field(e, "quantity", path, where);
  const bool result = contains(paper_result_quantities(), entry.quantity);
  if (!result && !contains(paper_fact_quantities(), entry.quantity)) {
    std::string known;
    for (const auto* list : {&paper_result_quantities(), &paper_fact_quantities()}) {
      for (const std::string& q : *list) known += (known.empty() ? "" : ", ") + q;
    }
    throw sfm::FormatError(path, where + ": quantity '" + entry.quantity + "': expected one of " + known);
  }
  if (result) {
    entry.method = string_field(e, "method", path, where);
  } else if (e.contains("method")) {
    throw sfm::FormatError(path, where + ": quantity '" + entry.quantity +
                                     "' is a fact of the dataset or scene: it takes no \"method\"");
  }
  if (e.contains("beta")) {
    if (entry.method != "beta") throw sfm::FormatError(path, where + ": only a \"beta\" entry has a \"beta\"");
    entry.beta = number_field(e, "beta", path, where);
    if (!(*entry.beta > 0)) throw sfm::FormatError(path, where + ": key 'beta': expected a positive number");
  }
  if (entry.quantity == "accuracy") {
    if (!e.contains("threshold")) {
      throw sfm::FormatError(path, where + ": an accuracy entry needs its \"threshold\"");
    }
    entry.threshold = threshold_field(e["threshold"], path, where + ".threshold");
  } else if (e.contains("threshold")) {
    throw sfm::FormatError(path, where + ": only an accuracy entry has a \"threshold\"");
  }
  const auto nc = e.find("not_converged");
  if (nc != e.end()) {
    if (!nc->is_boolean() || !nc->get<bool>()) {
      throw sfm::FormatError(path, where + ": key 'not_converged': expected true (or leave it out)");
    }
    entry.not_converged = true;
  }
  if (e.contains("value")) entry.value = number_field(e, "value", path, where);
  if (e.contains("text")) entry.text = string_field(e, "text", path, where);
  const int given = (entry.value ? 1 : 0) + (entry.not_converged ? 1 : 0) + (entry.text ? 1 : 0);
  if (given != 1) {
    throw sfm::FormatError(path, where + ": expected exactly one of \"value\", \"not_converged\": true and "
                                         "\"text\"");
  }
  if ((entry.quantity == "spatial_extent") != entry.text.has_value()) {
    throw sfm::FormatError(path, where + ": a spatial_extent holds a \"text\", every other quantity a \"value\"");
  }
  if (entry.not_converged && !result) {
    throw sfm::FormatError(path, where + ": only a method's results can be \"not_converged\"");
  }
  if (entry.value) {
    const double v = *entry.value;
    if (entry.quantity == "accuracy" && !(v >= 0 && v <= 1)) {
      throw sfm::FormatError(path, where + ": an accuracy is a fraction in [0, 1], got " + std::to_string(v));
    }
    const bool count = entry.quantity == "scenes" || entry.quantity == "train_images" ||
                       entry.quantity == "test_images" || entry.quantity == "points_3d";
    if (count && !(v >= 0 && v == std::floor(v))) {
      throw sfm::FormatError(path, where + ": a count is a non-negative integer, got " + std::to_string(v));
    }
    if (!count && entry.quantity != "accuracy" && !(v >= 0)) {
      throw sfm::FormatError(path, where + ": expected a non-negative number, got " + std::to_string(v));
    }
  }
  return entry;
}

}  // namespace

const std::vector<std::string>& paper_result_quantities() {
  static const std::vector<std::string> q = {"median_position_m", "median_rotation_deg", "mean_position_m",
                                             "mean_rotation_deg", "accuracy"};
  return q;
}

const std::vector<std::string>& paper_fact_quantities() {
  static const std::vector<std::string> q = {"scenes",  "train_images", "test_images",   "points_3d",
                                             "area_m2", "volume_m3",    "spatial_extent"};
  return q;
}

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

std::optional<Threshold> PaperResults::accuracy_threshold(const std::string& scene) const {
  const std::string key = scene_key(scene);
  for (const PaperEntry& e : entries) {
    if (e.quantity == "accuracy" && e.threshold && scene_key(e.scene) == key) return e.threshold;
  }
  return std::nullopt;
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
                         j["geomloss_paper_results"] == kPaperResultsVersion;
  if (!versioned) {
    throw sfm::FormatError(path, "expected an object with \"geomloss_paper_results\": " +
                                     std::to_string(kPaperResultsVersion));
  }
  for (const auto& [key, value] : j.items()) {
    if (key != "geomloss_paper_results" && key != "paper" && key != "entries") {
      throw sfm::FormatError(path, "top level: unknown key '" + key + "' (expected geomloss_paper_results, paper, "
                                                                      "entries)");
    }
  }
  PaperResults paper;
  paper.paper = string_field(j, "paper", path, "top level");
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
