// Real files made outside this project (../shared/realdata, see its README), found through
// $GEOMLOSS_REALDATA; tests that need them skip with a message when it is unset.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace geomloss::testing {

// $GEOMLOSS_REALDATA, or an empty path when it is not set.
inline std::filesystem::path realdata() {
  const char* root = std::getenv("GEOMLOSS_REALDATA");
  return root ? std::filesystem::path(root) : std::filesystem::path();
}

// The base of tests run once per real-data set: the parameter names a folder under
// $GEOMLOSS_REALDATA (set_), and the test skips with a message when it is unset or missing.
class RealdataSetTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (realdata().empty()) {
      GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data tests skipped";
    }
    set_ = realdata() / GetParam();
    if (!std::filesystem::is_directory(set_)) GTEST_SKIP() << set_ << " does not exist";
  }
  std::filesystem::path set_;
};

}  // namespace geomloss::testing

// Declares `set` = $GEOMLOSS_REALDATA/sub in a test, or skips the test with a message.
#define REQUIRE_REALDATA(sub)                                                            \
  const std::filesystem::path set = ::geomloss::testing::realdata() / (sub);             \
  if (::geomloss::testing::realdata().empty()) {                                         \
    GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data " \
                    "tests skipped";                                                      \
  }                                                                                       \
  if (!std::filesystem::exists(set)) GTEST_SKIP() << set << " does not exist"
