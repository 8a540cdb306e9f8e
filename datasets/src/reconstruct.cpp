#include "geomloss/datasets/reconstruct.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "geomloss/sfm/colmap_io.h"
#include "geomloss/util/output_dirs.h"
#include "geomloss/util/parallel_for.h"
#include "geomloss/util/subprocess.h"

namespace geomloss::datasets {
namespace {

namespace fs = std::filesystem;

// One COLMAP run, its output in logs/STAGE.log. The Debian build links Qt: without a display it
// needs the offscreen platform.
// A matcher that printed its closing "Elapsed time:" line has written every match; COLMAP 3.8
// then and again never exits (its worker thread waits on a queue that was stopped), so it is
// given kExitGraceSeconds and then stopped, and the stopping is noted.
constexpr double kExitGraceSeconds = 30;

void run_colmap(const ReconstructOptions& o, const std::string& stage, std::vector<std::string> args,
                const fs::path& logs, std::vector<std::string>* notes = nullptr) {
  setenv("QT_QPA_PLATFORM", "offscreen", 0);
  std::vector<std::string> argv = {o.colmap, stage};
  argv.insert(argv.end(), args.begin(), args.end());
  util::ProcessOptions po;
  po.output = logs / (stage + ".log");
  po.null_stdin = true;
  po.search_path = true;
  if (notes != nullptr) {
    po.finished_marker = "Elapsed time:";
    po.exit_grace_seconds = kExitGraceSeconds;
  }
  util::ProcessResult r;
  try {
    r = util::run_process(argv, po);
  } catch (const std::system_error&) {
    throw std::runtime_error("cannot start '" + o.colmap + "' (COLMAP): install it (apt-get install colmap) or give "
                             "--colmap PATH");
  }
  if (r.killed_after_finishing) {
    notes->push_back(fmt::format("colmap {} finished its work but had not exited {:g} s later (COLMAP 3.8 sometimes "
                                 "hangs at its end): it was stopped and its results kept",
                                 stage, kExitGraceSeconds));
    return;
  }
  if (r.shell_status() != 0) {
    throw std::runtime_error(fmt::format("colmap {} failed (exit {}): see {}", stage, r.shell_status(),
                                         po.output.string()));
  }
}

}  // namespace

std::size_t count_photos(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    std::string ext = it->path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".bmp") ++n;
  }
  return n;
}

ReconstructResult reconstruct(const ReconstructOptions& o, const ReconstructHooks& hooks) {
  if (!fs::is_directory(o.images)) throw std::invalid_argument("--images " + o.images.string() + " is not a folder");
  if (o.matcher != "exhaustive" && o.matcher != "sequential") {
    throw std::invalid_argument("--matcher " + o.matcher + ": expected exhaustive or sequential");
  }
  ReconstructResult result;
  result.photos = count_photos(o.images);
  if (result.photos == 0) throw std::invalid_argument("no photo (.jpg, .png, .tif, .bmp) under " + o.images.string());
  // Before any work: the one overwrite rule (prepare_output_dir).
  util::prepare_output_dir(o.out, {"metadata.json", "model", "train.txt", "test.txt", "colmap"}, "a dataset",
                           o.overwrite);
  const fs::path work = o.out / "colmap", logs = work / "logs", database = work / "database.db",
                 sparse = work / "sparse", undistorted = work / "undistorted";
  fs::create_directories(logs);
  fs::create_directories(sparse);
  const std::string images = fs::absolute(o.images).string(), threads = std::to_string(util::resolve_threads(o.threads));

  const std::vector<std::string> stages = {"feature_extractor", o.matcher + "_matcher", "mapper", "image_undistorter"};
  const int count = static_cast<int>(stages.size());
  const auto timed = [&](int index, const std::function<void()>& f) {
    if (hooks.stage) hooks.stage(stages[static_cast<std::size_t>(index)], index + 1, count);
    const auto start = std::chrono::steady_clock::now();
    f();
    result.stage_seconds.emplace_back(stages[static_cast<std::size_t>(index)],
                                      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  };
  timed(0, [&] {
    std::vector<std::string> a = {"--database_path", database.string(), "--image_path", images,
                                  "--ImageReader.single_camera", o.single_camera ? "1" : "0",
                                  "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", threads};
    if (o.max_image_size > 0) a.insert(a.end(), {"--SiftExtraction.max_image_size", std::to_string(o.max_image_size)});
    if (o.max_features > 0) a.insert(a.end(), {"--SiftExtraction.max_num_features", std::to_string(o.max_features)});
    run_colmap(o, stages[0], a, logs);
  });
  timed(1, [&] {
    run_colmap(o, stages[1],
               {"--database_path", database.string(), "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads},
               logs, &result.notes);
  });
  timed(2, [&] {
    run_colmap(o, stages[2],
               {"--database_path", database.string(), "--image_path", images, "--output_path", sparse.string(),
                "--Mapper.num_threads", threads},
               logs);
  });
  // The model with the most registered photos (the mapper numbers them 0, 1, ...).
  std::vector<fs::path> models;
  for (const auto& entry : fs::directory_iterator(sparse)) {
    if (entry.is_directory() && sfm::detect_colmap_format(entry.path())) models.push_back(entry.path());
  }
  std::sort(models.begin(), models.end());
  result.models = models.size();
  for (const fs::path& m : models) {
    const std::size_t n = sfm::read_colmap_model(m).images.size();
    if (n > result.registered) {
      result.registered = n;
      result.model = m;
    }
  }
  if (result.registered == 0) {
    throw std::runtime_error(fmt::format("COLMAP registered none of the {} photos (see {}): too few matches between "
                                         "them; more overlap between photos, or --matcher sequential for video",
                                         result.photos, (logs / "mapper.log").string()));
  }
  timed(3, [&] {
    run_colmap(o, stages[3],
               {"--image_path", images, "--input_path", result.model.string(), "--output_path", undistorted.string(),
                "--output_type", "COLMAP"},
               logs);
  });

  ImportOptions io = o.import;
  io.format = SourceFormat::kColmap;
  io.input = undistorted / "sparse";
  io.images = undistorted / "images";
  io.threads = o.threads;
  result.imported = import_scene(io);
  result.imported.metadata.images_dir = "colmap/undistorted/images";  // relative: OUT can move
  result.imported.metadata.notes["reconstruction"] =
      fmt::format("COLMAP ({} matcher) registered {} of {} photos of {} in its largest of {} model(s), {}; undistorted "
                  "to pinhole cameras",
                  o.matcher, result.registered, result.photos, images, result.models, result.model.string());
  WriteDatasetOptions wo;
  wo.overwrite = o.overwrite;
  result.metadata = write_dataset(o.out, result.imported.scene, result.imported.split.train,
                                  result.imported.split.test, result.imported.metadata, wo);
  return result;
}

}  // namespace geomloss::datasets
