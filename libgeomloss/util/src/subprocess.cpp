#include "geomloss/util/subprocess.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <thread>

extern char** environ;

namespace geomloss::util {

ProcessResult process_result(int wait_status) {
  ProcessResult r;
  if (WIFEXITED(wait_status)) {
    r.exit_code = WEXITSTATUS(wait_status);
  } else {
    r.signal = WIFSIGNALED(wait_status) ? WTERMSIG(wait_status) : SIGKILL;
  }
  return r;
}

namespace {

// Waits for `pid` however long it runs, a wait interrupted by a signal resumed.
int wait_for(pid_t pid, const std::string& program) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::system_error(errno, std::generic_category(), "waitpid for '" + program + "'");
  }
  return status;
}

// Polls `pid` while reading what it appends to `output`; once `marker` is there, waits
// `grace` seconds more, then kills it. The text read is kept only as long as a marker split
// across two reads needs.
ProcessResult wait_with_exit_watch(pid_t pid, const std::string& program, const ProcessOptions& options) {
  using clock = std::chrono::steady_clock;
  std::ifstream log;
  std::string tail;
  bool finished = false;
  clock::time_point finished_at;
  for (;;) {
    int status = 0;
    const pid_t w = waitpid(pid, &status, WNOHANG);
    if (w == pid) return process_result(status);
    if (w < 0 && errno != EINTR) throw std::system_error(errno, std::generic_category(), "waitpid for '" + program + "'");
    if (!finished) {
      if (!log.is_open()) log.open(options.output, std::ios::binary);
      if (log.is_open()) {
        char buffer[4096];
        while (log.read(buffer, sizeof buffer), log.gcount() > 0) {
          tail.append(buffer, static_cast<std::size_t>(log.gcount()));
          if (tail.find(options.finished_marker) != std::string::npos) {
            finished = true;
            finished_at = clock::now();
            break;
          }
          if (tail.size() > options.finished_marker.size()) tail.erase(0, tail.size() - options.finished_marker.size());
        }
        log.clear();  // at its end for now: read on from here next time
      }
    } else if (std::chrono::duration<double>(clock::now() - finished_at).count() > options.exit_grace_seconds) {
      kill(pid, SIGKILL);
      ProcessResult r = process_result(wait_for(pid, program));
      r.killed_after_finishing = true;
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options) {
  if (argv.empty()) throw std::invalid_argument("run_process: no program given");
  if (!options.finished_marker.empty() && options.output.empty()) {
    throw std::invalid_argument("run_process: a finished_marker needs an output file to watch");
  }
  std::vector<std::string> storage = argv;
  std::vector<char*> args;
  for (std::string& a : storage) args.push_back(a.data());
  args.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string output = options.output.string();
  if (!output.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  }
  if (options.null_stdin) posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = options.search_path
                     ? posix_spawnp(&pid, storage[0].c_str(), &actions, nullptr, args.data(), environ)
                     : posix_spawn(&pid, storage[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::system_error(rc, std::generic_category(), "cannot start '" + argv[0] + "'");

  if (!options.finished_marker.empty()) return wait_with_exit_watch(pid, argv[0], options);
  return process_result(wait_for(pid, argv[0]));
}

}  // namespace geomloss::util
