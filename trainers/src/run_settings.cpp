#include "run_settings.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "geomloss/norms.h"
#include "geomloss/trainers/posenet.h"
#include "geomloss/trainers/train_option_table.h"
#include "geomloss/trainers/training.h"
#include "run_files.h"

namespace geomloss::trainers {

ReprojectionPoints reprojection_points_of(const TrainSettings& s) {
  ReprojectionPoints p = reprojection_points(s.reprojection_clip, s.reprojection_bounds, s.reprojection_mean);
  p.margin = s.margin;
  return p;
}

std::string status_name(RunStatus status) {
  switch (status) {
    case RunStatus::kFinished: return "finished";
    case RunStatus::kNotConverged: return "not_converged";
    case RunStatus::kDiverged: return "diverged";
    case RunStatus::kStopped: return "stopped";
  }
  return "unknown";
}

RunStatus parse_status(const std::string& name) {
  for (RunStatus s : {RunStatus::kFinished, RunStatus::kNotConverged, RunStatus::kDiverged, RunStatus::kStopped}) {
    if (status_name(s) == name) return s;
  }
  throw std::invalid_argument("unknown run status '" + name +
                              "' (expected finished, not_converged, diverged or stopped)");
}

TrainSettings read_run_settings(const std::filesystem::path& run_dir) {
  const auto file = run_dir / "settings.json";
  try {
    return TrainSettings::from_json(detail::read_json_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not the settings of a geomloss run (" + e.what() + ")");
  }
}

std::optional<RunStatus> read_run_status(const std::filesystem::path& run_dir) {
  std::ifstream in(run_dir / "summary.json");
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("status") || !j["status"].is_string()) return std::nullopt;
  try {
    return parse_status(j["status"].get<std::string>());
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

void validate(const TrainSettings& s) {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (s.data.empty()) fail("--data is required");
  if (s.out.empty()) fail("--out is required");
  if (s.batch <= 0) fail("--batch must be positive");
  if (!(s.lr > 0)) fail("--lr must be positive");
  if (s.iterations < 0 || s.epochs < 0) fail("--iterations and --epochs must not be negative");
  if (s.iterations == 0 && !(s.epochs > 0)) fail("give --iterations N or --epochs N");
  if (s.crop < 32) fail("--crop must be at least 32");
  if (s.resize < s.crop) fail("--resize must be at least --crop");
  if (s.log_every <= 0 || s.checkpoint_every <= 0) fail("--log-every and --checkpoint-every must be positive");
  if (s.two_step && s.loss != LossKind::kReprojection) fail("--two-step is sigma then reprojection: use it with --loss reprojection");
  if (s.two_step && !s.init.empty()) fail("--two-step trains its own sigma stage: do not combine it with --init");
  if (s.finetune_iterations < 0) fail("--finetune-iterations must not be negative");
  if (s.finetune_iterations > 0 && !s.two_step) {
    fail("--finetune-iterations is the length of --two-step's reprojection stage: use it with --two-step");
  }
  if (!(s.color_jitter >= 0 && s.color_jitter <= 1)) fail("--color-jitter must be in [0, 1]");
  if (!(s.lr_drop >= 0 && s.lr_drop < 1)) fail("--lr-drop must be in [0, 1)");
  if (s.lr_drop > 0 && s.until_converged) {
    fail("--lr-drop needs each stage's length: it cannot be combined with --until-converged");
  }
  if (!(s.s_lr >= 0)) fail("--s-lr must not be negative (0: the same rate as --lr)");
  if (std::isinf(s.s_g_init)) fail("--s-g-init must be finite");
  if (s.patience <= 0) fail("--patience must be positive");
  if (!(s.min_improvement >= 0 && s.min_improvement < 1)) fail("--min-improvement must be in [0, 1)");
  if (s.device != "cpu" && s.device.rfind("cuda", 0) != 0) fail("--device must be cpu or cuda[:N]");
  parse_backbone(s.backbone);
  geomloss::Norm::parse(s.norm);
  reprojection_points_of(s);
}

TrainSettings effective_settings(const TrainSettings& given, bool resume) {
  const auto& run_dir = given.out;
  if (!resume) {
    if (std::filesystem::exists(run_dir / "settings.json")) {
      throw std::runtime_error(run_dir.string() + " already holds a run (settings.json): pass --resume to "
                               "continue it, --overwrite to replace it, or choose another --out");
    }
    return given;
  }
  TrainSettings stored = read_run_settings(run_dir);
  // What the option table lets a resume change; the budget only when one is given.
  for (const TrainOption& o : train_option_table()) {
    if (o.resume_may_change && o.name != "iterations" && o.name != "epochs") o.set(stored, o.get(given));
  }
  if (given.iterations > 0 || given.epochs > 0) {
    stored.iterations = given.iterations;
    stored.epochs = given.epochs;
  }
  return stored;
}

// The settings every rank of a data-parallel run trains with. Rank 0 decides them as one
// process would (a resume reads its run directory); the others take rank 0's when resuming
// (their own run directory may not exist on their machine), else keep their own, which
// agree_on_settings then compares with rank 0's.
TrainSettings distributed_settings(const TrainSettings& given, bool resume, Communicator& comm) {
  TrainSettings mine = comm.rank() == 0 ? effective_settings(given, resume) : given;
  const nlohmann::json decided = {{"resume", resume}, {"settings", mine.to_json()}};
  const nlohmann::json rank0 = nlohmann::json::parse(comm.broadcast_bytes(comm.rank() == 0 ? decided.dump() : ""));
  if (comm.rank() == 0 || !resume || !rank0["resume"].get<bool>()) return mine;
  TrainSettings s = TrainSettings::from_json(rank0["settings"]);
  // This rank's own files, threads and device (rank 0's dataset path: the data it resumes on).
  for (const TrainOption& o : train_option_table()) {
    if (o.rank_local && o.name != "data") o.set(s, o.get(given));
  }
  return s;
}

// Throws on every rank when the ranks' settings differ in anything but where their files
// are and how many threads and which device they use, naming each difference.
void agree_on_settings(const TrainSettings& settings, bool resume, Communicator& comm) {
  nlohmann::json mine = settings.to_json();
  for (const TrainOption& o : train_option_table()) {
    if (o.rank_local) mine.erase(o.json_key());
  }
  mine["resume"] = resume;
  const std::vector<std::string> all = comm.all_gather_text(mine.dump());
  const nlohmann::json rank0 = nlohmann::json::parse(all[0]);
  std::ostringstream differences;
  std::size_t n = 0;
  for (int k = 1; k < comm.world_size(); ++k) {
    const nlohmann::json other = nlohmann::json::parse(all[static_cast<std::size_t>(k)]);
    for (const auto& [name, value] : rank0.items()) {
      const nlohmann::json theirs = other.contains(name) ? other[name] : nlohmann::json();
      if (theirs == value) continue;
      differences << (n++ > 0 ? "; " : "") << "rank " << k << " has " << name << " = " << theirs.dump()
                  << ", rank 0 " << value.dump();
    }
  }
  if (n > 0) {
    throw std::runtime_error("the ranks of this data-parallel run disagree: " + differences.str() +
                             " (start every rank with the same options and the same dataset)");
  }
}

// Intra-op threads when --threads is 0, as LibTorch's own default (OpenMP's) picks them:
// OMP_NUM_THREADS where it is set (torchrun and `geomloss launch` set it for their ranks; ctest
// for tests that run beside others), else all cores for one process and its share of them for a
// rank of a data-parallel run. A value that is not a count from 1 to kMaxThreads is ignored with
// a warning (OpenMP warns about non-numbers too), rather than starting a million threads; of a
// list ("4,2", nested levels) the first counts.
int default_threads(const Communicator* comm) {
  constexpr long kMaxThreads = 1024;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (const char* omp = std::getenv("OMP_NUM_THREADS"); omp != nullptr && *omp != '\0') {
    errno = 0;
    char* end = nullptr;
    const long n = std::strtol(omp, &end, 10);
    if (errno == 0 && end != omp && (*end == '\0' || *end == ',') && n >= 1 && n <= kMaxThreads) return static_cast<int>(n);
    std::cerr << "geomloss: warning: OMP_NUM_THREADS=" << omp << " is not a thread count from 1 to " << kMaxThreads
              << "; ignoring it\n";
  }
  if (comm == nullptr) return cores;
  return std::max(1, cores / std::max(1, comm->options().local_world_size));
}

void check_same_dataset(const TrainSettings& settings, const std::string& network_fingerprint,
                        const std::string& fingerprint, const std::string& what) {
  if (network_fingerprint.empty() || network_fingerprint == fingerprint || settings.allow_other_dataset) return;
  throw std::runtime_error(what + " was trained on a dataset with fingerprint " + network_fingerprint + ", but " +
                           settings.data.string() + " has fingerprint " + fingerprint +
                           " (other images, labels or split); pass --allow-other-dataset to use it anyway");
}

}  // namespace geomloss::trainers
