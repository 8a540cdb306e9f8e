// libgeomloss/util: the parallel loop, SplitMix64, child processes and whole text files.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

#include "geomloss/testing/files.h"
#include "geomloss/util/hashing.h"
#include "geomloss/util/parallel_for.h"
#include "geomloss/util/subprocess.h"
#include "geomloss/util/text_files.h"

namespace geomloss::util {
namespace {

TEST(util_parallel_for, VisitsEachIndexOnceOnEveryThreadCount) {
  for (int threads : {-1, 0, 1, 2, 7, 64}) {
    std::vector<std::atomic<int>> hits(1000);
    parallel_for(hits.size(), threads, [&](std::size_t i) { hits[i] += 1; });
    for (std::size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i].load(), 1) << "threads " << threads << " i " << i;
  }
  parallel_for(0, 4, [](std::size_t) { FAIL() << "no item to run"; });
}

TEST(util_parallel_for, RunsOnSeveralThreadsWhenAsked) {
  std::mutex m;
  std::set<std::thread::id> ids;
  parallel_for(64, 4, [&](std::size_t) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_GT(ids.size(), 1u);
  EXPECT_LE(ids.size(), 4u);
}

TEST(util_parallel_for, RethrowsTheFirstErrorAndStartsNoItemAfterIt) {
  std::atomic<int> ran{0};
  try {
    parallel_for(100000, 1, [&](std::size_t i) {
      ++ran;
      if (i == 42) throw std::runtime_error("boom at 42");
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "boom at 42");
  }
  EXPECT_EQ(ran.load(), 43);  // one thread: items in order, none after the throw
  EXPECT_THROW(parallel_for(1000, 3, [](std::size_t i) {
                 if (i % 100 == 7) throw std::invalid_argument("bad item");
               }),
               std::invalid_argument);
}

TEST(util_parallel_for, ResolveThreads) {
  EXPECT_EQ(resolve_threads(3), 3);
  const int all = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_EQ(resolve_threads(0), all);
  EXPECT_EQ(resolve_threads(-5), all);
}

// Reference values of Vigna's splitmix64.c (also computed by a Python transcription).
TEST(util_hashing, SplitMix64MatchesTheReferenceGenerator) {
  EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
  SplitMix64 g(1234567);
  EXPECT_EQ(g.next(), 6457827717110365317ULL);
  EXPECT_EQ(g.next(), 3203168211198807973ULL);
  EXPECT_EQ(g.next(), 9817491932198370423ULL);
  static_assert(splitmix64(0) == 0xe220a8397b1dcdafULL, "usable at compile time");
}

TEST(util_subprocess, ExitCodesSignalsAndOutput) {
  geomloss::testing::TempDir tmp("util_subprocess");
  ProcessOptions o;
  o.search_path = true;
  EXPECT_EQ(run_process({"sh", "-c", "exit 3"}, o).exit_code, 3);
  const ProcessResult killed = run_process({"sh", "-c", "kill -9 $$"}, o);
  EXPECT_FALSE(killed.exited());
  EXPECT_EQ(killed.signal, SIGKILL);
  EXPECT_EQ(killed.shell_status(), 128 + SIGKILL);

  o.output = tmp.path() / "log.txt";
  o.null_stdin = true;
  const ProcessResult r = run_process({"sh", "-c", "echo out; echo err >&2; cat; echo done"}, o);
  EXPECT_TRUE(r.exited());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(geomloss::testing::read_file_bytes(o.output), "out\nerr\ndone\n");  // cat read /dev/null
}

// A program that hangs after printing its last line is killed once its grace is over; one that
// exits by itself, marker or not, keeps its own status, and a marker printed in pieces counts.
TEST(util_subprocess, AProgramThatHangsAfterItsFinishedLineIsKilledAfterTheGrace) {
  geomloss::testing::TempDir tmp("util_subprocess_watch");
  ProcessOptions o;
  o.search_path = true;
  o.output = tmp.path() / "log.txt";
  o.finished_marker = "Elapsed time:";
  o.exit_grace_seconds = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const ProcessResult hung = run_process({"sh", "-c", "echo work; printf 'Elapsed'; sleep 0.3; echo ' time: 0.1 [minutes]'; exec sleep 60"}, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(hung.killed_after_finishing);
  EXPECT_EQ(hung.signal, SIGKILL);
  EXPECT_LT(seconds, 20) << "killed well before the program's own 60 s";
  EXPECT_GE(seconds, 0.6) << "not before the marker was complete and the grace over";

  const ProcessResult exits = run_process({"sh", "-c", "echo 'Elapsed time: 0 [minutes]'; sleep 0.1; exit 3"}, o);
  EXPECT_FALSE(exits.killed_after_finishing);
  EXPECT_EQ(exits.exit_code, 3);
  const ProcessResult no_marker = run_process({"sh", "-c", "sleep 0.5; echo done"}, o);
  EXPECT_FALSE(no_marker.killed_after_finishing);
  EXPECT_EQ(no_marker.exit_code, 0);
  EXPECT_EQ(geomloss::testing::read_file_bytes(o.output), "done\n");

  ProcessOptions unwatched;
  unwatched.search_path = true;
  unwatched.finished_marker = "Elapsed time:";
  EXPECT_THROW(run_process({"sh", "-c", "exit 0"}, unwatched), std::invalid_argument);
}

TEST(util_subprocess, AProgramThatCannotStartIsAnErrorNamingIt) {
  try {
    run_process({"/nonexistent/geomloss-no-such-program", "x"});
    FAIL() << "no exception";
  } catch (const std::system_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/geomloss-no-such-program"), std::string::npos) << e.what();
    EXPECT_EQ(e.code().value(), ENOENT);
  }
  ProcessOptions as_given;  // "sh" is not a path: without search_path it is not found
  EXPECT_THROW(run_process({"sh", "-c", "exit 0"}, as_given), std::system_error);
  EXPECT_THROW(run_process({}), std::invalid_argument);
}

// write_text replaces a file whole (no temporary left), read_text gives its bytes back (NUL and
// CR included); both name the file when they cannot.
TEST(util_text_files, WriteReplacesWholeAndReadGivesTheBytesBack) {
  geomloss::testing::TempDir tmp("util_text");
  const auto file = tmp.path() / "a.json";
  const std::string bytes("line 1\r\n\0 binary\n", 17);
  write_text(file, "an older, longer content that must not survive\n");
  write_text(file, bytes);
  EXPECT_EQ(read_text(file), bytes);
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "a.json.tmp"));
  try {
    read_text(tmp.path() / "missing.txt");
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.txt: cannot open"), std::string::npos) << e.what();
  }
  try {
    write_text(tmp.path() / "no_such_folder" / "b.txt", "x");
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("b.txt: cannot write"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace geomloss::util
