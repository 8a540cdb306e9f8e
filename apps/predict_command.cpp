// `geomloss predict`: poses for photos that belong to no dataset (unlabelled), from a trained run,
// written in the dataset's original frame as CSV and/or COLMAP images.txt
// (evaluation/predictions.h), the files `geomloss eval --predictions` reads.
#include <algorithm>
#include <cctype>
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <torch/utils.h>

#include "commands.h"
#include "geomloss/datasets/dataset.h"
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
  std::string run, images, data, split, device = "cpu";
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

void run_predict(const PredictOptions& o) {
  for (const std::string& out : o.out) {
    const std::string ext = fs::path(out).extension().string();
    if (ext != ".csv" && ext != ".txt") {
      throw std::invalid_argument("predict: --out " + out + ": expected a .csv (CSV) or .txt (COLMAP images.txt) file");
    }
  }
  if (o.images.empty() == o.split.empty()) {
    throw std::invalid_argument("predict: give --images DIR (a folder of photos) or --split train|test (the photos of "
                                "a split of --data), one of the two");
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
  const auto photos = o.split.empty() ? list_photos(o.images) : split_photos(datasets::read_dataset(data), o.split);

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
    if (fs::path(file).extension() == ".csv") ev::write_predictions_csv(file, out);
    else ev::write_predictions_images_txt(file, out);
  }
  std::cout << fmt::format("predict: {} photos of {} with {}\n", out.size(),
                           o.split.empty() ? o.images : "the " + o.split + " split of " + data.string(),
                           run.checkpoint.string());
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
  cmd->add_option("--split", o->split,
                  "Instead of --images: the photos of this split of --data (from its images_dir), named as the split "
                  "names them, so `eval --predictions` scores the file as it scores a run")
      ->check(CLI::IsMember({"train", "test"}))
      ->excludes(images);
  cmd->add_option("--out", o->out,
                  "File to write, by its extension: .csv (image,x,y,z,qw,qx,qy,qz,inference_ms) or .txt (COLMAP "
                  "images.txt); repeatable")
      ->required();
  cmd->add_option("--data", o->data, "The dataset the run was trained on, for its frame (default: the run's --data)");
  cmd->add_option("--batch", o->batch, "Images per forward pass")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--device", o->device, "cpu, or cuda[:N] with a CUDA build of LibTorch")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads for the network (0: LibTorch's default)")->capture_default_str();
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_predict(*o); });
}

}  // namespace geomloss::apps
