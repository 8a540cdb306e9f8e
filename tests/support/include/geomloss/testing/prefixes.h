// The truncation sweep of the readers' tests: every prefix of a valid file must either parse
// (and pass the test's own check) or throw the reader's FormatError naming the file and a
// position, never anything else.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <exception>
#include <string>

#include "geomloss/sfm/errors.h"

namespace geomloss::testing {

struct PrefixOutcomes {
  std::size_t parsed = 0, failed = 0;
};

// parse(prefix) reads the prefix and checks what it read (it may use EXPECT_*).
template <typename Parse>
PrefixOutcomes sweep_prefixes(const std::string& text, const std::string& path, Parse parse) {
  PrefixOutcomes out;
  for (std::size_t n = 0; n <= text.size(); ++n) {
    try {
      parse(text.substr(0, n), n);
      ++out.parsed;
    } catch (const sfm::FormatError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_GE(e.position(), 1u);
      ++out.failed;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "prefix of " << n << " bytes: unexpected " << e.what();
    }
  }
  return out;
}

}  // namespace geomloss::testing
