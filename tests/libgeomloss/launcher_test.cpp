// util::run_together (what `geomloss launch` runs the ranks with), on /bin/sh children: the
// environment each child gets, a failure stopping the others (SIGTERM, then SIGKILL for a
// child that ignores it), signals forwarded, and the loopback port helper.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <system_error>
#include <thread>

#include <gtest/gtest.h>

#include "geomloss/util/launcher.h"

namespace geomloss::util {
namespace {

using Clock = std::chrono::steady_clock;

ChildSpec sh(const std::string& script, std::vector<std::pair<std::string, std::string>> env = {}) {
  return {{"/bin/sh", "-c", script}, std::move(env)};
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

TEST(util_launcher, EveryChildGetsItsOwnEnvironmentOverTheParents) {
  ::setenv("GEOMLOSS_LAUNCHER_TEST_INHERITED", "kept", 1);
  std::vector<ChildSpec> children;
  for (int r = 0; r < 3; ++r) {
    // Exit status 0 only when both the child's own variable and the inherited one are right.
    children.push_back(sh("test \"$RANK\" = " + std::to_string(r) + " && test \"$GEOMLOSS_LAUNCHER_TEST_INHERITED\" = kept",
                          {{"RANK", std::to_string(r)}}));
  }
  const LaunchResult r = run_together(children);
  EXPECT_TRUE(r.ok());
  ASSERT_EQ(r.children.size(), 3u);
  for (const auto& c : r.children) {
    EXPECT_GT(c.pid, 0);
    EXPECT_TRUE(c.result.exited());
    EXPECT_EQ(c.result.exit_code, 0);
    EXPECT_FALSE(c.stopped);
  }
  // And a wrong value is seen as one (the check above can fail).
  const LaunchResult wrong = run_together({sh("test \"$RANK\" = 1", {{"RANK", "2"}})});
  EXPECT_EQ(wrong.first_failure, 0);
  EXPECT_EQ(wrong.children[0].result.exit_code, 1);
}

TEST(util_launcher, AFailingChildStopsTheOthersAndIsNamed) {
  std::vector<std::string> notes;
  LaunchOptions o;
  o.note = [&](const std::string& m) { notes.push_back(m); };
  o.name = [](std::size_t i) { return "rank " + std::to_string(i); };
  const auto start = Clock::now();
  // Rank 1 fails after a moment; ranks 0 and 2 would sleep for a minute.
  const LaunchResult r = run_together({sh("exec sleep 60"), sh("sleep 0.3; exit 3"), sh("exec sleep 60")}, o);
  EXPECT_LT(seconds_since(start), 10.0);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.first_failure, 1);
  EXPECT_EQ(r.children[1].result.exit_code, 3);
  EXPECT_FALSE(r.children[1].stopped);
  for (int k : {0, 2}) {
    EXPECT_TRUE(r.children[k].stopped) << k;
    EXPECT_EQ(r.children[k].result.signal, SIGTERM) << k;
  }
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("rank 1 (pid " + std::to_string(r.children[1].pid) + ") exited with status 3"),
            std::string::npos)
      << notes[0];
  EXPECT_NE(notes[0].find("stopping the other 2"), std::string::npos) << notes[0];
}

TEST(util_launcher, AChildThatIgnoresSigtermIsKilledAfterTheGracePeriod) {
  LaunchOptions o;
  o.grace_s = 0.5;
  const auto start = Clock::now();
  const LaunchResult r = run_together({sh("trap '' TERM; exec sleep 60"), sh("sleep 0.3; exit 1")}, o);
  const double took = seconds_since(start);
  EXPECT_EQ(r.first_failure, 1);
  EXPECT_EQ(r.children[0].result.signal, SIGKILL);
  EXPECT_GE(took, 0.5);
  EXPECT_LT(took, 10.0);
}

TEST(util_launcher, ASignalToTheParentIsForwardedToEveryChild) {
  // The signal is blocked in every thread (the helper below inherits the mask), so it stays
  // pending for run_together's sigtimedwait instead of ending the test process.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread sender([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ::kill(::getpid(), SIGINT);
  });
  std::vector<std::string> notes;
  LaunchOptions o;
  o.note = [&](const std::string& m) { notes.push_back(m); };
  const auto start = Clock::now();
  const LaunchResult r = run_together({sh("exec sleep 60"), sh("exec sleep 60")}, o);
  sender.join();
  EXPECT_LT(seconds_since(start), 10.0);
  EXPECT_EQ(r.signal, SIGINT);
  EXPECT_EQ(r.first_failure, -1);  // the children did not fail on their own
  for (const auto& c : r.children) {
    EXPECT_TRUE(c.stopped);
    EXPECT_EQ(c.result.signal, SIGINT);
  }
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("forwarding it to the 2 running processes"), std::string::npos) << notes[0];
}

TEST(util_launcher, AProgramThatCannotStartIsAnErrorNamingIt) {
  try {
    run_together({sh("exit 0"), {{"/no/such/program"}, {}}});
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/program"), std::string::npos) << e.what();
  }
}

TEST(util_launcher, FreeTcpPortCanBeBound) {
  const int port = free_tcp_port();
  ASSERT_GT(port, 0);
  ASSERT_LT(port, 65536);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0) << "port " << port;
  ::close(fd);
}

}  // namespace
}  // namespace geomloss::util
