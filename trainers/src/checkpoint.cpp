#include "geomloss/trainers/checkpoint.h"

#include <cmath>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>  // getDefaultCPUGenerator
#include <torch/serialize/input-archive.h>
#include <torch/serialize/output-archive.h>

namespace geomloss::trainers {
namespace {

torch::Tensor string_tensor(const std::string& s) {
  auto t = torch::empty({static_cast<std::int64_t>(s.size())}, torch::kUInt8);
  if (!s.empty()) std::memcpy(t.data_ptr<std::uint8_t>(), s.data(), s.size());
  return t;
}

std::string tensor_string(const torch::Tensor& t) {
  const auto c = t.contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<std::uint8_t>()), c.numel());
}

void write_file_durably(const std::filesystem::path& file, const std::string& bytes) {
  const auto tmp = file.parent_path() / (file.filename().string() + ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp.string() + ": cannot create: " + std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(tmp.string() + ": write failed: " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    throw std::runtime_error(tmp.string() + ": cannot flush to disk: " + std::strerror(errno));
  }
  std::filesystem::rename(tmp, file);  // atomic on POSIX: old or new, never torn
}

}  // namespace

void save_checkpoint(const std::filesystem::path& file, PoseNetImpl& model,
                     torch::optim::Optimizer* optimizer, const CheckpointState& state) {
  torch::serialize::OutputArchive archive;
  torch::serialize::OutputArchive model_archive;
  model.save(model_archive);
  archive.write("model", model_archive);
  if (optimizer) {
    torch::serialize::OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive.write("optimizer", optimizer_archive);
  }
  archive.write("iteration", torch::tensor(state.iteration, torch::kInt64));
  archive.write("stage", torch::tensor(state.stage, torch::kInt64));
  archive.write("s_x", torch::tensor(state.s_x, torch::kFloat64));
  archive.write("s_q", torch::tensor(state.s_q, torch::kFloat64));
  if (!std::isnan(state.s_g)) archive.write("s_g", torch::tensor(state.s_g, torch::kFloat64));
  archive.write("settings", string_tensor(state.settings_json));
  {
    auto gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    archive.write("cpu_rng", gen.get_state());
  }
  std::ostringstream bytes;
  archive.save_to(bytes);
  std::filesystem::create_directories(file.parent_path());
  write_file_durably(file, bytes.str());
}

namespace {

CheckpointState load_archive(const std::function<void(torch::serialize::InputArchive&)>& open,
                             const std::string& name, PoseNetImpl& model, torch::optim::Optimizer* optimizer,
                             bool restore_rng) {
  CheckpointState state;
  try {
    torch::serialize::InputArchive archive;
    open(archive);
    torch::serialize::InputArchive model_archive;
    archive.read("model", model_archive);
    model.load(model_archive);
    if (optimizer) {
      torch::serialize::InputArchive optimizer_archive;
      archive.read("optimizer", optimizer_archive);
      optimizer->load(optimizer_archive);
    }
    // A fresh tensor per entry: read() into a defined tensor would set_() it in place.
    auto entry = [&](const char* name) {
      torch::Tensor t;
      archive.read(name, t);
      return t;
    };
    state.iteration = entry("iteration").item<std::int64_t>();
    state.stage = entry("stage").item<std::int64_t>();
    state.s_x = entry("s_x").item<double>();
    state.s_q = entry("s_q").item<double>();
    if (torch::Tensor s_g; archive.try_read("s_g", s_g)) state.s_g = s_g.item<double>();
    state.settings_json = tensor_string(entry("settings"));
    if (restore_rng) {
      const torch::Tensor rng = entry("cpu_rng");
      auto gen = at::detail::getDefaultCPUGenerator();
      std::lock_guard<std::mutex> lock(gen.mutex());
      gen.set_state(rng);
    }
  } catch (const c10::Error& e) {
    throw std::runtime_error(name + ": not a checkpoint of this network (" + e.msg() + ")");
  }
  return state;
}

}  // namespace

CheckpointState load_checkpoint(const std::filesystem::path& file, PoseNetImpl& model,
                                torch::optim::Optimizer* optimizer, bool restore_rng) {
  return load_archive([&](torch::serialize::InputArchive& a) { a.load_from(file.string()); }, file.string(), model,
                      optimizer, restore_rng);
}

CheckpointState load_checkpoint_bytes(const std::string& bytes, const std::string& name, PoseNetImpl& model,
                                      torch::optim::Optimizer* optimizer, bool restore_rng) {
  return load_archive(
      [&](torch::serialize::InputArchive& a) {
        std::istringstream in(bytes);
        a.load_from(in);
      },
      name, model, optimizer, restore_rng);
}

std::string checkpoint_settings(const std::filesystem::path& file) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(file.string());
    torch::Tensor t;
    archive.read("settings", t);
    return tensor_string(t);
  } catch (const c10::Error& e) {
    throw std::runtime_error(file.string() + ": not a geomloss checkpoint (" + e.msg() + ")");
  }
}

std::filesystem::path resolve_checkpoint(const std::filesystem::path& run_or_file) {
  if (std::filesystem::is_regular_file(run_or_file)) return run_or_file;
  for (const char* name : {"final.pt", "latest.pt"}) {
    const auto p = run_or_file / "checkpoints" / name;
    if (std::filesystem::is_regular_file(p)) return p;
  }
  throw std::runtime_error(run_or_file.string() + ": no checkpoint (expected a .pt file, or a run "
                           "directory with checkpoints/final.pt or checkpoints/latest.pt)");
}

}  // namespace geomloss::trainers
