// Running another program and waiting for it: the demo's steps, gnuplot for the plots.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace geomloss::util {

struct ProcessOptions {
  // Both stdout and stderr go to this file (created or truncated); empty: inherited.
  std::filesystem::path output;
  bool null_stdin = false;   // stdin from /dev/null instead of inherited
  bool search_path = false;  // look argv[0] up in PATH (posix_spawnp) instead of running it as given
  // For a program that now and then hangs on its way out after its work is done (COLMAP 3.8's
  // matchers wait forever joining a worker thread): once `output` holds this line, the program
  // has `exit_grace_seconds` to exit, and is then killed (SIGKILL); empty: wait as long as it runs.
  std::string finished_marker;
  double exit_grace_seconds = 30;
};

struct ProcessResult {
  int exit_code = 0;    // the program's exit status when it exited
  int signal = 0;       // the signal that ended it, 0 when it exited
  bool killed_after_finishing = false;  // finished_marker was seen and the program did not exit in time
  bool exited() const { return signal == 0; }
  // exit_code, or 128 + signal as a shell reports a killed program.
  int shell_status() const { return signal == 0 ? exit_code : 128 + signal; }
};

// The result that waitpid's `status` describes (a stopped child, which no caller asks for,
// counts as killed).
ProcessResult process_result(int wait_status);

// Runs argv[0] with arguments argv and the caller's environment, and waits for it (a wait
// interrupted by a signal is resumed). std::system_error naming the program when it cannot be
// started (not found, not executable); std::invalid_argument for an empty argv, or for a
// finished_marker without an output file to watch.
ProcessResult run_process(const std::vector<std::string>& argv, const ProcessOptions& options = {});

}  // namespace geomloss::util
