#include "geomloss/datasets/cambridge.h"

#include "folder_metadata.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Geometry>

#include "geomloss/datasets/image_header.h"
#include "geomloss/sfm/nvm_io.h"
#include "geomloss/sfm/text_io.h"

namespace geomloss::datasets {

using sfm::Camera;
using sfm::CameraModelId;
using sfm::FormatError;
using sfm::Image;
using sfm::NvmFile;
using sfm::NvmModel;
using sfm::Point2D;
using sfm::Point3D;
using sfm::Scene;
using sfm::TrackElement;
using sfm::camera_t;
using sfm::image_t;
using sfm::check_consistency;
using sfm::is_usable_quaternion;
using sfm::parse_finite_double;
using sfm::read_nvm;
using sfm::LineReader;
using sfm::TextFields;
using sfm::trim_blanks;
namespace {

namespace fs = std::filesystem;

bool iequal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

using detail::format_number;

std::string format_vec(const Eigen::Vector3d& v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return ss.str();
}

// The lower median (element (n-1)/2 of the sorted values).
double lower_median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::string scene_name_of(const fs::path& folder) {
  fs::path p = folder.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name = p.filename().string();
  if (name == "." || name.empty()) name = fs::absolute(folder).lexically_normal().filename().string();
  return name;
}

}  // namespace

std::string cambridge_image_name(std::string_view file, std::string_view scene_name) {
  std::string s(file);
  std::replace(s.begin(), s.end(), '\\', '/');
  bool absolute = false;
  if (s.size() >= 2 && s[1] == ':' &&
      ((s[0] >= 'A' && s[0] <= 'Z') || (s[0] >= 'a' && s[0] <= 'z'))) {
    s.erase(0, 2);
    absolute = true;
  }
  if (!s.empty() && s[0] == '/') absolute = true;
  std::vector<std::string> parts;
  std::size_t i = 0;
  while (i <= s.size()) {
    const std::size_t j = std::min(s.find('/', i), s.size());
    const std::string part = s.substr(i, j - i);
    if (part == "..") {
      throw std::invalid_argument("image path '" + std::string(file) + "' holds '..'");
    }
    if (!part.empty() && part != ".") parts.push_back(part);
    i = j + 1;
  }
  if (parts.empty()) throw std::invalid_argument("image path '" + std::string(file) + "' is empty");
  std::size_t from = 0;
  bool found = false;
  if (!scene_name.empty()) {
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
      if (iequal(parts[k], scene_name)) {
        from = k + 1;
        found = true;
      }
    }
  }
  if (!found && absolute) from = parts.size() >= 2 ? parts.size() - 2 : 0;
  std::string out;
  for (std::size_t k = from; k < parts.size(); ++k) {
    if (!out.empty()) out += '/';
    out += parts[k];
  }
  return out;
}

std::string cambridge_stem(std::string_view name) {
  const std::size_t slash = name.rfind('/');
  const std::size_t dot = name.rfind('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash) ||
      dot == (slash == std::string_view::npos ? 0 : slash + 1)) {
    return std::string(name);
  }
  return std::string(name.substr(0, dot));
}

CambridgeLabelFile read_cambridge_labels(std::istream& in, const std::string& path,
                                         std::string_view scene_name) {
  CambridgeLabelFile out;
  out.path = path;
  LineReader reader(in, path);
  if (!reader.next_line()) throw FormatError(path, "empty file: expected the title line 'Visual Landmark Dataset V1'");
  std::string_view title = reader.line();
  if (title.size() >= 3 && static_cast<unsigned char>(title[0]) == 0xEF &&
      static_cast<unsigned char>(title[1]) == 0xBB && static_cast<unsigned char>(title[2]) == 0xBF) {
    title.remove_prefix(3);  // UTF-8 byte-order mark
  }
  if (trim_blanks(title).substr(0, 23) != "Visual Landmark Dataset") {
    reader.fail("expected the title line 'Visual Landmark Dataset V1' (Cambridge Landmarks label file)");
  }
  std::map<std::string, std::uint64_t> seen;
  bool header_allowed = true;
  while (reader.next_line()) {
    const std::string_view line = trim_blanks(reader.line());
    if (line.empty()) continue;
    if (header_allowed && line.substr(0, 9) == "ImageFile") {
      header_allowed = false;
      continue;
    }
    header_allowed = false;
    const TextFields fields(reader);
    if (fields.size() < 8) {
      fields.fail("expected 'ImageFile X Y Z W P Q R' (a name and 7 numbers), got " +
                  std::to_string(fields.size()) + " fields");
    }
    const std::size_t n = fields.size();
    const std::size_t first = n - 7;
    CambridgeLabel label;
    label.line = reader.line_number();
    const std::string& raw = reader.line();
    label.file = std::string(trim_blanks(std::string_view(raw).substr(
        0, static_cast<std::size_t>(fields[first].data() - raw.data()))));
    static const char* const kCentre[] = {"X (centre)", "Y (centre)", "Z (centre)"};
    for (int k = 0; k < 3; ++k) {
      const std::string_view f = fields[first + static_cast<std::size_t>(k)];
      double v = 0;
      if (parse_finite_double(f, &v)) {
        label.centre[k] = v;
        continue;
      }
      // nan / inf parse, and mark the label non-finite; anything else is an error.
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (r.ec == std::errc() && r.ptr == f.data() + f.size() && !std::isfinite(v)) {
        label.centre[k] = v;
        label.finite = false;
        continue;
      }
      fields.fail_field(first + static_cast<std::size_t>(k), std::string("expected ") + kCentre[k] + " as a number");
    }
    static const char* const kQ[] = {"W (qw)", "P (qx)", "Q (qy)", "R (qz)"};
    for (int k = 0; k < 4; ++k) {
      label.q[static_cast<std::size_t>(k)] =
          fields.to_finite_double(first + 3 + static_cast<std::size_t>(k), kQ[k]);
    }
    if (!is_usable_quaternion(label.q)) {
      fields.fail("the quaternion W P Q R is zero, or too small or too large to normalise");
    }
    try {
      label.name = cambridge_image_name(label.file, scene_name);
    } catch (const std::invalid_argument& e) {
      fields.fail(e.what());
    }
    const auto [it, inserted] = seen.emplace(label.name, label.line);
    if (!inserted) {
      fields.fail("image '" + label.name + "' is already labelled on line " + std::to_string(it->second));
    }
    out.labels.push_back(std::move(label));
  }
  return out;
}

CambridgeLabelFile read_cambridge_labels(const fs::path& path, std::string_view scene_name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FormatError(path.string(), "cannot open the label file (missing or unreadable)");
  return read_cambridge_labels(in, path.string(), scene_name);
}

std::vector<bool> cambridge_outliers(const std::vector<Eigen::Vector3d>& centres,
                                     double outlier_factor) {
  std::vector<bool> out(centres.size(), false);
  if (centres.empty()) return out;
  Eigen::Vector3d m;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> v;
    v.reserve(centres.size());
    for (const auto& c : centres) v.push_back(c[k]);
    m[k] = lower_median(std::move(v));
  }
  std::vector<double> d;
  d.reserve(centres.size());
  for (const auto& c : centres) d.push_back((c - m).norm());
  const double d_med = lower_median(d);
  if (!(d_med > 0)) return out;
  for (std::size_t i = 0; i < centres.size(); ++i) out[i] = d[i] > outlier_factor * d_med;
  return out;
}

ImportedScene read_cambridge_scene(const fs::path& folder, const CambridgeOptions& options) {
  if (!fs::is_directory(folder)) {
    throw FormatError(folder.string(), "not a folder (expected a Cambridge Landmarks scene folder)");
  }
  const std::string scene_name = scene_name_of(folder);
  const CambridgeLabelFile train = read_cambridge_labels(folder / "dataset_train.txt", scene_name);
  const CambridgeLabelFile test = read_cambridge_labels(folder / "dataset_test.txt", scene_name);

  ImportedScene out;
  out.metadata = detail::metric_folder_metadata(SourceFormat::kCambridge, folder, options.images_dir);
  DatasetMetadata& meta = out.metadata;
  meta.accuracy_threshold = AccuracyThreshold{2, 5};  // the paper's Table 2: "<2m, 5°"
  meta.notes["labels"] =
      "dataset_train.txt / dataset_test.txt: centre and world-to-camera q (w,x,y,z) in the NVM "
      "frame; q kept as written";
  meta.notes["names"] = "label paths normalised (backslashes, drive letter, scene-folder prefix "
                        "of '" + scene_name + "' or the last two components of absolute paths)";

  // Both files in one list; a name in both is an error naming the test line.
  struct Entry {
    const CambridgeLabel* label;
    const CambridgeLabelFile* file;
    bool is_test;
  };
  std::vector<Entry> entries;
  std::map<std::string, const CambridgeLabel*> train_names;
  for (const auto& l : train.labels) {
    entries.push_back({&l, &train, false});
    train_names[l.name] = &l;
  }
  for (const auto& l : test.labels) {
    const auto it = train_names.find(l.name);
    if (it != train_names.end()) {
      throw FormatError(test.path, FormatError::Where::kLine, l.line,
                        "image '" + l.name + "' is also in " + train.path + " (line " +
                            std::to_string(it->second->line) + ")");
    }
    entries.push_back({&l, &test, true});
  }

  // Non-finite centres, then outliers among the finite ones.
  std::vector<Eigen::Vector3d> finite_centres;
  std::vector<std::size_t> finite_index;
  std::vector<bool> excluded(entries.size(), false);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const CambridgeLabel& l = *entries[i].label;
    if (!l.finite) {
      excluded[i] = true;
      ++meta.skipped["non-finite centre"];
      out.details.push_back(entries[i].file->path + ": line " + std::to_string(l.line) + ": " +
                            l.name + ": non-finite centre " + format_vec(l.centre) + ": skipped");
      continue;
    }
    finite_centres.push_back(l.centre);
    finite_index.push_back(i);
  }
  const std::vector<bool> outlier = cambridge_outliers(finite_centres, options.outlier_factor);
  for (std::size_t k = 0; k < outlier.size(); ++k) {
    if (!outlier[k]) continue;
    const std::size_t i = finite_index[k];
    const CambridgeLabel& l = *entries[i].label;
    excluded[i] = true;
    ++meta.skipped["outlier centre"];
    out.details.push_back(entries[i].file->path + ": line " + std::to_string(l.line) + ": " +
                          l.name + ": centre " + format_vec(l.centre) +
                          " is an outlier (farther from the median centre than " +
                          format_number(options.outlier_factor) +
                          " x the median distance): skipped");
  }
  {
    std::ostringstream rule;
    rule << "a centre farther from the coordinate-wise median centre than "
         << options.outlier_factor
         << " x the median distance-from-median (over both label files), or non-finite, is skipped";
    meta.notes["outlier_rule"] = rule.str();
  }

  // Geometry.
  const fs::path nvm_path = folder / "reconstruction.nvm";
  std::optional<NvmModel> nvm;
  if (options.use_nvm && fs::is_regular_file(nvm_path)) {
    NvmFile file = read_nvm(nvm_path);
    if (!file.models.empty()) {
      if (file.models.size() > 1) {
        std::uint64_t other_images = 0;
        for (std::size_t m = 1; m < file.models.size(); ++m) other_images += file.models[m].scene.images.size();
        meta.skipped["images of nvm models other than the first"] = other_images;
        meta.notes["nvm_models"] = std::to_string(file.models.size()) + " models; the first is used";
      }
      nvm = std::move(file.models.front());
    }
    meta.notes["geometry"] = "reconstruction.nvm, first model, tracks on labelled images";
  } else {
    meta.notes["geometry"] = options.use_nvm ? "none (no reconstruction.nvm)" : "none (nvm not used)";
  }

  auto size_of = [&](const std::string& name) {
    const auto s = read_image_size(folder / name);
    if (s) return *s;
    return std::make_pair(options.default_width, options.default_height);
  };

  // NVM stem -> NVM image id.
  std::unordered_map<std::string, image_t> nvm_by_stem;
  std::set<image_t> nvm_ambiguous;
  if (nvm) {
    for (auto& [id, image] : nvm->scene.images) {
      std::string stem;
      try {
        stem = cambridge_stem(cambridge_image_name(image.name, scene_name));
      } catch (const std::invalid_argument& e) {
        throw FormatError(nvm_path.string(), std::string("image ") + std::to_string(id) + ": " + e.what());
      }
      const auto [it, inserted] = nvm_by_stem.emplace(stem, id);
      if (!inserted) {
        nvm_ambiguous.insert(id);
        nvm_ambiguous.insert(it->second);
      }
    }
    for (image_t id : nvm_ambiguous) {
      nvm_by_stem.erase(cambridge_stem(cambridge_image_name(nvm->scene.images.at(id).name, scene_name)));
    }
    if (!nvm_ambiguous.empty()) meta.skipped["nvm image whose stem is not unique"] = nvm_ambiguous.size();
  }

  Scene& scene = out.scene;
  std::map<std::pair<std::uint64_t, std::uint64_t>, camera_t> fallback_cameras;
  std::map<image_t, image_t> nvm_to_new;  // NVM image id -> new image id
  std::vector<double> nvm_focals;
  double max_centre_diff = 0, max_angle_diff = 0;
  image_t next_image = 1;
  std::vector<const CambridgeLabel*> unmatched_labels;
  std::vector<image_t> unmatched_ids;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (excluded[i]) continue;
    const CambridgeLabel& l = *entries[i].label;
    Image image;
    image.id = next_image++;
    image.name = l.name;
    image.q = l.q;
    image.set_centre(l.centre);
    const auto match = nvm ? nvm_by_stem.find(cambridge_stem(l.name)) : nvm_by_stem.end();
    if (nvm && match != nvm_by_stem.end()) {
      const Image& src = nvm->scene.images.at(match->second);
      Camera cam = nvm->scene.cameras.at(src.camera_id);
      cam.id = image.id;
      image.camera_id = cam.id;
      image.points2D = src.points2D;
      const bool lacks_pp = std::find(nvm->images_without_principal_point.begin(),
                                      nvm->images_without_principal_point.end(),
                                      src.id) != nvm->images_without_principal_point.end();
      if (lacks_pp) {
        // NVM measurements are relative to the principal point, which NVM does not store:
        // the image centre of the label's file.
        const auto [w, h] = size_of(l.name);
        cam.width = w;
        cam.height = h;
        const Eigen::Vector2d pp(0.5 * static_cast<double>(w), 0.5 * static_cast<double>(h));
        cam.params[1] = pp.x();
        cam.params[2] = pp.y();
        for (Point2D& p : image.points2D) p.xy += pp;
      }
      nvm_focals.push_back(cam.params[0]);
      scene.cameras[cam.id] = cam;
      nvm_to_new[src.id] = image.id;
      max_centre_diff = std::max(max_centre_diff, (src.centre() - l.centre).norm());
      const Eigen::Quaterniond a(src.q[0], src.q[1], src.q[2], src.q[3]);
      const Eigen::Quaterniond b(l.q[0], l.q[1], l.q[2], l.q[3]);
      max_angle_diff = std::max(max_angle_diff, a.normalized().angularDistance(b.normalized()) * (180.0 / 3.14159265358979323846));
    } else {
      unmatched_labels.push_back(&l);
      unmatched_ids.push_back(image.id);
    }
    (entries[i].is_test ? out.split.test : out.split.train).push_back(image.name);
    scene.images[image.id] = std::move(image);
  }

  // Cameras of labelled images without NVM geometry: one SIMPLE_PINHOLE per image size.
  if (!unmatched_ids.empty()) {
    double focal = options.fallback_focal;
    std::string focal_from = "the fallback focal option";
    if (!(focal > 0) && !nvm_focals.empty()) {
      focal = lower_median(nvm_focals);
      focal_from = "the median NVM focal";
    }
    camera_t next_camera = next_image;  // above every NVM-derived camera id
    for (std::size_t k = 0; k < unmatched_ids.size(); ++k) {
      const auto size = size_of(unmatched_labels[k]->name);
      auto it = fallback_cameras.find(size);
      if (it == fallback_cameras.end()) {
        Camera cam;
        cam.id = next_camera++;
        cam.model = CameraModelId::kSimplePinhole;
        cam.width = size.first;
        cam.height = size.second;
        const double f = focal > 0 ? focal : static_cast<double>(size.first);
        cam.params = {f, 0.5 * static_cast<double>(size.first), 0.5 * static_cast<double>(size.second)};
        scene.cameras[cam.id] = cam;
        it = fallback_cameras.emplace(size, cam.id).first;
      }
      scene.images.at(unmatched_ids[k]).camera_id = it->second;
    }
    meta.notes["assumed_intrinsics"] =
        std::to_string(unmatched_ids.size()) +
        " labelled images have no NVM camera: SIMPLE_PINHOLE, principal point at the image centre, focal from " +
        (focal > 0 ? focal_from : std::string("the image width")) + " (an assumption)";
  }

  // Points with at least one observation in a labelled image; tracks remapped.
  if (nvm) {
    std::uint64_t dropped_points = 0;
    for (const auto& [pid, src] : nvm->scene.points3D) {
      Point3D p = src;
      p.track.clear();
      for (const TrackElement& e : src.track) {
        const auto it = nvm_to_new.find(e.image_id);
        if (it != nvm_to_new.end()) p.track.push_back({it->second, e.point2D_idx});
      }
      if (p.track.empty()) {
        ++dropped_points;
        continue;
      }
      scene.points3D[pid] = std::move(p);
    }
    const std::uint64_t dropped_images = nvm->scene.images.size() - nvm_to_new.size();
    if (dropped_images != 0) meta.skipped["nvm image without a label"] = dropped_images;
    if (dropped_points != 0) meta.skipped["nvm point without an observation in a labelled image"] = dropped_points;
    meta.notes["label_vs_nvm"] = "max centre difference " + format_number(max_centre_diff) +
                                 ", max rotation difference " + format_number(max_angle_diff) +
                                 " deg over " + std::to_string(nvm_to_new.size()) + " matched images";
    if (!unmatched_ids.empty()) {
      meta.notes["labelled_without_geometry"] = std::to_string(unmatched_ids.size());
    }
  }
  check_consistency(scene);
  return out;
}

}  // namespace geomloss::datasets
