#include "geomloss/datasets/seven_scenes.h"

#include "depth_geometry.h"
#include "folder_metadata.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/sfm/text_io.h"
#include "geomloss/datasets/image_files.h"

namespace geomloss::datasets {

using sfm::Camera;
using sfm::CameraModelId;
using sfm::FormatError;
using sfm::Image;
using sfm::Scene;
using sfm::image_t;
using sfm::kInvalidImageId;
using sfm::check_consistency;
using sfm::parse_uint64;
using sfm::LineReader;
using sfm::TextFields;
using sfm::format_double_g17;
namespace {

namespace fs = std::filesystem;

constexpr std::uint16_t kInvalidDepthHigh = 65535;

bool depth_valid(std::uint16_t d) { return d != 0 && d != kInvalidDepthHigh; }

std::string sequence_folder(int n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "seq-%02d", n);
  return buf;
}

// "seq-NN" -> NN; -1 otherwise.
int parse_sequence_folder(const std::string& name) {
  if (name.size() < 5 || name.compare(0, 4, "seq-") != 0) return -1;
  int n = 0;
  const auto r = std::from_chars(name.data() + 4, name.data() + name.size(), n);
  if (r.ec != std::errc() || r.ptr != name.data() + name.size() || n < 0) return -1;
  return n;
}

struct Frame {
  std::string stem;  // "frame-000000"
  fs::path dir;      // seq folder
  std::string name;  // "seq-01/frame-000000.color.png"
  bool has_depth = false;
  image_t image_id = kInvalidImageId;
};

fs::path frame_file(const Frame& f, const char* suffix) { return f.dir / (f.stem + suffix); }

// A 16-bit depth image of the expected size, in metres (CV_64F: millimetres / 1000, 0 where 7-Scenes
// marks no depth with 0 or 65535).
cv::Mat read_depth_metres(const fs::path& path, const SevenScenesOptions& options) {
  const cv::Mat depth = decode_image(path, ImageColour::kAsStored, ImageSize{options.width, options.height});
  if (depth.type() != CV_16UC1) {
    throw FormatError(path.string(), "expected a 16-bit single-channel depth PNG (millimetres)");
  }
  cv::Mat metres(depth.rows, depth.cols, CV_64FC1);
  for (int v = 0; v < depth.rows; ++v) {
    const std::uint16_t* in = depth.ptr<std::uint16_t>(v);
    double* out = metres.ptr<double>(v);
    for (int u = 0; u < depth.cols; ++u) out[u] = depth_valid(in[u]) ? in[u] / 1000.0 : 0.0;
  }
  return metres;
}

// The colour image of a frame (for the points' colours); empty when the frame has none.
cv::Mat read_colour(const fs::path& path, const SevenScenesOptions& options) {
  if (!fs::exists(path)) return {};
  return decode_image(path, ImageColour::kBgr, ImageSize{options.width, options.height});
}

bool parse_any_double(std::string_view f, double* out) {
  const auto r = std::from_chars(f.data(), f.data() + f.size(), *out);
  return r.ec == std::errc() && r.ptr == f.data() + f.size();
}

}  // namespace

std::vector<SevenScenesSplitEntry> read_seven_scenes_split(std::istream& in, const std::string& path) {
  LineReader reader(in, path);
  std::vector<SevenScenesSplitEntry> out;
  std::map<int, std::uint64_t> seen;
  while (reader.next_data_line()) {
    const TextFields fields(reader);
    const std::string_view f = fields[0];
    const std::string_view prefix = "sequence";
    bool ok = fields.size() == 1 && f.size() > prefix.size();
    for (std::size_t i = 0; ok && i < prefix.size(); ++i) {
      char c = f[i];
      if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
      ok = c == prefix[i];
    }
    std::uint64_t n = 0;
    if (ok) ok = parse_uint64(f.substr(prefix.size()), &n) && n <= 1000000;
    if (!ok) reader.fail("expected 'sequenceN' (e.g. sequence1), got '" + reader.line() + "'");
    const auto [it, inserted] = seen.emplace(static_cast<int>(n), reader.line_number());
    if (!inserted) {
      reader.fail("sequence " + std::to_string(n) + " is already listed on line " +
                  std::to_string(it->second));
    }
    out.push_back({static_cast<int>(n), reader.line_number()});
  }
  return out;
}

Eigen::Matrix4d read_seven_scenes_pose(std::istream& in, const std::string& path) {
  LineReader reader(in, path);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!reader.next_data_line()) {
      throw FormatError(path, FormatError::Where::kLine, reader.line_number() + 1,
                        "expected row " + std::to_string(r + 1) +
                            " of the 4x4 camera-to-world matrix, got the end of the file");
    }
    const TextFields fields(reader);
    fields.expect_size(4, "a row of the 4x4 camera-to-world matrix");
    for (int c = 0; c < 4; ++c) {
      double v = 0;
      if (!parse_any_double(fields[static_cast<std::size_t>(c)], &v)) {
        fields.fail_field(static_cast<std::size_t>(c), "expected a number");
      }
      m(r, c) = v;
    }
  }
  if (reader.next_data_line()) reader.fail("unexpected data after the 4x4 matrix");
  return m;
}

void set_pose_from_camera_to_world(const Eigen::Matrix4d& m, const std::string& path, Image* image) {
  const Eigen::Vector4d bottom = m.row(3).transpose();
  if ((bottom - Eigen::Vector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) {
    throw FormatError(path, "the bottom row of the camera-to-world matrix is not (0 0 0 1)");
  }
  const Eigen::Matrix3d r_wc = m.topLeftCorner<3, 3>();
  const double orth = (r_wc.transpose() * r_wc - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orth <= 1e-2) || !(r_wc.determinant() > 0)) {
    throw FormatError(path, "the camera-to-world matrix is not a rotation (|R^T R - I| = " +
                                format_double_g17(orth) + ", det " +
                                format_double_g17(r_wc.determinant()) + ")");
  }
  Eigen::Quaterniond q(Eigen::Matrix3d(r_wc.transpose()));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  image->q = {q.w(), q.x(), q.y(), q.z()};
  image->set_centre(m.topRightCorner<3, 1>());
}

namespace {

// A folder that is not one, and options the import cannot work with.
void check_folder_and_options(const fs::path& folder, const SevenScenesOptions& options) {
  if (!fs::is_directory(folder)) {
    throw FormatError(folder.string(), "not a folder (expected a 7-Scenes scene folder)");
  }
  if (options.voxel_size <= 0 || options.frame_stride == 0 || options.pixel_stride == 0 ||
      options.width == 0 || options.height == 0 || options.fx <= 0 || options.fy <= 0 ||
      options.depth_tolerance < 0) {
    throw std::invalid_argument(
        "7-Scenes options: voxel size, strides, image size and focal lengths must be positive");
  }
}

std::vector<SevenScenesSplitEntry> read_split_file(const fs::path& folder, const char* file) {
  const fs::path p = folder / file;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw FormatError(p.string(), "cannot open the split file (missing or unreadable)");
  return read_seven_scenes_split(in, p.string());
}

// Sequence -> test? from TrainSplit.txt and TestSplit.txt; FormatError naming the split file
// and line for a sequence whose folder is missing or that both splits list.
std::map<int, bool> read_splits(const fs::path& folder) {
  const auto train_split = read_split_file(folder, "TrainSplit.txt");
  const auto test_split = read_split_file(folder, "TestSplit.txt");
  std::map<int, bool> is_test;
  for (const auto& e : train_split) {
    if (!fs::is_directory(folder / sequence_folder(e.sequence))) {
      throw FormatError((folder / "TrainSplit.txt").string(), FormatError::Where::kLine, e.line,
                        "sequence" + std::to_string(e.sequence) + ": folder " +
                            sequence_folder(e.sequence) + " is missing");
    }
    is_test[e.sequence] = false;
  }
  for (const auto& e : test_split) {
    const std::string test_path = (folder / "TestSplit.txt").string();
    if (is_test.count(e.sequence) != 0) {
      throw FormatError(test_path, FormatError::Where::kLine, e.line,
                        "sequence" + std::to_string(e.sequence) + " is also in TrainSplit.txt");
    }
    if (!fs::is_directory(folder / sequence_folder(e.sequence))) {
      throw FormatError(test_path, FormatError::Where::kLine, e.line,
                        "sequence" + std::to_string(e.sequence) + ": folder " +
                            sequence_folder(e.sequence) + " is missing");
    }
    is_test[e.sequence] = true;
  }
  return is_test;
}

// Sequence folders that neither split lists are skipped, and counted.
void skip_unlisted_sequences(const fs::path& folder, const std::map<int, bool>& is_test, ImportedScene* out) {
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_directory()) continue;
    const int n = parse_sequence_folder(entry.path().filename().string());
    if (n >= 0 && is_test.count(n) == 0) {
      ++out->metadata.skipped["sequence folder in no split"];
      out->details.push_back(entry.path().string() + ": in neither TrainSplit.txt nor TestSplit.txt: skipped");
    }
  }
}

// The camera of every frame: the pinhole the options give (7-Scenes records none).
Camera pinhole_camera(const SevenScenesOptions& options) {
  Camera camera;
  camera.id = 1;
  camera.model = CameraModelId::kPinhole;
  camera.width = options.width;
  camera.height = options.height;
  camera.params = {options.fx, options.fy, options.cx, options.cy};
  return camera;
}

// The bits of frame_files_by_stem's masks.
constexpr int kPoseFile = 1, kColourFile = 2, kDepthFile = 4;

// The frame files of a sequence folder by stem ("frame-000000"), each with the mask of those
// it has: .pose.txt, .color.png, .depth.png.
std::map<std::string, int> frame_files_by_stem(const fs::path& dir) {
  std::map<std::string, int> stems;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string file = entry.path().filename().string();
    static const std::pair<const char*, int> kSuffixes[] = {
        {".pose.txt", kPoseFile}, {".color.png", kColourFile}, {".depth.png", kDepthFile}};
    for (const auto& [suffix, bit] : kSuffixes) {
      const std::string s(suffix);
      if (file.size() > s.size() && file.compare(0, 6, "frame-") == 0 &&
          file.compare(file.size() - s.size(), s.size(), s) == 0) {
        stems[file.substr(0, file.size() - s.size())] |= bit;
      }
    }
  }
  return stems;
}

// The camera-to-world matrix of a frame that has a pose.txt and a colour image (`files`: its
// mask); nothing, the frame counted as skipped in *out, for one without either or with a
// non-finite pose.
std::optional<Eigen::Matrix4d> read_frame_pose(const Frame& f, int files, ImportedScene* out) {
  DatasetMetadata& meta = out->metadata;
  if ((files & kPoseFile) == 0) {
    ++meta.skipped["frame without pose.txt"];
    out->details.push_back(frame_file(f, ".*").string() + ": no pose.txt: skipped");
    return std::nullopt;
  }
  if ((files & kColourFile) == 0) {
    ++meta.skipped["frame without colour image"];
    out->details.push_back(frame_file(f, ".color.png").string() + ": missing: skipped");
    return std::nullopt;
  }
  const fs::path pose_path = frame_file(f, ".pose.txt");
  std::ifstream in(pose_path, std::ios::binary);
  if (!in) throw FormatError(pose_path.string(), "cannot open the pose file");
  const Eigen::Matrix4d m = read_seven_scenes_pose(in, pose_path.string());
  if (!m.allFinite()) {
    ++meta.skipped["frame with a non-finite pose"];
    out->details.push_back(pose_path.string() + ": non-finite pose: skipped");
    return std::nullopt;
  }
  return m;
}

// The frames labelled with a pose, in image id order, and those whose depth gives the geometry.
struct LabelledFrames {
  std::vector<Frame> frames;
  std::vector<std::size_t> geometry;  // indices into frames
  std::uint64_t without_depth = 0;
};

// An image of out->scene, with its name in its split, for every frame of the listed sequences
// that has a pose (ids from 1 in sequence and stem order); the geometry comes from every
// frame_stride-th training frame of a sequence that has depth.
LabelledFrames read_frames(const fs::path& folder, const std::map<int, bool>& is_test, sfm::camera_t camera_id,
                           const SevenScenesOptions& options, ImportedScene* out) {
  LabelledFrames labelled;
  image_t next_id = 1;
  for (const auto& [seq, test] : is_test) {
    const fs::path dir = folder / sequence_folder(seq);
    std::size_t index_in_sequence = 0;
    for (const auto& [stem, files] : frame_files_by_stem(dir)) {
      Frame f;
      f.stem = stem;
      f.dir = dir;
      f.name = sequence_folder(seq) + "/" + stem + ".color.png";
      const std::optional<Eigen::Matrix4d> m = read_frame_pose(f, files, out);
      if (!m) continue;
      Image image;
      image.id = next_id++;
      image.name = f.name;
      image.camera_id = camera_id;
      set_pose_from_camera_to_world(*m, frame_file(f, ".pose.txt").string(), &image);
      f.image_id = image.id;
      f.has_depth = (files & kDepthFile) != 0;
      if (!f.has_depth) ++labelled.without_depth;
      (test ? out->split.test : out->split.train).push_back(image.name);
      out->scene.images[image.id] = std::move(image);
      if (!test && index_in_sequence % options.frame_stride == 0 && f.has_depth) {
        labelled.geometry.push_back(labelled.frames.size());
      }
      ++index_in_sequence;
      labelled.frames.push_back(std::move(f));
    }
  }
  return labelled;
}

// A frame's depth map: its image's pose and the options' pinhole.
detail::DepthMap frame_depth_map(const Frame& f, const Image& image, const SevenScenesOptions& options) {
  detail::DepthMap map;
  map.rotation = image.rotation();
  map.t = image.t;
  map.fx = options.fx;
  map.fy = options.fy;
  map.cx = options.cx;
  map.cy = options.cy;
  map.width = static_cast<int>(options.width);
  map.height = static_cast<int>(options.height);
  const fs::path depth = frame_file(f, ".depth.png"), colour = frame_file(f, ".color.png");
  map.read = [depth, options] { return read_depth_metres(depth, options); };
  if (options.colour) map.read_colour = [colour, options] { return read_colour(colour, options); };
  return map;
}

using detail::format_number;

// The notes of how the import read the folder: intrinsics, labels, geometry and visibility.
void note_import(const SevenScenesOptions& options, const LabelledFrames& labelled, std::size_t capped_images,
                 DatasetMetadata* meta) {
  const auto num = format_number;
  meta->notes["intrinsics"] = "PINHOLE fx=" + num(options.fx) + " fy=" + num(options.fy) + " cx=" +
                              num(options.cx) + " cy=" + num(options.cy) + " " +
                              std::to_string(options.width) + "x" + std::to_string(options.height) +
                              " (options; 7-Scenes colour and depth are not registered)";
  meta->notes["labels"] = "pose.txt camera-to-world: q = quat(R_wc^T) with w >= 0, centre = translation";
  meta->notes["geometry"] = "depth of every " + std::to_string(options.frame_stride) +
                            "th training frame (" + std::to_string(labelled.geometry.size()) +
                            " frames), pixel stride " + std::to_string(options.pixel_stride) +
                            ", voxel " + num(options.voxel_size) + " m, sample mean per voxel, min " +
                            std::to_string(options.min_voxel_samples) + " samples";
  meta->notes["visibility"] = "projection inside the image with |z - depth| <= " +
                              num(options.depth_tolerance) + " m; at most " +
                              (options.max_observations_per_image == 0
                                   ? std::string("all")
                                   : std::to_string(options.max_observations_per_image)) +
                              " observations per image (hash rank, seed " +
                              std::to_string(options.seed) + "), " + std::to_string(capped_images) +
                              " images capped";
  if (labelled.without_depth != 0) {
    meta->notes["frames_without_depth"] = std::to_string(labelled.without_depth) + " (labelled, no observations)";
  }
}

}  // namespace

ImportedScene read_seven_scenes(const fs::path& folder, const SevenScenesOptions& options) {
  check_folder_and_options(folder, options);
  ImportedScene out;
  out.metadata = detail::metric_folder_metadata(SourceFormat::kSevenScenes, folder, options.images_dir);
  DatasetMetadata& meta = out.metadata;
  // The paper gives none for 7-Scenes; this is its authors' (Shotton et al., CVPR 2013): 5 cm, 5°.
  meta.accuracy_threshold = AccuracyThreshold{0.05, 5};
  const std::map<int, bool> is_test = read_splits(folder);
  skip_unlisted_sequences(folder, is_test, &out);

  Scene& scene = out.scene;
  const Camera camera = pinhole_camera(options);
  scene.cameras[camera.id] = camera;
  const LabelledFrames labelled = read_frames(folder, is_test, camera.id, options, &out);

  // Points from the training frames' depth, observed by every frame whose depth agrees: each
  // frame's depth map is its image's own (same pose and pinhole).
  std::vector<detail::DepthMap> maps;
  std::vector<detail::DepthObserver> observers;
  for (const Frame& f : labelled.frames) {
    detail::DepthObserver o;
    o.image_id = f.image_id;
    if (f.has_depth) {
      o.depth_map = maps.size();
      maps.push_back(frame_depth_map(f, scene.images.at(f.image_id), options));
    }
    observers.push_back(o);
  }
  std::vector<std::size_t> geometry;
  for (std::size_t frame : labelled.geometry) geometry.push_back(*observers[frame].depth_map);
  const detail::DepthGeometryCounts counts =
      detail::add_depth_geometry(maps, geometry, observers, options, &scene);
  if (counts.unobserved != 0) {
    // Their observations were all capped away or failed the depth test.
    meta.skipped["voxel point observed by no image"] = counts.unobserved;
  }
  if (counts.sparse_cells != 0) meta.skipped["voxel with fewer samples than min_voxel_samples"] = counts.sparse_cells;
  note_import(options, labelled, counts.capped_images, &meta);
  check_consistency(scene);
  return out;
}

}  // namespace geomloss::datasets
