#include "geomloss/datasets/seven_scenes.h"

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
#include <unordered_map>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "geomloss/sfm/text_io.h"
#include "geomloss/datasets/image_files.h"
#include "geomloss/datasets/visibility.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::datasets {

using sfm::Camera;
using sfm::CameraModelId;
using sfm::FormatError;
using sfm::Image;
using sfm::Point2D;
using sfm::Point3D;
using sfm::Scene;
using sfm::image_t;
using sfm::point2D_t;
using sfm::point3D_t;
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

struct VoxelKey {
  std::int64_t x, y, z;
  friend bool operator==(const VoxelKey& a, const VoxelKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend bool operator<(const VoxelKey& a, const VoxelKey& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.x) * 0x9e3779b97f4a7c15ULL;
    h ^= static_cast<std::uint64_t>(k.y) * 0xc2b2ae3d27d4eb4fULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667b19e3779f9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

struct VoxelAccum {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::uint64_t count = 0;
  std::uint64_t rgb_sum[3] = {0, 0, 0};
  std::uint64_t rgb_count = 0;
};

struct Sample {
  Eigen::Vector3d g;
  std::uint8_t rgb[3];
  bool has_rgb;
};

struct Frame {
  std::string stem;  // "frame-000000"
  fs::path dir;      // seq folder
  std::string name;  // "seq-01/frame-000000.color.png"
  bool has_depth = false;
  image_t image_id = kInvalidImageId;
};

fs::path frame_file(const Frame& f, const char* suffix) { return f.dir / (f.stem + suffix); }

// A 16-bit depth image of the expected size; empty Mat when the file is missing.
cv::Mat read_depth(const fs::path& path, const SevenScenesOptions& options) {
  const cv::Mat depth = decode_image(path, ImageColour::kAsStored, ImageSize{options.width, options.height});
  if (depth.type() != CV_16UC1) {
    throw FormatError(path.string(), "expected a 16-bit single-channel depth PNG (millimetres)");
  }
  return depth;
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

// Every pixel_stride-th valid pixel of a frame's depth in world coordinates, with the colour of
// its colour image when the options read colour.
std::vector<Sample> back_project_depth(const Frame& f, const Image& image, const SevenScenesOptions& options) {
  const cv::Mat depth = read_depth(frame_file(f, ".depth.png"), options);
  cv::Mat colour;
  if (options.colour) colour = read_colour(frame_file(f, ".color.png"), options);
  const Eigen::Matrix3d r_wc = image.rotation().transpose();
  const Eigen::Vector3d c = image.centre();
  std::vector<Sample> s;
  for (int v = 0; v < depth.rows; v += static_cast<int>(options.pixel_stride)) {
    const std::uint16_t* row = depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.cols; u += static_cast<int>(options.pixel_stride)) {
      if (!depth_valid(row[u])) continue;
      const double z = row[u] / 1000.0;
      const Eigen::Vector3d p((u + 0.5 - options.cx) / options.fx * z,
                              (v + 0.5 - options.cy) / options.fy * z, z);
      Sample smp;
      smp.g = r_wc * p + c;
      smp.has_rgb = false;
      if (!colour.empty()) {
        const int cu = static_cast<int>(static_cast<long>(u) * colour.cols / depth.cols);
        const int cv_ = static_cast<int>(static_cast<long>(v) * colour.rows / depth.rows);
        const cv::Vec3b bgr = colour.at<cv::Vec3b>(cv_, cu);
        smp.rgb[0] = bgr[2];
        smp.rgb[1] = bgr[1];
        smp.rgb[2] = bgr[0];
        smp.has_rgb = true;
      }
      s.push_back(smp);
    }
  }
  return s;
}

using VoxelMap = std::unordered_map<VoxelKey, VoxelAccum, VoxelKeyHash>;

void add_to_voxels(const std::vector<Sample>& samples, double voxel_size, VoxelMap* voxels) {
  for (const Sample& smp : samples) {
    const VoxelKey key{static_cast<std::int64_t>(std::floor(smp.g.x() / voxel_size)),
                       static_cast<std::int64_t>(std::floor(smp.g.y() / voxel_size)),
                       static_cast<std::int64_t>(std::floor(smp.g.z() / voxel_size))};
    VoxelAccum& a = (*voxels)[key];
    a.sum += smp.g;
    ++a.count;
    if (smp.has_rgb) {
      for (int ch = 0; ch < 3; ++ch) a.rgb_sum[ch] += smp.rgb[ch];
      ++a.rgb_count;
    }
  }
}

// The geometry frames' depth, back-projected and pooled in voxels. Frames are read in parallel
// in chunks and merged in frame order, so the sums do not depend on the thread count.
VoxelMap pool_depth_in_voxels(const LabelledFrames& labelled, const Scene& scene, const SevenScenesOptions& options) {
  VoxelMap voxels;
  const std::vector<std::size_t>& geometry = labelled.geometry;
  const std::size_t chunk = 32;
  for (std::size_t begin = 0; begin < geometry.size(); begin += chunk) {
    const std::size_t end = std::min(geometry.size(), begin + chunk);
    std::vector<std::vector<Sample>> samples(end - begin);
    util::parallel_for(end - begin, static_cast<int>(options.num_threads), [&](std::size_t k) {
      const Frame& f = labelled.frames[geometry[begin + k]];
      samples[k] = back_project_depth(f, scene.images.at(f.image_id), options);
    });
    for (const auto& frame_samples : samples) add_to_voxels(frame_samples, options.voxel_size, &voxels);
  }
  return voxels;
}

// A point at the sample mean of every voxel with at least min_samples samples, coloured with
// their mean colour, ids 1, 2, ... in voxel order; *sparse_cells counts the voxels left out.
std::vector<Point3D> voxel_points(const VoxelMap& voxels, std::size_t min_samples, std::uint64_t* sparse_cells) {
  std::vector<std::pair<VoxelKey, const VoxelAccum*>> cells;
  cells.reserve(voxels.size());
  for (const auto& [key, acc] : voxels) {
    if (acc.count < min_samples) {
      ++*sparse_cells;
      continue;
    }
    cells.emplace_back(key, &acc);
  }
  std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Point3D> points(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const VoxelAccum& a = *cells[i].second;
    Point3D& p = points[i];
    p.id = static_cast<point3D_t>(i + 1);
    p.xyz = a.sum / static_cast<double>(a.count);
    if (a.rgb_count != 0) {
      for (int ch = 0; ch < 3; ++ch) {
        p.rgb[static_cast<std::size_t>(ch)] = static_cast<std::uint8_t>(
            (a.rgb_sum[ch] + a.rgb_count / 2) / a.rgb_count);
      }
    }
  }
  return points;
}

struct Observation {
  std::size_t point;  // index into the points
  Eigen::Vector2d xy;
};

// The points (xyz) that project inside a frame's image at the depth its depth map has there,
// within the options' depth tolerance.
std::vector<Observation> depth_checked_observations(const Frame& f, const Image& image,
                                                    const std::vector<Eigen::Vector3d>& xyz,
                                                    const SevenScenesOptions& options) {
  const cv::Mat depth = read_depth(frame_file(f, ".depth.png"), options);
  const Eigen::Matrix3d r = image.rotation();
  const Eigen::Vector3d t = image.t;
  const double w = static_cast<double>(options.width), h = static_cast<double>(options.height);
  std::vector<Observation> obs;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3d p = r * xyz[i] + t;
    if (!(p.z() > 0)) continue;
    const double u = options.fx * p.x() / p.z() + options.cx;
    const double v = options.fy * p.y() / p.z() + options.cy;
    if (!(u >= 0 && v >= 0 && u < w && v < h)) continue;
    const int iu = std::min(static_cast<int>(u), depth.cols - 1);
    const int iv = std::min(static_cast<int>(v), depth.rows - 1);
    const std::uint16_t d = depth.at<std::uint16_t>(iv, iu);
    if (!depth_valid(d)) continue;
    if (std::abs(p.z() - d / 1000.0) > options.depth_tolerance) continue;
    obs.push_back({i, Eigen::Vector2d(u, v)});
  }
  return obs;
}

// At most `cap` of an image's observations (0: all): those of the points of lowest
// visibility_rank, in their order.
void cap_observations(std::size_t cap, std::uint64_t seed, image_t image_id, const std::vector<Point3D>& points,
                      std::vector<Observation>* obs) {
  if (cap == 0 || obs->size() <= cap) return;
  std::vector<std::pair<std::uint64_t, std::size_t>> ranked(obs->size());
  for (std::size_t k = 0; k < obs->size(); ++k) {
    ranked[k] = {visibility_rank(seed, image_id, points[(*obs)[k].point].id), k};
  }
  std::nth_element(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(cap), ranked.end());
  std::vector<std::size_t> keep(cap);
  for (std::size_t k = 0; k < cap; ++k) keep[k] = ranked[k].second;
  std::sort(keep.begin(), keep.end());
  std::vector<Observation> kept;
  kept.reserve(cap);
  for (std::size_t k : keep) kept.push_back((*obs)[k]);
  obs->swap(kept);
}

// Each frame's observations after the cap, and how many points it saw before it.
struct FrameObservations {
  std::vector<std::vector<Observation>> kept;
  std::vector<std::size_t> visible_before_cap;

  std::size_t capped_images() const {
    std::size_t n = 0;
    for (std::size_t fi = 0; fi < kept.size(); ++fi) {
      if (visible_before_cap[fi] > kept[fi].size()) ++n;
    }
    return n;
  }
};

// Visibility of every frame's image against its own depth map (none for a frame without depth).
FrameObservations observe_points(const std::vector<Frame>& frames, const std::vector<Point3D>& points,
                                 const Scene& scene, const SevenScenesOptions& options) {
  std::vector<Eigen::Vector3d> xyz(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) xyz[i] = points[i].xyz;
  FrameObservations out;
  out.kept.resize(frames.size());
  out.visible_before_cap.assign(frames.size(), 0);
  util::parallel_for(frames.size(), static_cast<int>(options.num_threads), [&](std::size_t fi) {
    const Frame& f = frames[fi];
    if (!f.has_depth || xyz.empty()) return;
    const Image& image = scene.images.at(f.image_id);
    std::vector<Observation>& obs = out.kept[fi];
    obs = depth_checked_observations(f, image, xyz, options);
    out.visible_before_cap[fi] = obs.size();
    cap_observations(options.max_observations_per_image, options.seed, image.id, points, &obs);
  });
  return out;
}

// The observations into the images' points2D and the points' tracks, images in id order.
void add_observations(const std::vector<Frame>& frames, const FrameObservations& observations,
                      std::vector<Point3D>* points, Scene* scene) {
  for (std::size_t fi = 0; fi < frames.size(); ++fi) {
    Image& image = scene->images.at(frames[fi].image_id);
    for (const Observation& o : observations.kept[fi]) {
      Point3D& point = (*points)[o.point];
      Point2D p2;
      p2.xy = o.xy;
      p2.point3D_id = point.id;
      point.track.push_back({image.id, static_cast<point2D_t>(image.points2D.size())});
      image.points2D.push_back(p2);
    }
  }
}

// The points with a track into the scene, in id order; returns how many had none.
std::uint64_t add_observed_points(std::vector<Point3D>* points, Scene* scene) {
  std::uint64_t unobserved = 0;
  for (Point3D& p : *points) {
    if (p.track.empty()) {
      ++unobserved;
      continue;
    }
    const point3D_t id = p.id;
    scene->points3D[id] = std::move(p);
  }
  return unobserved;
}

std::string format_number(double v) {
  std::ostringstream ss;
  ss.precision(9);
  ss << v;
  return ss.str();
}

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

  // Points from the training frames' depth, observed by every frame whose depth agrees.
  std::uint64_t sparse_cells = 0;
  std::vector<Point3D> points =
      voxel_points(pool_depth_in_voxels(labelled, scene, options), options.min_voxel_samples, &sparse_cells);
  const FrameObservations observations = observe_points(labelled.frames, points, scene, options);
  add_observations(labelled.frames, observations, &points, &scene);
  const std::uint64_t unobserved = add_observed_points(&points, &scene);
  if (unobserved != 0) {
    // Their observations were all capped away or failed the depth test.
    meta.skipped["voxel point observed by no image"] = unobserved;
  }
  if (sparse_cells != 0) meta.skipped["voxel with fewer samples than min_voxel_samples"] = sparse_cells;
  note_import(options, labelled, observations.capped_images(), &meta);
  check_consistency(scene);
  return out;
}

}  // namespace geomloss::datasets
