// parse_finite_double (text_io.h) against std::from_chars itself, bit for bit: its fast path
// for plain decimals must give the very double from_chars gives, and leave every other
// string (exponents, '+', "5.", too many digits, garbage) to from_chars's verdict.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "geomloss/sfm/text_io.h"

namespace geomloss::sfm {
namespace {

// The reference: the whole string one finite from_chars number.
bool reference(const std::string& text, double* out) {
  if (text.empty()) return false;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

void expect_as_from_chars(const std::string& text) {
  double want = 0, got = 0;
  const bool ok_want = reference(text, &want);
  const bool ok_got = parse_finite_double(text, &got);
  ASSERT_EQ(ok_got, ok_want) << "'" << text << "'";
  if (ok_want) {
    EXPECT_EQ(bits(got), bits(want)) << "'" << text << "': " << got << " vs " << want;
  }
}

TEST(sfm_text_numbers, HandPickedCases) {
  for (const char* t : {"0", "-0", "0.0", "-0.0", "1", "-1", "0.1", "0.2", "0.3", "123.456", "-86.4294", "5.", ".5",
                        "-.5", "+1", "1e5", "1E-3", "-", "", ".", "1.5x", "x", "1..2", "--1", "007", "0.000000000000000000001",
                        "9007199254740992", "9007199254740993", "9007199254740993.0", "1234567890123456789",
                        "12345678901234567890", "0.1234567890123456789", "1.00000000000000000000001",
                        "179769313486231570000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                        "000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                        "000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000"
                        "0000000000000",
                        "nan", "inf", "-inf", "1e400", "4.9e-324", "1 ", " 1", "1\t"}) {
    expect_as_from_chars(t);
  }
}

TEST(sfm_text_numbers, RandomPlainDecimals) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200000; ++trial) {
    std::string t;
    if (rng() % 3 == 0) t += '-';
    const int int_digits = 1 + static_cast<int>(rng() % 20);
    for (int i = 0; i < int_digits; ++i) t += static_cast<char>('0' + rng() % 10);
    if (rng() % 4 != 0) {
      t += '.';
      const int frac_digits = static_cast<int>(rng() % 26);
      for (int i = 0; i < frac_digits; ++i) t += static_cast<char>('0' + rng() % 10);
    }
    expect_as_from_chars(t);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(sfm_text_numbers, RandomStrings) {
  std::mt19937_64 rng(6);
  const char alphabet[] = "0123456789.-+eE x";
  for (int trial = 0; trial < 200000; ++trial) {
    std::string t;
    const int n = static_cast<int>(rng() % 12);
    for (int i = 0; i < n; ++i) t += alphabet[rng() % (sizeof alphabet - 1)];
    expect_as_from_chars(t);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(sfm_text_numbers, RoundTripsOfRandomDoubles) {
  // Doubles printed with 1-17 significant digits, as writers do.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5000, 5000);
  char buf[64];
  for (int trial = 0; trial < 100000; ++trial) {
    const int precision = 1 + static_cast<int>(rng() % 17);
    const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, u(rng), std::chars_format::fixed, precision);
    ASSERT_EQ(ec, std::errc());
    expect_as_from_chars(std::string(buf, ptr));
    if (::testing::Test::HasFailure()) return;
  }
}

}  // namespace
}  // namespace geomloss::sfm
