#include "geomloss/evaluation/predictions.h"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "csv.h"
#include "geomloss/datasets/splits.h"
#include "geomloss/quaternion.h"
#include "geomloss/sfm/colmap_io.h"
#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/text_io.h"
#include "geomloss/util/text_files.h"

namespace geomloss::evaluation {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kColumns = {"image", "x", "y", "z", "qw", "qx", "qy", "qz"};

bool is_images_txt(const fs::path& file) { return file.extension() == ".txt"; }

std::vector<Prediction> read_csv(const fs::path& file, std::vector<std::uint64_t>& lines) {
  const std::string path = file.string();
  bool timed = false;
  std::vector<Prediction> out;
  const std::uint64_t count = detail::for_each_csv_row(file, [&](std::uint64_t line, const std::vector<std::string>& f) {
    const auto fail = [&](const std::string& what) {
      throw sfm::FormatError(path, sfm::FormatError::Where::kLine, line, what);
    };
    if (line == 1) {
      std::vector<std::string> with_time = kColumns;
      with_time.push_back("inference_ms");
      timed = f == with_time;
      if (!timed && f != kColumns) fail("expected the header image,x,y,z,qw,qx,qy,qz[,inference_ms]");
      return;
    }
    if (f.size() == 1 && f[0].empty()) return;  // a blank line
    const std::size_t expected = kColumns.size() + (timed ? 1 : 0);
    if (f.size() != expected) fail(fmt::format("{} fields, expected {} (as the header)", f.size(), expected));
    const auto number = [&](std::size_t i) {
      double v = 0;
      if (!sfm::parse_finite_double(f[i], &v)) {
        fail(fmt::format("column {} ({}) '{}': expected a finite number", i + 1, i < kColumns.size() ? kColumns[i] : "inference_ms", f[i]));
      }
      return v;
    };
    Prediction p;
    p.image = f[0];
    if (p.image.empty()) fail("column 1 (image): empty image name");
    std::size_t empty = 0;
    for (std::size_t i = 1; i <= 7; ++i) empty += f[i].empty() ? 1 : 0;
    if (empty != 0 && empty != 7) fail("the pose (columns 2-8) must be all numbers or all empty (no pose)");
    p.localized = empty == 0;
    if (p.localized) {
      for (int i = 0; i < 3; ++i) p.centre[i] = number(1 + i);
      for (int i = 0; i < 4; ++i) p.q[i] = number(4 + i);
      if (!is_usable_quaternion(p.q.data())) fail("the quaternion is zero (or cannot be normalised)");
    }
    if (timed) p.inference_ms = number(8);
    out.push_back(std::move(p));
    lines.push_back(line);
  });
  if (count == 0) throw sfm::FormatError(path, "empty file: expected a header");
  return out;
}

std::vector<Prediction> read_images_txt(const fs::path& file, std::vector<std::uint64_t>& lines) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw sfm::FormatError(file.string(), "cannot open the file");
  sfm::Scene scene;
  sfm::read_colmap_images_text(in, file.string(), scene);
  // In file order (the reader keys images by id).
  std::vector<Prediction> out;
  for (const sfm::RecordSource& record : scene.source.images.records) {
    const sfm::Image& image = scene.images.at(static_cast<sfm::image_t>(record.id));
    Prediction p;
    p.image = image.name;
    p.centre = image.centre();
    p.q = Eigen::Vector4d(image.q[0], image.q[1], image.q[2], image.q[3]);
    out.push_back(std::move(p));
    lines.push_back(record.position);
  }
  return out;
}

}  // namespace

std::vector<Prediction> read_predictions(const fs::path& file, std::vector<std::uint64_t>* lines) {
  std::vector<std::uint64_t> where;
  std::vector<Prediction> out = is_images_txt(file) ? read_images_txt(file, where) : read_csv(file, where);
  std::set<std::string> names;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!names.insert(out[i].image).second) {
      throw sfm::FormatError(file.string(), sfm::FormatError::Where::kLine, where[i],
                             "image '" + out[i].image + "' is listed twice");
    }
  }
  if (lines) *lines = std::move(where);
  return out;
}

void write_predictions_csv(const fs::path& file, const std::vector<Prediction>& predictions) {
  std::vector<std::string> header = kColumns;
  header.push_back("inference_ms");
  std::string text = detail::csv_line(header);
  const auto g17 = [](double v) { return fmt::format("{:.17g}", v); };
  for (const Prediction& p : predictions) {
    std::vector<std::string> row{p.image};
    for (int i = 0; i < 3; ++i) row.push_back(p.localized ? g17(p.centre[i]) : "");
    for (int i = 0; i < 4; ++i) row.push_back(p.localized ? g17(p.q[i]) : "");
    row.push_back(g17(p.inference_ms));
    text += detail::csv_line(row);
  }
  util::write_text(file, text);
}

void write_predictions_images_txt(const fs::path& file, const std::vector<Prediction>& predictions) {
  sfm::Scene scene;
  sfm::image_t id = 0;
  for (const Prediction& p : predictions) {
    ++id;
    if (!p.localized) continue;
    sfm::Image image;
    image.id = id;
    image.name = p.image;
    image.camera_id = 1;
    const Eigen::Vector4d q = p.q.normalized();
    image.q = {q[0], q[1], q[2], q[3]};
    image.set_centre(p.centre);
    scene.images.emplace(id, std::move(image));
  }
  std::ostringstream text;
  sfm::write_colmap_images_text(scene, text, file.string());
  util::write_text(file, text.str());
}

void write_predictions_visloc(const fs::path& file, const std::vector<Prediction>& predictions, bool basename) {
  std::string text;
  for (const Prediction& p : predictions) {
    if (!p.localized) continue;
    const std::string name = basename ? fs::path(p.image).filename().string() : p.image;
    if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos) {
      throw std::invalid_argument("write_predictions_visloc: image name " + sfm::quote_field(p.image) +
                                  " cannot be written (empty, or a blank or line break)");
    }
    sfm::Image image;
    const Eigen::Vector4d q = p.q.normalized();
    image.q = {q[0], q[1], q[2], q[3]};
    image.set_centre(p.centre);
    text += name;
    for (int k = 0; k < 4; ++k) text += " " + sfm::format_double_g17(q[k]);
    for (int k = 0; k < 3; ++k) text += " " + sfm::format_double_g17(image.t[k]);
    text += "\n";
  }
  util::write_text(file, text);
}

SplitPredictions predictions_for_split(const datasets::Dataset& dataset, const std::string& split,
                                       const fs::path& file, bool ignore_extra) {
  const std::vector<sfm::image_t>& ids = datasets::split_ids(dataset, split);
  std::unordered_map<std::string, std::size_t> slot;  // name -> position in the split
  for (std::size_t i = 0; i < ids.size(); ++i) slot.emplace(dataset.scene.images.at(ids[i]).name, i);

  std::vector<std::uint64_t> lines;
  const std::vector<Prediction> read = read_predictions(file, &lines);
  std::vector<const Prediction*> given(ids.size(), nullptr);
  SplitPredictions out;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const auto it = slot.find(read[i].image);
    if (it == slot.end()) {
      if (ignore_extra) {
        out.ignored.push_back(read[i].image);
        continue;
      }
      throw sfm::FormatError(file.string(), sfm::FormatError::Where::kLine, lines[i],
                             "image '" + read[i].image + "' is not in the " + split + " split of " +
                                 dataset.dir.string() + " (--ignore-extra leaves out the images outside it)");
    }
    given[it->second] = &read[i];
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (given[i]) {
      out.predictions.push_back(*given[i]);
      continue;
    }
    Prediction none;
    none.image = dataset.scene.images.at(ids[i]).name;
    none.localized = false;
    out.missing.push_back(none.image);
    out.predictions.push_back(std::move(none));
  }
  return out;
}

}  // namespace geomloss::evaluation
