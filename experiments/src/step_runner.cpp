#include "geomloss/experiments/step_runner.h"

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "geomloss/util/subprocess.h"
#include "geomloss/util/text_files.h"

namespace geomloss::experiments {
namespace {

namespace fs = std::filesystem;

std::string join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

// The command a step folder was made by ("" when it has none).
std::string stamped_command(const fs::path& stamp) { return fs::is_regular_file(stamp) ? util::read_text(stamp) : ""; }

}  // namespace

StepRunner::StepRunner(fs::path geomloss, bool force) : exe_(geomloss.string()), force_(force) {}

const StepRecord& StepRunner::run(const std::string& name, const std::vector<std::string>& args,
                                  const fs::path& out, const fs::path& done_file, StepKind kind) {
  StepRecord r;
  r.name = name;
  r.command = "geomloss " + join(args);
  const std::string counter =
      total_ > 0 ? fmt::format("[{}/{}] ", records_.size() + 1, total_) : std::string();
  const fs::path stamp = out / ".step-command";
  const bool same_command = stamped_command(stamp) == r.command;
  if (!force_ && fs::exists(done_file) && same_command) {
    r.cached = true;
    std::cerr << counter << "[cached] " << r.command << "\n";
    records_.push_back(r);
    return records_.back();
  }
  std::vector<std::string> argv{exe_};
  argv.insert(argv.end(), args.begin(), args.end());
  r.resumed = !force_ && kind == StepKind::kTraining && same_command &&
              fs::exists(out / "checkpoints" / "latest.pt") && fs::exists(out / "settings.json");
  if (r.resumed) {
    argv.push_back("--resume");
    std::cerr << counter << "[resuming a killed step] " << r.command << " --resume\n";
  } else {
    std::error_code ec;
    fs::remove_all(out, ec);
    std::cerr << counter << "$ " << r.command << "\n";
  }
  fs::create_directories(out);
  util::write_text(stamp, r.command);
  const auto start = std::chrono::steady_clock::now();
  try {
    r.exit_code = util::run_process(argv).shell_status();
  } catch (const std::system_error&) {
    throw std::runtime_error("cannot start " + exe_);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!fs::exists(done_file)) {
    throw std::runtime_error(fmt::format("step '{}' failed (exit {}): {}", name, r.exit_code, r.command));
  }
  records_.push_back(r);
  return records_.back();
}

}  // namespace geomloss::experiments
