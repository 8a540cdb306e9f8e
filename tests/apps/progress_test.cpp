// The progress line of the commands (apps/progress.h), with stderr sent to a file (not a
// terminal: whole lines): no rate or ETA before a measurable interval, real ones after.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <regex>
#include <string>
#include <thread>

#include <unistd.h>

#include "geomloss/testing/files.h"
#include "progress.h"

namespace geomloss::apps {
namespace {

// What `body` prints on stderr.
template <typename Body>
std::string stderr_of(Body body) {
  geomloss::testing::TempDir tmp("progress");
  const std::string file = (tmp.path() / "err.txt").string();
  std::fflush(stderr);
  const int saved = ::dup(fileno(stderr));
  FILE* f = std::freopen(file.c_str(), "w", stderr);
  EXPECT_NE(f, nullptr);
  body();
  std::fflush(stderr);
  ::dup2(saved, fileno(stderr));
  ::close(saved);
  return geomloss::testing::read_file_bytes(file);
}

TEST(apps_progress, NoRateBeforeAMeasurableInterval) {
  const std::string quick = stderr_of([] {
    ProgressLine p("localize", "localized", "images", "img/s", 10);
    p.update(1);
    p.finish();
  });
  EXPECT_NE(quick.find("localize: localized 1/10 images (-- img/s, ETA --)"), std::string::npos) << quick;
  EXPECT_TRUE(std::regex_search(quick, std::regex("localize: localized 10 images in 0\\.[0-9] s \\(-- img/s\\)"))) << quick;
  EXPECT_EQ(quick.find("e+"), std::string::npos) << quick;

  const std::string measured = stderr_of([] {
    ProgressLine p("train", "trained", "iterations", "it/s", 100);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    p.update(50);
    p.finish();
  });
  // 50 in about 0.6 s: a rate below 100 it/s, and an ETA.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(measured, m, std::regex("trained 50/100 iterations \\(([0-9.]+) it/s, ETA [0-9]+ s\\)")))
      << measured;
  EXPECT_GT(std::stod(m[1]), 10);
  EXPECT_LT(std::stod(m[1]), 100);
  EXPECT_TRUE(std::regex_search(measured, std::regex("trained 100 iterations in [0-9.]+ s \\([0-9.]+ it/s\\)"))) << measured;
}

}  // namespace
}  // namespace geomloss::apps
