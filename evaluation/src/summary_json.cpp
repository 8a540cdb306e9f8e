// The summary's keys in summary.json, and the checks of the caller's info (results.h).
#include <algorithm>

#include "numbers.h"
#include <cmath>
#include <limits>
#include <string>

#include "geomloss/evaluation/results.h"
#include "geomloss/sfm/errors.h"
#include "summary_json.h"

namespace geomloss::evaluation {

namespace {

// JSON has no infinity: +inf is written as the string "inf" (the contract).
nlohmann::json number_or_inf(double v) {
  if (std::isinf(v) && v > 0) return "inf";
  return v;
}

// NaN (not available) as null.
nlohmann::json number_inf_or_null(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : number_or_inf(v); }

using detail::kNaN;

}  // namespace

const std::vector<std::string>& known_methods() {
  static const std::vector<std::string> methods = {
      "beta", "sigma", "reprojection", "sigma+reprojection", "weighted-reprojection", "baseline", "mean-pose",
      "retrieval"};
  return methods;
}

const std::vector<std::string>& trained_methods() {
  static const std::vector<std::string> methods = {"beta", "sigma", "reprojection", "sigma+reprojection",
                                                   "weighted-reprojection"};
  return methods;
}

bool is_trained_method(const std::string& method) {
  const auto& m = trained_methods();
  return std::find(m.begin(), m.end(), method) != m.end();
}

double json_number_or_inf(const nlohmann::json& object, const std::string& key,
                          const std::string& path) {
  const auto it = object.find(key);
  if (it == object.end()) throw sfm::FormatError(path, "missing key '" + key + "'");
  if (it->is_number()) return it->get<double>();
  if (it->is_string() && it->get<std::string>() == "inf") {
    return std::numeric_limits<double>::infinity();
  }
  throw sfm::FormatError(path, "key '" + key + "' is " + it->dump() +
                                   ": expected a number or the string \"inf\"");
}

nlohmann::json summary_to_json(const EvalSummary& s) {
  nlohmann::json j;
  j["geomloss_eval"] = kEvalDirVersion;
  j["count"] = s.count;
  j["failed"] = s.failed;
  j["median_position_m"] = number_or_inf(s.median_position_m);
  j["mean_position_m"] = number_or_inf(s.mean_position_m);
  j["median_rotation_deg"] = number_or_inf(s.median_rotation_deg);
  j["mean_rotation_deg"] = number_or_inf(s.mean_rotation_deg);
  nlohmann::json accuracy = nlohmann::json::array();
  for (const auto& [t, fraction] : s.accuracy) {
    accuracy.push_back({{"position_m", t.position_m},
                        {"rotation_deg", t.rotation_deg},
                        {"fraction", fraction}});
  }
  j["accuracy"] = accuracy;
  j["images_per_s"] = number_or_inf(s.images_per_s);
  j["reprojection_images"] = s.reprojection_images;
  j["reprojection_failed"] = s.reprojection_failed;
  j["median_reprojection_px"] = number_inf_or_null(s.median_reprojection_px);
  j["mean_reprojection_px"] = number_inf_or_null(s.mean_reprojection_px);
  j["points_in_view"] = number_inf_or_null(s.points_in_view);
  j["correlation_right_yaw"] = number_inf_or_null(s.correlation_right_yaw);
  j["correlation_down_pitch"] = number_inf_or_null(s.correlation_down_pitch);
  return j;
}

EvalSummary summary_from_json(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) throw sfm::FormatError(path, "expected a JSON object");
  auto count = [&](const char* key) -> std::size_t {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_number_unsigned()) {
      throw sfm::FormatError(path, std::string("key '") + key +
                                       "': expected a non-negative integer");
    }
    return it->get<std::size_t>();
  };
  EvalSummary s;
  s.count = count("count");
  s.failed = count("failed");
  if (s.failed > s.count) {
    throw sfm::FormatError(path, "'failed' (" + std::to_string(s.failed) +
                                     ") is larger than 'count' (" + std::to_string(s.count) + ")");
  }
  s.median_position_m = json_number_or_inf(j, "median_position_m", path);
  s.mean_position_m = json_number_or_inf(j, "mean_position_m", path);
  s.median_rotation_deg = json_number_or_inf(j, "median_rotation_deg", path);
  s.mean_rotation_deg = json_number_or_inf(j, "mean_rotation_deg", path);
  s.images_per_s = json_number_or_inf(j, "images_per_s", path);
  const auto acc = j.find("accuracy");
  if (acc == j.end() || !acc->is_array()) {
    throw sfm::FormatError(path, "key 'accuracy': expected an array");
  }
  for (std::size_t i = 0; i < acc->size(); ++i) {
    const nlohmann::json& e = (*acc)[i];
    const std::string where = "accuracy[" + std::to_string(i) + "]";
    if (!e.is_object()) throw sfm::FormatError(path, where + ": expected an object");
    Threshold t{};
    double fraction = 0;
    const std::pair<const char*, double*> fields[] = {
        {"position_m", &t.position_m}, {"rotation_deg", &t.rotation_deg}, {"fraction", &fraction}};
    for (const auto& [key, out] : fields) {
      const auto it = e.find(key);
      if (it == e.end() || !it->is_number()) {
        throw sfm::FormatError(path, where + ": key '" + key + "': expected a number");
      }
      *out = it->get<double>();
    }
    if (!(fraction >= 0 && fraction <= 1)) {
      throw sfm::FormatError(path, where + ": fraction " + std::to_string(fraction) +
                                       " is not in [0, 1]");
    }
    s.accuracy.emplace_back(t, fraction);
  }
  // Version 2's keys; a version-1 file has none of them (not available).
  const auto version = j.find("geomloss_eval");
  const bool version2 = version != j.end() && version->is_number_integer() && version->get<int>() >= 2;
  if (version2 && !j.contains("reprojection_images")) {
    throw sfm::FormatError(path, "missing key 'reprojection_images' (a version-2 summary has the reprojection error)");
  }
  if (j.contains("reprojection_images")) {
    s.reprojection_images = count("reprojection_images");
    s.reprojection_failed = count("reprojection_failed");
    const auto optional_number = [&](const char* key) {
      const auto it = j.find(key);
      return it != j.end() && it->is_null() ? kNaN : json_number_or_inf(j, key, path);
    };
    s.median_reprojection_px = optional_number("median_reprojection_px");
    s.mean_reprojection_px = optional_number("mean_reprojection_px");
    s.points_in_view = optional_number("points_in_view");
    s.correlation_right_yaw = optional_number("correlation_right_yaw");
    s.correlation_down_pitch = optional_number("correlation_down_pitch");
    if (s.reprojection_failed > s.reprojection_images || s.reprojection_images > s.count) {
      throw sfm::FormatError(path, "'reprojection_failed' <= 'reprojection_images' <= 'count' does not hold");
    }
  }
  return s;
}

namespace detail {

std::string info_problem(const nlohmann::json& info) {
  if (!info.is_object()) return "info must be a JSON object, not " + info.dump();
  for (const char* key : {"method", "method_label", "scene", "split"}) {
    const auto it = info.find(key);
    if (it == info.end() || !it->is_string()) {
      return std::string("key '") + key + "' must be a string";
    }
  }
  const std::string method = info["method"].get<std::string>();
  bool known = false;
  std::string list;
  for (const std::string& m : known_methods()) {
    known = known || m == method;
    list += (list.empty() ? "" : ", ") + m;
  }
  if (!known) return "method '" + method + "' is not one of " + list;
  const auto converged = info.find("converged");
  if (converged == info.end() || !converged->is_boolean()) {
    return "key 'converged' must be true or false";
  }
  const auto settings = info.find("settings");
  if (settings == info.end() || !settings->is_object()) {
    return "key 'settings' must be an object (the run's settings)";
  }
  return {};
}

}  // namespace detail

}  // namespace geomloss::evaluation
