// Lowe's SIFT key files, plain and gzip-compressed (lowe_keys.h).
#include "geomloss/sfm/lowe_keys.h"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "geomloss/sfm/errors.h"
#include "geomloss/sfm/text_io.h"

namespace geomloss::sfm {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxDescriptorLength = 4096;

// Whitespace-separated fields of a whole text, with the 1-based line each one is on.
class FieldScanner {
 public:
  FieldScanner(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  // The next field, or false at the end of the text.
  bool next(std::string_view* field) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++pos_;
    }
    if (pos_ == text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') break;
      ++pos_;
    }
    *field = text_.substr(start, pos_ - start);
    return true;
  }

  std::uint64_t line() const { return line_; }
  std::uint64_t bytes_left() const { return text_.size() - pos_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(path_, FormatError::Where::kLine, line_, what);
  }
  [[noreturn]] void fail_at_end(const std::string& expected) const {
    throw FormatError(path_, FormatError::Where::kLine, line_,
                      "expected " + expected + ", but the file ends (truncated file?)");
  }

 private:
  std::string_view text_;
  const std::string& path_;
  std::size_t pos_ = 0;
  std::uint64_t line_ = 1;
};

std::string key_name(std::uint64_t k) { return "key " + std::to_string(k) + " (0-based)"; }

}  // namespace

LoweKeyFile parse_lowe_keys(std::string_view text, const std::string& path, const LoweReadOptions& options) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF && static_cast<unsigned char>(text[1]) == 0xBB &&
      static_cast<unsigned char>(text[2]) == 0xBF) {
    text.remove_prefix(3);
  }
  FieldScanner s(text, path);
  std::string_view f;
  std::uint64_t count = 0, length = 0;
  if (!s.next(&f)) s.fail_at_end("the header 'N L' (number of keys, descriptor length)");
  if (!parse_uint64(f, &count)) s.fail("expected the number of keys N of the header 'N L', got " + quote_field(f));
  if (!s.next(&f)) s.fail_at_end("the descriptor length L of the header 'N L'");
  if (!parse_uint64(f, &length) || length == 0 || length > kMaxDescriptorLength) {
    s.fail("expected the descriptor length L of the header 'N L' (1 to " + std::to_string(kMaxDescriptorLength) +
           "; 128 for SIFT), got " + quote_field(f));
  }
  // The shortest key: four one-digit numbers and L one-digit values, each after one blank.
  const std::uint64_t min_key_bytes = 2 * (4 + length);
  if (count > s.bytes_left() / min_key_bytes) {
    s.fail(std::to_string(count) + " keys of " + std::to_string(length) + " values need at least " +
           std::to_string(min_key_bytes) + " bytes each, but only " + std::to_string(s.bytes_left()) +
           " bytes are left");
  }
  LoweKeyFile file;
  file.descriptor_length = static_cast<std::size_t>(length);
  file.keys.reserve(static_cast<std::size_t>(count));
  if (options.descriptors) file.descriptors.reserve(static_cast<std::size_t>(count * length));
  static const char* const kFields[4] = {"row", "col", "scale", "orientation"};
  for (std::uint64_t k = 0; k < count; ++k) {
    double v[4];
    for (int i = 0; i < 4; ++i) {
      if (!s.next(&f)) {
        s.fail_at_end("the " + std::string(kFields[i]) + " of " + key_name(k) + " of " + std::to_string(count));
      }
      if (!parse_finite_double(f, &v[i])) {
        s.fail(key_name(k) + ": expected the " + std::string(kFields[i]) + " (a finite number), got " + quote_field(f));
      }
    }
    if (!(v[2] > 0)) s.fail(key_name(k) + ": expected a positive scale, got " + format_double_g17(v[2]));
    file.keys.push_back({v[0], v[1], v[2], v[3]});
    for (std::uint64_t d = 0; d < length; ++d) {
      if (!s.next(&f)) {
        s.fail_at_end("descriptor value " + std::to_string(d + 1) + " of " + std::to_string(length) + " of " +
                      key_name(k));
      }
      std::uint64_t value = 0;
      if (!parse_uint64(f, &value) || value > 255) {
        s.fail(key_name(k) + ": expected descriptor value " + std::to_string(d + 1) + " of " +
               std::to_string(length) + " (an integer 0 to 255), got " + quote_field(f));
      }
      if (options.descriptors) file.descriptors.push_back(static_cast<std::uint8_t>(value));
    }
  }
  if (s.next(&f)) {
    s.fail("expected the end of the file after " + std::to_string(count) + " keys (the header's N), got " +
           quote_field(f));
  }
  return file;
}

std::string gunzip(std::string_view bytes, const std::string& path, std::uint64_t max_bytes) {
  z_stream z{};
  // 16 + MAX_WBITS: a gzip header and trailer (not zlib's, not raw deflate).
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw std::runtime_error("zlib: inflateInit2 failed");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  std::string out;
  char buffer[1 << 16];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(std::min<std::size_t>(bytes.size(), std::numeric_limits<uInt>::max()));
  std::size_t fed = z.avail_in;
  for (;;) {
    z.next_out = reinterpret_cast<Bytef*>(buffer);
    z.avail_out = sizeof buffer;
    const int rc = inflate(&z, Z_NO_FLUSH);
    out.append(buffer, sizeof buffer - z.avail_out);
    if (out.size() > max_bytes) {
      throw FormatError(path, FormatError::Where::kByteOffset, z.total_in,
                        "the decompressed text passes " + std::to_string(max_bytes) + " bytes (not a key file?)");
    }
    if (z.avail_in == 0 && fed < bytes.size()) {
      const std::size_t more = std::min<std::size_t>(bytes.size() - fed, std::numeric_limits<uInt>::max());
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + fed));
      z.avail_in = static_cast<uInt>(more);
      fed += more;
    }
    if (rc == Z_STREAM_END) {
      // Another member may follow (`cat a.gz b.gz`); trailing zero padding is allowed.
      const std::size_t consumed = fed - z.avail_in;
      std::size_t rest = consumed;
      while (rest < bytes.size() && bytes[rest] == '\0') ++rest;
      if (rest == bytes.size()) return out;
      if (inflateReset(&z) != Z_OK) throw std::runtime_error("zlib: inflateReset failed");
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && z.avail_in == 0) {
      throw FormatError(path, FormatError::Where::kByteOffset, bytes.size(),
                        "the gzip data ends before its stream does (truncated file)");
    }
    throw FormatError(path, FormatError::Where::kByteOffset, fed - z.avail_in,
                      std::string("corrupt gzip data (zlib: ") + (z.msg != nullptr ? z.msg : "error " + std::to_string(rc)) +
                          ")");
  }
}

LoweKeyFile read_lowe_keys_bytes(std::string_view bytes, const std::string& path, const LoweReadOptions& options) {
  const bool gz = bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1F &&
                  static_cast<unsigned char>(bytes[1]) == 0x8B;
  if (!gz) {
    if (bytes.size() > options.max_text_bytes) {
      throw FormatError(path, "the file has " + std::to_string(bytes.size()) + " bytes, more than the " +
                                  std::to_string(options.max_text_bytes) + " accepted");
    }
    return parse_lowe_keys(bytes, path, options);
  }
  const std::string text = gunzip(bytes, path, options.max_text_bytes);
  return parse_lowe_keys(text, path, options);
}

LoweKeyFile read_lowe_keys(const fs::path& path, const LoweReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FormatError(path.string(), fs::exists(path) ? "cannot open the key file" : "no such key file");
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FormatError(path.string(), "read error");
  return read_lowe_keys_bytes(bytes, path.string(), options);
}

std::string format_lowe_keys(const LoweKeyFile& file, int position_decimals) {
  if (file.descriptors.size() != file.keys.size() * file.descriptor_length) {
    throw std::invalid_argument("format_lowe_keys: " + std::to_string(file.descriptors.size()) +
                                " descriptor values for " + std::to_string(file.keys.size()) + " keys of " +
                                std::to_string(file.descriptor_length));
  }
  std::string out = std::to_string(file.keys.size()) + " " + std::to_string(file.descriptor_length) + "\n";
  char buf[160];
  for (std::size_t k = 0; k < file.keys.size(); ++k) {
    const LoweKey& key = file.keys[k];
    std::snprintf(buf, sizeof buf, "%.*f %.*f %.*f %.3f\n", position_decimals, key.row, position_decimals, key.col,
                  position_decimals, key.scale, key.orientation);
    out += buf;
    for (std::size_t d = 0; d < file.descriptor_length; ++d) {
      out += ' ';
      out += std::to_string(file.descriptors[k * file.descriptor_length + d]);
      if (d % 20 == 19 || d + 1 == file.descriptor_length) out += '\n';
    }
  }
  return out;
}

std::optional<fs::path> find_lowe_key_file(const fs::path& dir, const std::string& image_name) {
  fs::path base = dir / image_name;
  for (const char* ext : {".key.gz", ".key"}) {
    fs::path candidate = base;
    candidate.replace_extension(ext);
    if (fs::is_regular_file(candidate)) return candidate;
  }
  return std::nullopt;
}

}  // namespace geomloss::sfm
