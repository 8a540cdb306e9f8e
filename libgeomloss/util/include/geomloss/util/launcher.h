// Child processes that live and fail together, as torchrun's agent runs the ranks of a job
// (`geomloss launch`): a signal the parent receives (SIGINT, SIGTERM, SIGHUP) is forwarded to
// every child, and when one child fails the others are stopped, SIGTERM first and SIGKILL
// after a grace period. Linux: a child also gets SIGTERM when the parent dies.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "geomloss/util/subprocess.h"

namespace geomloss::util {

struct ChildSpec {
  std::vector<std::string> argv;  // argv[0]: the program's path
  // Set in the child's environment, over the parent's.
  std::vector<std::pair<std::string, std::string>> env;
};

struct ChildOutcome {
  pid_t pid = 0;
  ProcessResult result;
  bool stopped = false;  // ended by the group (another child failed, or a forwarded signal)
};

struct LaunchOptions {
  double grace_s = 10;  // between SIGTERM and SIGKILL when the group stops its children
  // One line per event: a child that failed, a signal forwarded, children stopped.
  std::function<void(const std::string&)> note;
  // What a child is called in notes ("rank 1"); default "process I".
  std::function<std::string(std::size_t)> name;
};

struct LaunchResult {
  std::vector<ChildOutcome> children;  // in the order given
  int first_failure = -1;  // the child that failed first on its own (not stopped by the group); -1: none
  int signal = 0;          // the first signal the parent received and forwarded; 0: none
  bool ok() const { return first_failure < 0 && signal == 0; }
  // A child's end in words: "exited with status 3", "was killed by signal 9 (Killed)".
  static std::string describe(const ProcessResult& r);
};

// Starts every child, then waits for all of them. std::system_error naming the program when
// one cannot be started (the children started before it are stopped first);
// std::invalid_argument for an empty argv.
LaunchResult run_together(const std::vector<ChildSpec>& children, const LaunchOptions& options = {});

// A TCP port of the loopback that was free a moment ago (bound to port 0, then closed), as
// torchrun --standalone picks its rendezvous port. std::system_error when no socket opens.
int free_tcp_port();

}  // namespace geomloss::util
