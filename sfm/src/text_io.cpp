#include "geomloss/sfm/text_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

namespace geomloss::sfm {

std::string quote_field(std::string_view field) {
  std::string out = "'";
  const std::size_t n = field.size() < 40 ? field.size() : 40;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(field[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (field.size() > n) out += "...";
  return out + "'";
}

LineReader::LineReader(std::istream& in, std::string path) : in_(&in), path_(std::move(path)) {
  if (!in) throw FormatError(path_, "cannot read the stream (bad state before reading)");
}

bool LineReader::next_line() {
  if (!std::getline(*in_, line_)) {
    line_.clear();
    return false;
  }
  ++line_number_;
  if (!line_.empty() && line_.back() == '\r') line_.pop_back();
  return true;
}

bool LineReader::next_data_line() {
  while (next_line()) {
    std::size_t i = 0;
    while (i < line_.size() && is_blank(line_[i])) ++i;
    if (i == line_.size() || line_[i] == '#') continue;
    return true;
  }
  return false;
}

void LineReader::fail(const std::string& what) const {
  throw FormatError(path_, FormatError::Where::kLine, line_number_, what);
}

TextFields::TextFields(const LineReader& reader) : reader_(&reader) { reload(); }

void TextFields::reload() {
  fields_.clear();
  // Plain pointers: through the string itself, every field appended would make the compiler
  // reload its size and data (the vector's writes might alias them).
  const std::string& line = reader_->line();
  const char* p = line.data();
  const char* const end = p + line.size();
  while (p != end) {
    while (p != end && (*p == ' ' || *p == '\t')) ++p;
    const char* const start = p;
    while (p != end && *p != ' ' && *p != '\t') ++p;
    if (p != start) fields_.emplace_back(start, static_cast<std::size_t>(p - start));
  }
}

void TextFields::expect_size(std::size_t n, const char* layout) const {
  if (fields_.size() != n) {
    fail("expected " + std::to_string(n) + " fields (" + layout + "), got " +
         std::to_string(fields_.size()));
  }
}

void TextFields::expect_at_least(std::size_t n, const char* layout) const {
  if (fields_.size() < n) {
    fail("expected at least " + std::to_string(n) + " fields (" + layout + "), got " +
         std::to_string(fields_.size()));
  }
}

void TextFields::fail_field(std::size_t i, const std::string& expected) const {
  fail("field " + std::to_string(i + 1) + " " + quote_field(fields_[i]) + ": expected " + expected);
}

std::uint64_t TextFields::to_uint64(std::size_t i, const char* what) const {
  std::uint64_t v = 0;
  if (!parse_uint64(fields_[i], &v)) {
    fail_field(i, std::string(what) + " (an unsigned integer below 2^64)");
  }
  return v;
}

std::uint32_t TextFields::to_uint32(std::size_t i, const char* what) const {
  std::uint64_t v = 0;
  if (!parse_uint64(fields_[i], &v) || v > std::numeric_limits<std::uint32_t>::max()) {
    fail_field(i, std::string(what) + " (an unsigned integer below 2^32)");
  }
  return static_cast<std::uint32_t>(v);
}

std::uint8_t TextFields::to_uint8(std::size_t i, const char* what) const {
  std::uint64_t v = 0;
  if (!parse_uint64(fields_[i], &v) || v > 255) {
    fail_field(i, std::string(what) + " (an integer from 0 to 255)");
  }
  return static_cast<std::uint8_t>(v);
}

double TextFields::to_finite_double(std::size_t i, const char* what) const {
  double v = 0;
  if (!parse_finite_double(fields_[i], &v)) {
    fail_field(i, std::string(what) + " (a finite number)");
  }
  return v;
}

bool parse_uint64(std::string_view text, std::uint64_t* out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, *out, 10);
  return ec == std::errc() && ptr == last;
}

bool parse_finite_double(std::string_view text, double* out) {
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  double v = 0;
  // *out changes only on success, on both paths.
  if (scan_plain_decimal(first, last, &v) == last) {
    *out = v;
    return true;
  }
  const auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

void append_double_g17(std::string* out, double value) {
  // std::to_chars with a precision is specified as printf("%.17g") in the C locale, so the
  // output does not depend on the global locale as snprintf's would.
  char buf[40];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 17);
  if (ec != std::errc()) throw std::logic_error("format_double_g17: buffer too small");
  out->append(buf, static_cast<std::size_t>(ptr - buf));
}

std::string format_double_g17(double value) {
  std::string s;
  append_double_g17(&s, value);
  return s;
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

bool is_blank_line(std::string_view line) {
  for (const char c : line) {
    if (!is_blank(c)) return false;
  }
  return true;
}

bool is_comment_line(std::string_view line) {
  for (const char c : line) {
    if (!is_blank(c)) return c == '#';
  }
  return false;
}

std::string_view trim_blanks(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string_view strip_utf8_bom(std::string_view s) {
  if (s.substr(0, 3) == "\xEF\xBB\xBF") s.remove_prefix(3);
  return s;
}

std::optional<std::uint64_t> stream_bytes_left(std::istream& in) {
  if (in.eof()) return 0;
  const std::streampos pos = in.tellg();
  if (pos == std::streampos(-1)) {
    in.clear(in.rdstate() & ~std::ios::failbit);
    return std::nullopt;
  }
  in.seekg(0, std::ios::end);
  const std::streampos end = in.tellg();
  in.clear(in.rdstate() & ~(std::ios::failbit | std::ios::eofbit));
  in.seekg(pos);
  if (end == std::streampos(-1) || end < pos || !in) {
    in.clear(in.rdstate() & ~std::ios::failbit);
    in.seekg(pos);
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(end - pos);
}

}  // namespace geomloss::sfm
