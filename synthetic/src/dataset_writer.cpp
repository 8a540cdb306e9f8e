#include "geomloss/synthetic/dataset_writer.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "geomloss/synthetic/contact_sheet.h"
#include "trajectory.h"
#include "geomloss/util/parallel_for.h"

namespace geomloss::synthetic {

namespace fs = std::filesystem;

namespace {

using detail::kPi;

// Like "%.6g", without the locale (the notes must be the same bytes everywhere).
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

bool is_dir_with_entries(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && !fs::is_empty(p, ec);
}

// Removes what an earlier run of this writer left in DIR: images/<train|test>_K/frameNNNNN.png
// (then the folders if empty) and preview.png. Nothing else is touched.
void remove_own_files(const fs::path& dir) {
  static const std::regex sequence_re("(train|test)_[0-9]+");
  static const std::regex frame_re("frame[0-9]+\\.png");
  const fs::path images = dir / "images";
  if (fs::is_directory(images)) {
    for (const auto& seq : fs::directory_iterator(images)) {
      if (!seq.is_directory() || !std::regex_match(seq.path().filename().string(), sequence_re)) continue;
      for (const auto& f : fs::directory_iterator(seq.path())) {
        if (f.is_regular_file() && std::regex_match(f.path().filename().string(), frame_re)) fs::remove(f.path());
      }
      if (fs::is_empty(seq.path())) fs::remove(seq.path());
    }
    if (fs::is_empty(images)) fs::remove(images);
  }
  fs::remove(dir / "preview.png");
}

}  // namespace

std::string frame_image_name(const Sequence& sequence, std::size_t position) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame%05zu.png", position);
  return sequence.name + "/" + buf;
}

std::string nuisance_summary(const Nuisances& n) {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ", ";
    s += name;
  };
  add(n.lighting, "lighting");
  add(n.noise, "noise");
  add(n.motion_blur, "motion blur");
  add(n.occluders, "occluders");
  return s.empty() ? "none" : s;
}

datasets::ImportedScene make_sfm_scene(const SyntheticDataset& ds, const Camera& camera,
                                  const std::vector<RenderedFrame>& frames) {
  if (camera.width <= 0 || camera.height <= 0) {
    throw std::invalid_argument("make_sfm_scene: the camera is " + std::to_string(camera.width) + " x " +
                                std::to_string(camera.height));
  }
  datasets::ImportedScene out;
  sfm::Scene& scene = out.scene;
  sfm::Camera cam;
  cam.id = 1;
  cam.model = sfm::CameraModelId::kPinhole;
  cam.width = static_cast<std::uint64_t>(camera.width);
  cam.height = static_cast<std::uint64_t>(camera.height);
  cam.params = {camera.fx, camera.fy, camera.cx, camera.cy};
  scene.cameras.emplace(cam.id, cam);

  std::vector<std::vector<sfm::TrackElement>> tracks(ds.points.size());
  for (const RenderedFrame& rf : frames) {
    if (rf.frame.index < 0) {
      throw std::invalid_argument("make_sfm_scene: frame index " + std::to_string(rf.frame.index) + " is negative");
    }
    sfm::Image image;
    image.id = static_cast<sfm::image_t>(rf.frame.index) + 1;
    image.name = rf.name;
    image.camera_id = cam.id;
    image.q = rf.frame.pose.q;
    image.set_centre(rf.frame.pose.centre);
    image.points2D.reserve(rf.observations.size());
    for (const Observation& o : rf.observations) {
      if (o.point >= ds.points.size()) {
        throw std::invalid_argument("make_sfm_scene: " + rf.name + " observes point " + std::to_string(o.point) +
                                    " of " + std::to_string(ds.points.size()));
      }
      sfm::Point2D p;
      p.xy = Eigen::Vector2d(o.u, o.v);
      p.point3D_id = static_cast<sfm::point3D_t>(o.point) + 1;
      tracks[o.point].push_back({image.id, static_cast<sfm::point2D_t>(image.points2D.size())});
      image.points2D.push_back(p);
    }
    if (!scene.images.emplace(image.id, std::move(image)).second) {
      throw std::invalid_argument("make_sfm_scene: frame index " + std::to_string(rf.frame.index) +
                                  " appears twice");
    }
    (rf.test ? out.split.test : out.split.train).push_back(rf.name);
  }
  std::uint64_t dropped = 0;
  for (std::size_t k = 0; k < ds.points.size(); ++k) {
    if (tracks[k].empty()) {
      ++dropped;
      continue;
    }
    sfm::Point3D p;
    p.id = static_cast<sfm::point3D_t>(k) + 1;
    p.xyz = ds.points[k].position;
    p.rgb = ds.points[k].colour;
    p.error = 0;
    p.track = std::move(tracks[k]);
    std::sort(p.track.begin(), p.track.end(), [](const sfm::TrackElement& a, const sfm::TrackElement& b) {
      return a.image_id != b.image_id ? a.image_id < b.image_id : a.point2D_idx < b.point2D_idx;
    });
    scene.points3D.emplace(p.id, std::move(p));
  }

  datasets::DatasetMetadata& m = out.metadata;
  m.source_format = datasets::SourceFormat::kSynthetic;
  m.source_path = "synthetic:" + ds.name;
  m.images_dir = "images";
  m.units = "metres";
  if (ds.threshold_m > 0 && ds.threshold_deg > 0) m.accuracy_threshold = datasets::AccuracyThreshold{ds.threshold_m, ds.threshold_deg};
  if (dropped != 0) m.skipped["point never observed"] = dropped;
  const double hfov = 2 * std::atan(0.5 * camera.width / camera.fx) * 180 / kPi;
  m.notes["camera"] = "PINHOLE " + std::to_string(camera.width) + " x " + std::to_string(camera.height) +
                      ", fx " + num(camera.fx) + ", fy " + num(camera.fy) + ", cx " + num(camera.cx) + ", cy " +
                      num(camera.cy) + " (horizontal field of view " + num(hfov) + " deg), no distortion";
  m.notes["pixels"] =
      "COLMAP's convention: the top-left pixel's centre is (0.5, 0.5); observations are exact projections";
  m.notes["pose"] = "label pose = the camera pose at the middle of the exposure";
  m.notes["world"] = "metric, right-handed, z up, ground / floor at z = 0; scene bounds x [" +
                     num(ds.scene.bounds_min().x()) + ", " + num(ds.scene.bounds_max().x()) + "] y [" +
                     num(ds.scene.bounds_min().y()) + ", " + num(ds.scene.bounds_max().y()) + "] z [" +
                     num(ds.scene.bounds_min().z()) + ", " + num(ds.scene.bounds_max().z()) + "] m";
  m.notes["points"] = std::to_string(ds.points.size()) + " sampled on texture corners, " +
                      std::to_string(scene.points3D.size()) + " observed by at least one image (ids: index + 1)";
  // Images per sequence, in sequence order.
  std::string train_seq, test_seq;
  std::map<std::string, std::size_t> per_sequence;
  std::vector<std::pair<std::string, bool>> order;
  for (const RenderedFrame& rf : frames) {
    const std::string seq = rf.name.substr(0, rf.name.find('/'));
    if (per_sequence[seq]++ == 0) order.emplace_back(seq, rf.test);
  }
  for (const auto& [seq, test] : order) {
    std::string& s = test ? test_seq : train_seq;
    s += (s.empty() ? "" : ", ") + seq + " " + std::to_string(per_sequence[seq]);
  }
  m.notes["split"] = "train: the training sequences' images (" + (train_seq.empty() ? "none" : train_seq) +
                     "); test: the test sequences' images, on distinct paths (" +
                     (test_seq.empty() ? "none" : test_seq) + ")";
  return out;
}

WrittenSyntheticDataset write_synthetic_dataset(const fs::path& dir, const SyntheticDataset& ds,
                                                const DatasetWriterOptions& options) {
  const Camera camera = options.camera.width > 0 && options.camera.height > 0 ? options.camera : ds.camera;
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0) || !(camera.fy > 0)) {
    throw std::invalid_argument("write_synthetic_dataset: the camera is " + std::to_string(camera.width) + " x " +
                                std::to_string(camera.height) + " with fx " + num(camera.fx));
  }
  // The frames, training sequences first as the presets order them; the split follows the flag.
  std::vector<RenderedFrame> frames;
  std::set<int> indices;
  bool any_train = false;
  for (const Sequence& seq : ds.sequences) {
    for (std::size_t k = 0; k < seq.frames.size(); ++k) {
      RenderedFrame rf;
      rf.frame = seq.frames[k];
      rf.name = frame_image_name(seq, k);
      rf.test = seq.test;
      if (!indices.insert(rf.frame.index).second) {
        throw std::invalid_argument("write_synthetic_dataset: frame index " + std::to_string(rf.frame.index) +
                                    " appears twice");
      }
      any_train = any_train || !seq.test;
      frames.push_back(std::move(rf));
    }
  }
  if (!any_train) throw std::invalid_argument("write_synthetic_dataset: no training frames to render");

  // Refuse before any work if DIR is taken.
  const fs::path images = dir / "images";
  if (!options.overwrite) {
    if (fs::exists(dir / "metadata.json") || fs::exists(dir / "model") || is_dir_with_entries(images) ||
        fs::exists(dir / "preview.png")) {
      throw std::runtime_error(dir.string() +
                               " already holds a dataset or images (metadata.json, model/, images/ or "
                               "preview.png); choose another folder or overwrite");
    }
  } else {
    remove_own_files(dir);
  }
  for (const Sequence& seq : ds.sequences) {
    if (!seq.frames.empty()) fs::create_directories(images / seq.name);
  }

  // Which frames go on the preview: evenly spread over all frames.
  std::vector<std::size_t> preview_of(frames.size(), SIZE_MAX);
  std::size_t n_preview = 0;
  if (options.preview_images > 0) {
    const std::size_t m = std::min(frames.size(), static_cast<std::size_t>(options.preview_images));
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t i = std::min(frames.size() - 1, (2 * k + 1) * frames.size() / (2 * m));
      if (preview_of[i] == SIZE_MAX) preview_of[i] = n_preview++;
    }
  }
  std::vector<RgbImage> preview(n_preview);

  // Frames in parallel, each render on one thread, when there are enough frames; else rows
  // in parallel. The bytes are the same either way.
  const int workers = util::resolve_threads(options.render.threads);
  const bool per_frame = frames.size() >= static_cast<std::size_t>(workers) && workers > 1;
  RenderOptions render_options = options.render;
  render_options.threads = per_frame ? 1 : workers;
  std::mutex progress_mutex;
  std::size_t done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  util::parallel_for(static_cast<int>(frames.size()), per_frame ? workers : 1, [&](int i) {
    RenderedFrame& rf = frames[static_cast<std::size_t>(i)];
    const Render r = render(ds.scene, camera, rf.frame, render_options);
    rf.observations = visible_points(ds.scene, ds.points, camera, rf.frame, r, options.visibility);
    write_png((images / rf.name).string(), r.image);
    if (preview_of[static_cast<std::size_t>(i)] != SIZE_MAX) preview[preview_of[static_cast<std::size_t>(i)]] = r.image;
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.progress) options.progress(done, frames.size());
  });
  WrittenSyntheticDataset result;
  result.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.images = frames.size();

  if (n_preview > 0) {
    const int columns = static_cast<int>(std::min<std::size_t>(4, n_preview));
    result.preview = dir / "preview.png";
    write_png(result.preview.string(), contact_sheet(preview, columns, 4, 320));
  }

  datasets::ImportedScene imported = make_sfm_scene(ds, camera, frames);
  datasets::DatasetMetadata metadata = std::move(imported.metadata);
  if (!options.source_path.empty()) metadata.source_path = options.source_path;
  metadata.notes["nuisances"] = nuisance_summary(options.render.nuisances);
  for (const auto& [key, value] : options.notes) metadata.notes[key] = value;
  datasets::WriteDatasetOptions write_options;
  write_options.overwrite = options.overwrite;
  result.metadata =
      datasets::write_dataset(dir, imported.scene, imported.split.train, imported.split.test, metadata, write_options);
  return result;
}

}  // namespace geomloss::synthetic
