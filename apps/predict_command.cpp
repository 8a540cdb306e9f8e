// `geomloss predict`: poses for photos that belong to no dataset (unlabelled), from a trained run,
// written in the dataset's original frame as CSV and/or COLMAP images.txt
// (evaluation/predictions.h), the files `geomloss eval --predictions` reads, or for benchmarks as a
// kapture trajectories.txt or visual-localization submission lines.
#include <algorithm>
#include <cctype>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <torch/utils.h>

#include "commands.h"
#include "geomloss/datasets/dataset.h"
#include "geomloss/datasets/kapture.h"
#include "geomloss/datasets/splits.h"
#include "geomloss/evaluation/predictions.h"
#include "geomloss/trainers/prediction.h"
#include "progress.h"
#include "torch_commands.h"

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;
namespace tr = geomloss::trainers;
namespace ev = geomloss::evaluation;

struct PredictOptions {
  std::string run, images, data, split, kapture, format, visloc_names = "path", device = "cpu";
  std::vector<std::string> out;
  int batch = 1;
  int threads = 0;
  bool quiet = false;
};

bool is_photo(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

// The photos under DIR (sub-folders too), named by their path relative to DIR, in byte order.
std::vector<tr::PhotoFile> list_photos(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::invalid_argument("predict: --images " + dir.string() + " is not a folder");
  std::vector<tr::PhotoFile> photos;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && is_photo(entry.path())) {
      photos.push_back({fs::relative(entry.path(), dir).generic_string(), entry.path()});
    }
  }
  std::sort(photos.begin(), photos.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  if (photos.empty()) throw std::invalid_argument("predict: no .png, .jpg or .jpeg file under " + dir.string());
  return photos;
}

// The photos of a split of the dataset, from its images_dir, named as the split names them.
std::vector<tr::PhotoFile> split_photos(const datasets::Dataset& dataset, const std::string& split) {
  datasets::require_split_photos(dataset, split);
  std::vector<tr::PhotoFile> photos;
  for (sfm::image_t id : datasets::split_ids(dataset, split)) {
    const std::string& name = dataset.scene.images.at(id).name;
    photos.push_back({name, dataset.images_path() / name});
  }
  return photos;
}

// The photos of a kapture's camera records (under its sensors/records_data), named by image_path.
std::vector<tr::PhotoFile> kapture_photos(const std::vector<datasets::KaptureRecord>& records, const fs::path& kapture) {
  std::vector<tr::PhotoFile> photos;
  for (const datasets::KaptureRecord& r : records) photos.push_back({r.path, kapture / "sensors" / "records_data" / r.path});
  if (photos.empty()) throw std::invalid_argument("predict: " + kapture.string() + " has no camera records");
  return photos;
}

// A file's format: --format, else its extension (.csv CSV, .txt COLMAP images.txt).
std::string format_of(const PredictOptions& o, const std::string& out) {
  if (!o.format.empty()) return o.format;
  const std::string ext = fs::path(out).extension().string();
  if (ext == ".csv") return "csv";
  if (ext == ".txt") return "colmap";
  throw std::invalid_argument("predict: --out " + out +
                              ": expected a .csv (CSV) or .txt (COLMAP images.txt) file, or give --format");
}

// World-to-camera lines of kapture's trajectories.txt, one per record posed.
std::vector<datasets::KaptureTrajectory> kapture_trajectories(const std::vector<datasets::KaptureRecord>& records,
                                                              const std::vector<ev::Prediction>& poses) {
  std::vector<datasets::KaptureTrajectory> out;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!poses[i].localized) continue;
    sfm::Image image;
    const Eigen::Vector4d q = poses[i].q.normalized();
    image.q = {q[0], q[1], q[2], q[3]};
    image.set_centre(poses[i].centre);
    datasets::KaptureTrajectory t;
    t.timestamp = records[i].timestamp;
    t.device_id = records[i].sensor_id;
    t.world_to_device.q = q;
    t.world_to_device.t = image.t;
    out.push_back(std::move(t));
  }
  return out;
}

void run_predict(const PredictOptions& o) {
  const int sources = !o.images.empty() + !o.split.empty() + !o.kapture.empty();
  if (sources != 1) {
    throw std::invalid_argument("predict: give --images DIR (a folder of photos), --split train|test (the photos of "
                                "a split of --data) or --kapture DIR (the camera records of a kapture), one of them");
  }
  for (const std::string& out : o.out) {
    if (format_of(o, out) == "kapture" && o.kapture.empty()) {
      throw std::invalid_argument("predict: --format kapture writes each record's timestamp and camera: pose the photos "
                                  "of --kapture DIR");
    }
  }
  if (o.threads > 0) torch::set_num_threads(o.threads);
  tr::LoadedRun run = tr::load_run(o.run, o.device);
  const fs::path data = o.data.empty() ? run.settings.data : fs::path(o.data);
  const fs::path metadata = data / "metadata.json";
  if (!fs::exists(metadata)) {
    throw std::invalid_argument("predict: " + metadata.string() + " does not exist: give --data DIR, the dataset the run "
                                "was trained on (its frame_offset turns the network's centred poses into the model's frame)");
  }
  const Eigen::Vector3d offset = datasets::read_dataset_metadata(metadata).frame_offset;
  const std::vector<datasets::KaptureRecord> records =
      o.kapture.empty() ? std::vector<datasets::KaptureRecord>() : datasets::read_kapture_camera_records(o.kapture);
  const auto photos = !o.kapture.empty() ? kapture_photos(records, o.kapture)
                      : o.split.empty()  ? list_photos(o.images)
                                         : split_photos(datasets::read_dataset(data), o.split);

  std::unique_ptr<ProgressLine> bar;
  tr::PredictOptions po;
  po.batch = o.batch;
  po.progress = [&](std::size_t done, std::size_t total) {
    if (o.quiet) return;
    if (!bar) bar = std::make_unique<ProgressLine>("predict", "predicted", "images", "img/s", total);
    bar->update(done);
  };
  const std::vector<tr::Prediction> poses = tr::predict_photos(run, photos, po);
  if (bar) bar->finish();
  std::vector<ev::Prediction> out;
  for (const tr::Prediction& p : poses) {
    ev::Prediction e;
    e.image = p.name;
    e.centre = p.centre + offset;  // back to the model's frame
    e.q = p.q;
    e.inference_ms = p.inference_ms;
    out.push_back(std::move(e));
  }
  for (const std::string& file : o.out) {
    const std::string format = format_of(o, file);
    if (format == "csv") ev::write_predictions_csv(file, out);
    else if (format == "colmap") ev::write_predictions_images_txt(file, out);
    else if (format == "visloc") ev::write_predictions_visloc(file, out, o.visloc_names == "basename");
    else datasets::write_kapture_trajectories(file, kapture_trajectories(records, out));
  }
  const std::string source = !o.kapture.empty() ? "the camera records of " + o.kapture
                             : o.split.empty()  ? o.images
                                                : "the " + o.split + " split of " + data.string();
  std::cout << fmt::format("predict: {} photos of {} with {}\n", out.size(), source, run.checkpoint.string());
  for (const std::string& file : o.out) std::cout << "  written: " << file << "\n";
}

}  // namespace

void add_predict_command(CLI::App& app) {
  auto o = std::make_shared<PredictOptions>();
  CLI::App* cmd = app.add_subcommand("predict", torch_command_description("predict"));
  cmd->add_option("--run", o->run, "Run directory (its final checkpoint) or a checkpoint file")->required();
  CLI::Option* images =
      cmd->add_option("--images", o->images, "Folder of photos (.png, .jpg, .jpeg; sub-folders too), named by their relative path")
          ->check(CLI::ExistingDirectory);
  CLI::Option* split = cmd->add_option("--split", o->split,
                  "Instead of --images: the photos of this split of --data (from its images_dir), named as the split "
                  "names them, so `eval --predictions` scores the file as it scores a run")
      ->check(CLI::IsMember({"train", "test"}))
      ->excludes(images);
  cmd->add_option("--kapture", o->kapture,
                  "Instead of --images: the photos of a kapture's camera records (sensors/records_camera.txt, under "
                  "sensors/records_data), named by their image_path; needed by --format kapture")
      ->check(CLI::ExistingDirectory)
      ->excludes(images)
      ->excludes(split);
  cmd->add_option("--out", o->out,
                  "File to write, in --format, else by its extension: .csv (image,x,y,z,qw,qx,qy,qz,inference_ms) or "
                  ".txt (COLMAP images.txt); repeatable")
      ->required();
  cmd->add_option("--format", o->format,
                  "Format of every --out: csv, colmap (images.txt), kapture (trajectories.txt of the --kapture records: "
                  "timestamp, camera, world to camera) or visloc (benchmark submission lines: name qw qx qy qz tx ty "
                  "tz, world to camera); default: by each file's extension")
      ->check(CLI::IsMember({"csv", "colmap", "kapture", "visloc"}));
  cmd->add_option("--visloc-names", o->visloc_names,
                  "visloc: each line's name, the photo's 'path' as named, or its 'basename' (Aachen's submissions)")
      ->check(CLI::IsMember({"path", "basename"}))
      ->capture_default_str();
  cmd->add_option("--data", o->data, "The dataset the run was trained on, for its frame (default: the run's --data)");
  cmd->add_option("--batch", o->batch, "Images per forward pass")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--device", o->device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the network (0: LibTorch's default)")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_predict(*o); });
}

}  // namespace geomloss::apps
