// Line-oriented text parsing shared by the text readers: a line reader that tolerates CRLF
// line endings and skips comment lines, and strict field parsers whose errors name the
// file, the line and the field. Numbers are parsed with std::from_chars: independent of
// the locale, and the whole field must be consumed ("1.5x" is an error, not 1.5).
#pragma once

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geomloss/sfm/errors.h"

namespace geomloss::sfm {

class LineReader {
 public:
  LineReader(std::istream& in, std::string path);

  // Advances to the next line that is not blank and whose first non-blank character is
  // not '#'. Returns false at the end of the stream.
  bool next_data_line();
  // Advances to the very next physical line, whatever it holds. False at the end.
  bool next_line();

  // The current line without its line ending ("\n" or "\r\n").
  const std::string& line() const { return line_; }
  // 1-based number of the current line (0 before the first).
  std::uint64_t line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::istream* in_;
  std::string path_;
  std::string line_;
  std::uint64_t line_number_ = 0;
};

// The blank-separated (space, tab) fields of one line, with parsers that throw a
// FormatError naming the line and the 1-based field.
class TextFields {
 public:
  explicit TextFields(const LineReader& reader);

  // Splits the reader's current line again, after the reader has moved on, keeping the
  // storage: a parser that keeps one TextFields allocates once instead of once per line.
  void reload();

  std::size_t size() const { return fields_.size(); }
  std::string_view operator[](std::size_t i) const { return fields_[i]; }

  // Throws unless there are exactly n fields (`layout` describes them).
  void expect_size(std::size_t n, const char* layout) const;
  // Throws unless there are at least n fields.
  void expect_at_least(std::size_t n, const char* layout) const;

  std::uint64_t to_uint64(std::size_t i, const char* what) const;
  std::uint32_t to_uint32(std::size_t i, const char* what) const;
  std::uint8_t to_uint8(std::size_t i, const char* what) const;
  // A finite double: "nan", "inf" and values out of double's range are errors.
  double to_finite_double(std::size_t i, const char* what) const;

  [[noreturn]] void fail_field(std::size_t i, const std::string& expected) const;
  [[noreturn]] void fail(const std::string& what) const { reader_->fail(what); }

 private:
  const LineReader* reader_;
  std::vector<std::string_view> fields_;
};

// A field quoted for a message: at most 40 bytes, unprintable ones as \xNN ("'a\x01b'").
std::string quote_field(std::string_view field);

// Small helpers the line-oriented readers share. A blank is a space or a TAB.
bool is_blank(char c);
bool is_blank_line(std::string_view line);
// '#' as the first non-blank character.
bool is_comment_line(std::string_view line);
std::string_view trim_blanks(std::string_view s);
// Drops a leading UTF-8 byte order mark (files saved by Windows editors start with one).
std::string_view strip_utf8_bom(std::string_view s);
// Bytes between the stream's position and its end; std::nullopt when the stream cannot tell
// (a pipe). Readers check counts against it before allocating.
std::optional<std::uint64_t> stream_bytes_left(std::istream& in);

// Strict whole-string parsers; false when `text` is not exactly one such number.
bool parse_uint64(std::string_view text, std::uint64_t* out);
bool parse_finite_double(std::string_view text, double* out);

// The fast paths of one-pass line parsers: each reads one number at p and returns the position
// just after it, or nullptr when the text there is not so simple a number or does not end at
// a blank or at `end` (the caller then parses the line field by field, with its errors).
//   scan_plain_decimal: "[-]digits[.digits]", at most 19 digits in all (so at most 18 after
//     the point) and at most 2^53 read as one integer w: w / 10^k in one correctly rounded
//     division of exact doubles (Clinger's fast path; 10^k is exact up to k = 22), the very
//     double std::from_chars gives.
//   scan_small_uint: 1 to 19 digits (no sign), the value from_chars gives.
inline const char* scan_plain_decimal(const char* p, const char* end, double* out) {
  static constexpr double kPow10[19] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8, 1e9,
                                        1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  std::uint64_t w = 0;
  int digits = 0;
  for (; p != end && *p >= '0' && *p <= '9'; ++p, ++digits) {
    if (digits == 19) return nullptr;  // w could overflow
    w = w * 10 + static_cast<std::uint64_t>(*p - '0');
  }
  if (digits == 0) return nullptr;
  int fraction = 0;
  if (p != end && *p == '.') {
    ++p;
    for (; p != end && *p >= '0' && *p <= '9'; ++p, ++fraction) {
      if (digits + fraction == 19) return nullptr;
      w = w * 10 + static_cast<std::uint64_t>(*p - '0');
    }
    if (fraction == 0) return nullptr;  // "5.": rare, from_chars's business
  }
  if ((p != end && *p != ' ' && *p != '\t') || w > (std::uint64_t{1} << 53)) return nullptr;
  const double v = static_cast<double>(w) / kPow10[fraction];
  *out = negative ? -v : v;
  return p;
}

inline const char* scan_small_uint(const char* p, const char* end, std::uint64_t* out) {
  std::uint64_t v = 0;
  int digits = 0;
  for (; p != end && *p >= '0' && *p <= '9'; ++p, ++digits) {
    if (digits == 19) return nullptr;
    v = v * 10 + static_cast<std::uint64_t>(*p - '0');
  }
  if (digits == 0 || (p != end && *p != ' ' && *p != '\t')) return nullptr;
  *out = v;
  return p;
}

// "%.17g": the shortest-round-trip-safe format COLMAP's writers produce (an ostream with
// precision 17 and default float field): 0.1 -> "0.10000000000000001", 1e20 -> "1e+20",
// 510.0 -> "510", -0.0 -> "-0".
std::string format_double_g17(double value);
void append_double_g17(std::string* out, double value);

}  // namespace geomloss::sfm
