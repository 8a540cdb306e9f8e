#include "step_runner.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "sibling_binary.h"

extern char** environ;

namespace geomloss::apps {
namespace {

namespace fs = std::filesystem;

// The steps run through geomloss, not this process's geomloss-torch, so the steps that need no
// LibTorch (synth, localize, tables) do not load it; train and eval get handed on.
std::string step_binary() {
  const fs::path light = sibling_binary("geomloss");
  return fs::exists(light) ? light.string() : running_binary().string();
}

std::string join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

StepRunner::StepRunner(bool force) : force_(force), exe_(step_binary()) {}

const StepRecord& StepRunner::run(const std::string& name, const std::vector<std::string>& args,
                                  const fs::path& out, const fs::path& done_file) {
  StepRecord r;
  r.name = name;
  r.command = "geomloss " + join(args);
  const fs::path stamp = out / ".step-command";
  if (!force_ && fs::exists(done_file) && read_text(stamp) == r.command) {
    r.cached = true;
    std::cerr << "[cached] " << r.command << "\n";
    records_.push_back(r);
    return records_.back();
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  std::cerr << "$ " << r.command << "\n";
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::string> storage{exe_};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, exe_.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    throw std::runtime_error("cannot start " + exe_);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!fs::exists(done_file)) {
    throw std::runtime_error(fmt::format("step '{}' failed (exit {}): {}", name, r.exit_code, r.command));
  }
  fs::create_directories(out);
  std::ofstream(stamp) << r.command;
  records_.push_back(r);
  return records_.back();
}

}  // namespace geomloss::apps
