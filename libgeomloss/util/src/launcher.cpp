#include "geomloss/util/launcher.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>
#include <system_error>

extern char** environ;

namespace geomloss::util {

namespace {

using Clock = std::chrono::steady_clock;

// The signals the group forwards, and SIGCHLD, which tells it a child ended. Blocked in the
// parent and taken with sigtimedwait, so nothing runs in a signal handler.
sigset_t group_signals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, s);
  return set;
}

// The parent's environment with `env` set over it, as "NAME=value" strings.
std::vector<std::string> environment_with(const std::vector<std::pair<std::string, std::string>>& env) {
  std::map<std::string, std::string> vars;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const auto eq = entry.find('=');
    if (eq != std::string::npos) vars[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  for (const auto& [name, value] : env) vars[name] = value;
  std::vector<std::string> out;
  for (const auto& [name, value] : vars) out.push_back(name + "=" + value);
  return out;
}

struct Child {
  pid_t pid = 0;
  bool running = false;
};

}  // namespace

std::string LaunchResult::describe(const ProcessResult& r) {
  if (r.exited()) return "exited with status " + std::to_string(r.exit_code);
  return "was killed by signal " + std::to_string(r.signal) + " (" + strsignal(r.signal) + ")";
}

LaunchResult run_together(const std::vector<ChildSpec>& children, const LaunchOptions& options) {
  for (const auto& c : children) {
    if (c.argv.empty()) throw std::invalid_argument("run_together: a child has no program");
    if (::access(c.argv[0].c_str(), X_OK) != 0) {
      throw std::system_error(errno, std::generic_category(), "cannot start '" + c.argv[0] + "'");
    }
  }
  auto note = [&](const std::string& m) {
    if (options.note) options.note(m);
  };
  auto name = [&](std::size_t i) { return options.name ? options.name(i) : "process " + std::to_string(i); };

  const sigset_t watched = group_signals();
  sigset_t previous;
  sigprocmask(SIG_BLOCK, &watched, &previous);
  const pid_t parent = ::getpid();

  LaunchResult result;
  result.children.resize(children.size());
  std::vector<Child> live(children.size());
  std::size_t running = 0;
  bool stopping = false;
  Clock::time_point kill_at{};

  auto stop_all = [&](int signal) {
    for (std::size_t i = 0; i < live.size(); ++i) {
      if (!live[i].running) continue;
      ::kill(live[i].pid, signal);
      result.children[i].stopped = true;
    }
    if (!stopping) kill_at = Clock::now() + std::chrono::milliseconds(static_cast<long>(options.grace_s * 1000));
    stopping = true;
  };
  auto reap = [&] {
    for (;;) {
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return;
      for (std::size_t i = 0; i < live.size(); ++i) {
        if (!live[i].running || live[i].pid != pid) continue;
        live[i].running = false;
        --running;
        ChildOutcome& out = result.children[i];
        out.result = process_result(status);
        const bool failed = !out.result.exited() || out.result.exit_code != 0;
        if (failed && !out.stopped && result.first_failure < 0 && result.signal == 0) {
          result.first_failure = static_cast<int>(i);
          note(name(i) + " (pid " + std::to_string(pid) + ") " + LaunchResult::describe(out.result) +
               (running > 0 ? "; stopping the other " + std::to_string(running) : std::string()));
          stop_all(SIGTERM);
        }
      }
    }
  };

  for (std::size_t i = 0; i < children.size(); ++i) {
    const std::vector<std::string> env = environment_with(children[i].env);
    std::vector<char*> envp;
    for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    std::vector<char*> argv;
    for (const auto& a : children[i].argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int err = errno;
      stop_all(SIGKILL);
      while (running > 0) {
        int status = 0;
        const pid_t done = ::wait(&status);
        if (done < 0 && errno != EINTR) break;
        for (auto& c : live) {
          if (c.running && c.pid == done) {
            c.running = false;
            --running;
          }
        }
      }
      sigprocmask(SIG_SETMASK, &previous, nullptr);
      throw std::system_error(err, std::generic_category(), "cannot start '" + children[i].argv[0] + "'");
    }
    if (pid == 0) {
      // The child: the parent's old mask, but the forwarded signals (and SIGCHLD) unblocked and
      // at their default actions, whatever the parent had, so that forwarding them works.
      for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) ::signal(s, SIG_DFL);
      sigprocmask(SIG_SETMASK, &previous, nullptr);
      sigprocmask(SIG_UNBLOCK, &watched, nullptr);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(128 + SIGTERM);  // the parent died before prctl
      ::execve(argv[0], argv.data(), envp.data());
      const char* why = std::strerror(errno);
      (void)!::write(STDERR_FILENO, argv[0], std::strlen(argv[0]));
      (void)!::write(STDERR_FILENO, ": cannot execute: ", 18);
      (void)!::write(STDERR_FILENO, why, std::strlen(why));
      (void)!::write(STDERR_FILENO, "\n", 1);
      ::_exit(127);
    }
    live[i] = {pid, true};
    result.children[i].pid = pid;
    ++running;
  }

  while (running > 0) {
    timespec wait{1, 0};
    if (stopping) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(kill_at - Clock::now()).count();
      if (left <= 0) {
        note("the remaining processes did not stop within " + std::to_string(options.grace_s) + " s: SIGKILL");
        stop_all(SIGKILL);
        kill_at = Clock::now() + std::chrono::hours(24);
        continue;
      }
      wait = {static_cast<time_t>(left / 1000), static_cast<long>((left % 1000) * 1000000)};
    }
    siginfo_t info;
    const int got = ::sigtimedwait(&watched, &info, &wait);
    if (got == SIGINT || got == SIGTERM || got == SIGHUP) {
      if (result.signal == 0) result.signal = got;
      note(std::string("received ") + strsignal(got) + ": forwarding it to the " + std::to_string(running) +
           " running processes");
      stop_all(got);
    }
    reap();  // SIGCHLD, a timeout, or EINTR: look anyway (SIGCHLDs of several children merge)
  }
  // Signals that arrived after the last child ended stay pending: drop them before unblocking.
  timespec none{0, 0};
  siginfo_t info;
  while (::sigtimedwait(&watched, &info, &none) > 0) {
  }
  sigprocmask(SIG_SETMASK, &previous, nullptr);
  return result;
}

int free_tcp_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "free_tcp_port: socket");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::system_error(err, std::generic_category(), "free_tcp_port: bind");
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

}  // namespace geomloss::util
