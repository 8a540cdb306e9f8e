// EVAL_DIR/per_image.csv, summary.json and predicted_images.txt (results.h).
#include <algorithm>

#include "numbers.h"
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include <fmt/format.h>

#include "csv.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/visibility.h"
#include "geomloss/evaluation/error_directions.h"
#include "geomloss/evaluation/results.h"
#include "geomloss/quaternion.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/text_io.h"
#include "geomloss/util/text_files.h"
#include "summary_json.h"

namespace geomloss::evaluation {

namespace fs = std::filesystem;

namespace {

using detail::kInf;

std::string g9(double v) { return fmt::format("{:.9g}", v); }

std::vector<std::string> extra_column_names(const std::vector<PoseResult>& results) {
  std::vector<std::string> names;
  for (const auto& [name, value] : results.front().extra_columns) names.push_back(name);
  std::set<std::string> seen;
  for (const std::string& name : names) {
    const bool plain = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    });
    if (!plain) {
      throw std::invalid_argument("extra column name '" + name +
                                  "': expected letters, digits and '_' only");
    }
    const auto& standard = per_image_columns();
    if (std::find(standard.begin(), standard.end(), name) != standard.end() ||
        !seen.insert(name).second) {
      throw std::invalid_argument("extra column name '" + name + "' is used twice");
    }
  }
  for (const PoseResult& r : results) {
    bool same = r.extra_columns.size() == names.size();
    for (std::size_t i = 0; same && i < names.size(); ++i) {
      same = r.extra_columns[i].first == names[i];
    }
    if (!same) {
      throw std::invalid_argument("image '" + r.image +
                                  "': its extra columns differ from the first result's");
    }
  }
  return names;
}

std::string per_image_csv(const std::vector<PoseResult>& results,
                          const std::vector<std::string>& extras) {
  std::vector<std::string> header = per_image_columns();
  header.insert(header.end(), extras.begin(), extras.end());
  std::string csv = detail::csv_line(header);
  for (const PoseResult& r : results) {
    std::vector<std::string> row{r.image};
    for (int i = 0; i < 3; ++i) row.push_back(r.localized ? g9(r.predicted_centre[i]) : "");
    for (int i = 0; i < 4; ++i) row.push_back(r.localized ? g9(r.predicted_q[i]) : "");
    for (int i = 0; i < 3; ++i) row.push_back(g9(r.label_centre[i]));
    for (int i = 0; i < 4; ++i) row.push_back(g9(r.label_q[i]));
    row.push_back(g9(position_error_m(r)));
    row.push_back(g9(rotation_error_deg(r)));
    row.push_back(g9(r.inference_ms));
    const ReprojectionError& e = r.reprojection;
    row.push_back(e.available() ? g9(e.mean_px) : "n/a");
    row.push_back(e.available() ? g9(e.median_px) : "n/a");
    row.push_back(std::to_string(e.visible));
    row.push_back(std::to_string(e.in_view));
    const ErrorDirections d = error_directions(r);
    for (int i = 0; i < 3; ++i) row.push_back(r.localized ? g9(d.position[i]) : "");
    for (int i = 0; i < 3; ++i) row.push_back(r.localized ? g9(d.rotation_deg[i]) : "");
    for (const auto& [name, value] : r.extra_columns) row.push_back(g9(value));
    csv += detail::csv_line(row);
  }
  return csv;
}

// ---- reading ----

struct CsvRowReader {
  std::string path;
  std::uint64_t line;
  const std::vector<std::string>& fields;

  [[noreturn]] void fail(const std::string& what) const {
    throw sfm::FormatError(path, sfm::FormatError::Where::kLine, line, what);
  }
  double number(std::size_t i, bool allow_inf = false) const {
    const std::string& text = fields[i];
    if (allow_inf && text == "inf") return kInf;
    double v = 0;
    if (!sfm::parse_finite_double(text, &v)) {
      fail(fmt::format("column {} ({}) '{}': expected a finite number{}", i + 1,
                       column_name(i), text, allow_inf ? " or inf" : ""));
    }
    return v;
  }
  std::string column_name(std::size_t i) const {
    const auto& standard = per_image_columns();
    return i < standard.size() ? standard[i] : "extra column";
  }
};

std::uint64_t line_of_byte(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<std::uint64_t>(std::count(text.begin(), text.begin() + byte, '\n'));
}

std::string read_whole_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sfm::FormatError(path.string(), "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_summary_json(const fs::path& path) {
  const std::string text = read_whole_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw sfm::FormatError(path.string(), sfm::FormatError::Where::kLine,
                           line_of_byte(text, e.byte == 0 ? 0 : e.byte - 1),
                           std::string("JSON syntax: ") + e.what());
  }
  if (!j.is_object()) throw sfm::FormatError(path.string(), "expected a JSON object");
  const auto version = j.find("geomloss_eval");
  if (version == j.end() || !version->is_number_integer() || version->get<int>() < 1 ||
      version->get<int>() > kEvalDirVersion) {
    throw sfm::FormatError(path.string(), "expected \"geomloss_eval\": 1 to " + std::to_string(kEvalDirVersion));
  }
  summary_from_json(j, path.string());  // checks the computed keys
  const std::string problem = detail::info_problem(j);
  if (!problem.empty()) throw sfm::FormatError(path.string(), problem);
  return j;
}

constexpr std::size_t kVersion1Columns = 18;  // up to inference_ms

// Columns 19-28 of a version-2 row: the reprojection error and the error directions, checked
// against each other and against the poses.
void parse_reprojection_and_directions(const CsvRowReader& row, PoseResult& r) {
  const auto count = [&](std::size_t i) -> std::size_t {
    const std::string& text = row.fields[i];
    std::size_t value = 0;
    const bool digits = !text.empty() && text.size() <= 18 &&
                        std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) row.fail(fmt::format("column {} ({}) '{}': expected a count", i + 1, row.column_name(i), text));
    for (char c : text) value = 10 * value + static_cast<std::size_t>(c - '0');
    return value;
  };
  ReprojectionError& e = r.reprojection;
  e.visible = count(20);
  e.in_view = count(21);
  if (e.visible == 0) {
    if (row.fields[18] != "n/a" || row.fields[19] != "n/a" || e.in_view != 0) {
      row.fail("an image with no observed point (points_visible 0) has reprojection errors n/a and points_in_view 0");
    }
  } else {
    e.mean_px = row.number(18, true);
    e.median_px = row.number(19, true);
    const bool failed = e.in_view == 0;
    if (e.in_view > e.visible || e.mean_px < 0 || e.median_px < 0 ||
        failed != (std::isinf(e.mean_px) && std::isinf(e.median_px)) || (!r.localized && !failed)) {
      row.fail("the reprojection columns disagree: points_in_view must be at most points_visible, the errors "
               "non-negative, and both inf exactly when no point is in view (always for a failed image)");
    }
  }
  const ErrorDirections expected = error_directions(r);
  for (std::size_t i = 0; i < 6; ++i) {
    const std::size_t column = 22 + i;
    if (!r.localized) {
      if (!row.fields[column].empty()) row.fail(fmt::format("column {} ({}): expected empty for a failed image", column + 1, row.column_name(column)));
      continue;
    }
    const double value = row.number(column);
    const double want = i < 3 ? expected.position[static_cast<int>(i)] : expected.rotation_deg[static_cast<int>(i - 3)];
    const double tolerance = i < 3 ? 1e-7 * (1 + r.label_centre.cwiseAbs().maxCoeff() +
                                             r.predicted_centre.cwiseAbs().maxCoeff())
                                   : 1e-5;
    if (!(std::abs(value - want) <= tolerance)) {
      row.fail(fmt::format("column {} ({}) {} disagrees with the poses on the line ({})", column + 1,
                           row.column_name(column), row.fields[column], g9(want)));
    }
  }
}

PoseResult parse_row(const CsvRowReader& row, const std::vector<std::string>& extras, std::size_t standard) {
  PoseResult r;
  r.image = row.fields[0];
  if (r.image.empty()) row.fail("column 1 (image): empty image name");
  std::size_t empty_predictions = 0;
  for (std::size_t i = 1; i <= 7; ++i) empty_predictions += row.fields[i].empty() ? 1 : 0;
  if (empty_predictions != 0 && empty_predictions != 7) {
    row.fail("the predicted pose (columns 2-8) must be all numbers or all empty (failed image)");
  }
  r.localized = empty_predictions == 0;
  if (r.localized) {
    for (int i = 0; i < 3; ++i) r.predicted_centre[i] = row.number(1 + i);
    for (int i = 0; i < 4; ++i) r.predicted_q[i] = row.number(4 + i);
    if (!is_usable_quaternion(r.predicted_q.data())) row.fail("the predicted quaternion is zero (or cannot be normalised)");
  }
  for (int i = 0; i < 3; ++i) r.label_centre[i] = row.number(8 + i);
  for (int i = 0; i < 4; ++i) r.label_q[i] = row.number(11 + i);
  if (!is_usable_quaternion(r.label_q.data())) row.fail("the label quaternion is zero (or cannot be normalised)");
  const double position = row.number(15, true);
  const double rotation = row.number(16, true);
  r.inference_ms = row.number(17);
  for (std::size_t i = 0; i < extras.size(); ++i) {
    r.extra_columns.emplace_back(extras[i], row.number(standard + i));
  }
  // The error columns must be those of the poses (a hand-edited file is caught here). The
  // tolerances allow for the 9 significant digits the poses are written with.
  const double expected_position = position_error_m(r);
  const double expected_rotation = rotation_error_deg(r);
  const double scale = 1 + std::max(r.label_centre.cwiseAbs().maxCoeff(),
                                    r.localized ? r.predicted_centre.cwiseAbs().maxCoeff() : 0);
  const bool position_ok = std::isinf(expected_position)
                               ? std::isinf(position)
                               : std::abs(position - expected_position) <= 1e-7 * scale;
  const bool rotation_ok = std::isinf(expected_rotation)
                               ? std::isinf(rotation)
                               : std::abs(rotation - expected_rotation) <= 1e-5;
  if (!position_ok || !rotation_ok) {
    row.fail(fmt::format("position_error_m {} / rotation_error_deg {} disagree with the poses "
                         "on the line ({} / {})",
                         row.fields[15], row.fields[16], g9(expected_position),
                         g9(expected_rotation)));
  }
  if (standard > kVersion1Columns) parse_reprojection_and_directions(row, r);
  return r;
}

// `version` is summary.json's: a version-1 file has the first 18 standard columns.
std::vector<PoseResult> read_per_image_csv(const fs::path& path, int version) {
  const std::vector<std::string> standard(
      per_image_columns().begin(),
      per_image_columns().begin() +
          static_cast<std::ptrdiff_t>(version == 1 ? kVersion1Columns : per_image_columns().size()));
  std::vector<std::string> extras;
  std::vector<PoseResult> results;
  std::set<std::string> names;
  const std::uint64_t line_number = detail::for_each_csv_row(path, [&](std::uint64_t line_number,
                                                                      const std::vector<std::string>& fields) {
    if (line_number == 1) {
      const bool prefix = fields.size() >= standard.size() &&
                          std::equal(standard.begin(), standard.end(), fields.begin());
      if (!prefix) {
        throw sfm::FormatError(path.string(), sfm::FormatError::Where::kLine, 1,
                               "expected the header " + detail::csv_line(standard).substr(
                                   0, detail::csv_line(standard).size() - 1) +
                                   "[,extra columns]");
      }
      extras.assign(fields.begin() + static_cast<std::ptrdiff_t>(standard.size()), fields.end());
      return;
    }
    const std::size_t expected = standard.size() + extras.size();
    if (fields.size() != expected) {
      throw sfm::FormatError(path.string(), sfm::FormatError::Where::kLine, line_number,
                             fmt::format("{} fields, expected {} (as the header)", fields.size(),
                                         expected));
    }
    const CsvRowReader row{path.string(), line_number, fields};
    results.push_back(parse_row(row, extras, standard.size()));
    if (!names.insert(results.back().image).second) {
      row.fail("image '" + results.back().image + "' is listed twice");
    }
  });
  if (line_number == 0) throw sfm::FormatError(path.string(), "empty file: expected a header");
  return results;
}

}  // namespace

const std::vector<std::string>& per_image_columns() {
  static const std::vector<std::string> columns = {
      "image",    "pred_x",   "pred_y",   "pred_z",   "pred_qw",          "pred_qx",
      "pred_qy",  "pred_qz",  "label_x",  "label_y",  "label_z",          "label_qw",
      "label_qx", "label_qy", "label_qz", "position_error_m", "rotation_error_deg",
      "inference_ms",
      // version 2: the reprojection error (reprojection_error.h) and the error directions
      // (error_directions.h)
      "reprojection_mean_px", "reprojection_median_px", "points_visible", "points_in_view",
      "right_m", "down_m", "forward_m", "pitch_deg", "yaw_deg", "roll_deg"};
  return columns;
}

nlohmann::json EvalInfo::to_json() const {
  nlohmann::json j = {{"method", method}, {"method_label", method_label}, {"scene", scene},
                      {"split", split},   {"converged", converged},       {"settings", settings}};
  if (!dataset_fingerprint.empty()) j["dataset_fingerprint"] = dataset_fingerprint;
  if (!units.empty()) j["units"] = units;
  return j;
}

EvalInfo EvalInfo::from_json(const nlohmann::json& summary, const std::string& path) {
  const std::string problem = detail::info_problem(summary);
  if (!problem.empty()) throw sfm::FormatError(path, problem);
  EvalInfo info;
  info.method = summary["method"].get<std::string>();
  info.method_label = summary["method_label"].get<std::string>();
  info.scene = summary["scene"].get<std::string>();
  info.split = summary["split"].get<std::string>();
  info.converged = summary["converged"].get<bool>();
  info.settings = summary["settings"];
  if (const auto f = summary.find("dataset_fingerprint"); f != summary.end()) {
    if (!f->is_string()) throw sfm::FormatError(path, "key 'dataset_fingerprint' must be a string");
    info.dataset_fingerprint = f->get<std::string>();
  }
  if (const auto u = summary.find("units"); u != summary.end()) {
    if (!u->is_string() || (*u != "metres" && *u != "unknown")) {
      throw sfm::FormatError(path, "key 'units' must be \"metres\" or \"unknown\"");
    }
    info.units = u->get<std::string>();
  }
  return info;
}

std::vector<PoseResult> results_against_labels(const datasets::Dataset& dataset,
                                               const std::vector<Prediction>& predictions) {
  std::unordered_map<std::string, sfm::image_t> id_of_name;
  for (const auto& [id, image] : dataset.scene.images) id_of_name.emplace(image.name, id);
  std::set<sfm::image_t> seen;
  std::vector<sfm::image_t> ids;
  for (const Prediction& p : predictions) {
    const auto it = id_of_name.find(p.image);
    if (it == id_of_name.end()) {
      throw std::invalid_argument("image '" + p.image + "' is not in the dataset " + dataset.dir.string());
    }
    if (!seen.insert(it->second).second) throw std::invalid_argument("image '" + p.image + "' is listed twice");
    ids.push_back(it->second);
  }
  // Every point each image observes, in the original frame (no subsampling).
  const std::vector<datasets::ImageVisibility> visible =
      ids.empty() ? std::vector<datasets::ImageVisibility>{} : datasets::compute_visibility(dataset.scene, ids);
  std::vector<PoseResult> results;
  results.reserve(predictions.size());
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    const Prediction& p = predictions[k];
    const sfm::Image& image = dataset.scene.images.at(ids[k]);
    PoseResult r;
    r.image = p.image;
    r.localized = p.localized;
    r.predicted_centre = p.centre;
    r.predicted_q = p.q;
    r.label_centre = image.centre();
    r.label_q = Eigen::Vector4d(image.q[0], image.q[1], image.q[2], image.q[3]);
    r.inference_ms = p.inference_ms;
    r.extra_columns = p.extra_columns;
    const bool usable = !r.localized || (r.predicted_centre.allFinite() && r.predicted_q.allFinite() &&
                                         is_usable_quaternion(r.predicted_q.data()));
    if (usable) {  // summarize() reports an unusable pose with its own message
      r.reprojection = reprojection_error(visible[k].xyz, visible[k].intrinsics, r.localized, r.predicted_centre,
                                          r.predicted_q, r.label_centre, r.label_q);
    }
    results.push_back(std::move(r));
  }
  return results;
}

std::vector<PoseResult> write_eval_dir(const fs::path& eval_dir, const datasets::Dataset& dataset,
                    const std::vector<Prediction>& predictions, const EvalInfo& info,
                    double images_per_s) {
  // Every evaluation records the data it was evaluated on, so a table never mixes datasets.
  const std::string fingerprint = datasets::dataset_fingerprint(dataset);
  if (!info.dataset_fingerprint.empty() && info.dataset_fingerprint != fingerprint) {
    throw std::invalid_argument("write_eval_dir: the evaluation's dataset_fingerprint " + info.dataset_fingerprint +
                                " is not that of the dataset " + dataset.dir.string() + " (" + fingerprint + ")");
  }
  EvalInfo recorded = info;
  recorded.dataset_fingerprint = fingerprint;
  recorded.units = dataset.metadata.units;
  const nlohmann::json info_json = recorded.to_json();
  const std::string problem = detail::info_problem(info_json);
  if (!problem.empty()) throw std::invalid_argument("write_eval_dir: " + problem);
  std::vector<PoseResult> results;
  try {
    results = results_against_labels(dataset, predictions);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("write_eval_dir: ") + e.what());
  }
  // The default thresholds and the dataset's own (docs/evaluation.md).
  std::vector<Threshold> thresholds = default_thresholds();
  const std::optional<Threshold>& own = dataset.metadata.accuracy_threshold;
  if (own && std::none_of(thresholds.begin(), thresholds.end(), [&](const Threshold& t) {
        return t.position_m == own->position_m && t.rotation_deg == own->rotation_deg;
      })) {
    thresholds.push_back(*own);
  }
  EvalSummary summary = summarize(results, thresholds);  // also checks the poses are finite
  summary.images_per_s = images_per_s;
  nlohmann::json summary_json = summary_to_json(summary);
  summary_json["accuracy_threshold"] =
      own ? nlohmann::json{{"position_m", own->position_m}, {"rotation_deg", own->rotation_deg}} : nlohmann::json(nullptr);
  for (const auto& [key, value] : info_json.items()) summary_json[key] = value;
  const std::vector<std::string> extras = extra_column_names(results);

  std::unordered_map<std::string, sfm::image_t> id_of_name;
  for (const auto& [id, image] : dataset.scene.images) id_of_name.emplace(image.name, id);
  sfm::Scene predicted;
  for (const PoseResult& r : results) {
    if (!r.localized) continue;
    const sfm::Image& source = dataset.scene.images.at(id_of_name.at(r.image));
    sfm::Image image;
    image.id = source.id;
    image.name = source.name;
    image.camera_id = source.camera_id;
    const Eigen::Vector4d q = r.predicted_q.normalized();
    image.q = {q[0], q[1], q[2], q[3]};
    image.set_centre(r.predicted_centre);
    predicted.images.emplace(image.id, std::move(image));
  }

  fs::create_directories(eval_dir);
  util::write_text(eval_dir / "per_image.csv", per_image_csv(results, extras));
  util::write_text(eval_dir / "summary.json", summary_json.dump(2) + "\n");
  std::ostringstream images_txt;
  const fs::path images_path = eval_dir / "predicted_images.txt";
  sfm::write_colmap_images_text(predicted, images_txt, images_path.string());
  util::write_text(images_path, images_txt.str());
  return results;
}

EvalRecord read_eval_dir(const fs::path& eval_dir) {
  EvalRecord record;
  const fs::path summary_path = eval_dir / "summary.json";
  const fs::path csv_path = eval_dir / "per_image.csv";
  record.summary = read_summary_json(summary_path);
  record.info = EvalInfo::from_json(record.summary, summary_path.string());
  record.results = read_per_image_csv(csv_path, record.summary["geomloss_eval"].get<int>());
  const std::size_t count = record.summary["count"].get<std::size_t>();
  const std::size_t failed = record.summary["failed"].get<std::size_t>();
  const std::size_t csv_failed = static_cast<std::size_t>(
      std::count_if(record.results.begin(), record.results.end(),
                    [](const PoseResult& r) { return !r.localized; }));
  if (record.results.size() != count || csv_failed != failed) {
    throw sfm::FormatError(
        csv_path.string(),
        fmt::format("{} rows ({} failed), but {} says count {} (failed {})",
                    record.results.size(), csv_failed, summary_path.string(), count, failed));
  }
  return record;
}

}  // namespace geomloss::evaluation
