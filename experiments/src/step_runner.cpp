#include "geomloss/experiments/step_runner.h"

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "geomloss/util/subprocess.h"

namespace geomloss::experiments {
namespace {

namespace fs = std::filesystem;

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

StepRunner::StepRunner(fs::path geomloss, bool force) : exe_(geomloss.string()), force_(force) {}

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
  std::vector<std::string> argv{exe_};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    r.exit_code = util::run_process(argv).shell_status();
  } catch (const std::system_error&) {
    throw std::runtime_error("cannot start " + exe_);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!fs::exists(done_file)) {
    throw std::runtime_error(fmt::format("step '{}' failed (exit {}): {}", name, r.exit_code, r.command));
  }
  fs::create_directories(out);
  std::ofstream(stamp) << r.command;
  records_.push_back(r);
  return records_.back();
}

}  // namespace geomloss::experiments
