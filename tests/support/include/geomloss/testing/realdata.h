// Real files made outside this project (../shared/realdata, see its README), found through
// $GEOMLOSS_REALDATA; tests that need them skip with a message when it is unset.
#pragma once

#include <cstdlib>
#include <filesystem>

namespace geomloss::testing {

// $GEOMLOSS_REALDATA, or an empty path when it is not set.
inline std::filesystem::path realdata() {
  const char* root = std::getenv("GEOMLOSS_REALDATA");
  return root ? std::filesystem::path(root) : std::filesystem::path();
}

}  // namespace geomloss::testing

// Declares `set` = $GEOMLOSS_REALDATA/sub in a test, or skips the test with a message.
#define REQUIRE_REALDATA(sub)                                                            \
  const std::filesystem::path set = ::geomloss::testing::realdata() / (sub);             \
  if (::geomloss::testing::realdata().empty()) {                                         \
    GTEST_SKIP() << "GEOMLOSS_REALDATA is not set (e.g. ../shared/realdata): real-data " \
                    "tests skipped";                                                      \
  }                                                                                       \
  if (!std::filesystem::exists(set)) GTEST_SKIP() << set << " does not exist"
