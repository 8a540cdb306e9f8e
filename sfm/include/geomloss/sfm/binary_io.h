// Little-endian binary helpers, templated on the value type T (COLMAP's .bin files are
// little-endian whatever the host), and a bounds-checked reader that knows how many bytes
// are left, so a count read from a file is checked before anything is allocated.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <istream>
#include <memory>
#include <ostream>
#include <string>
#include <type_traits>
#include <utility>

#include "geomloss/sfm/errors.h"

namespace geomloss::sfm {

#if defined(__BYTE_ORDER__) && defined(__ORDER_BIG_ENDIAN__) && \
    __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
inline constexpr bool kHostIsBigEndian = true;
#else
inline constexpr bool kHostIsBigEndian = false;
#endif

// The sizeof(T) bytes of value in little-endian order (T arithmetic: integers, float, double).
template <typename T>
void to_little_endian_bytes(T value, unsigned char out[sizeof(T)]) {
  static_assert(std::is_arithmetic_v<T>, "little-endian helpers take arithmetic types");
  std::memcpy(out, &value, sizeof(T));
  if constexpr (kHostIsBigEndian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(out[i], out[sizeof(T) - 1 - i]);
  }
}

template <typename T>
T from_little_endian_bytes(const unsigned char in[sizeof(T)]) {
  static_assert(std::is_arithmetic_v<T>, "little-endian helpers take arithmetic types");
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, in, sizeof(T));
  if constexpr (kHostIsBigEndian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

template <typename T>
void write_little_endian(std::ostream& out, T value) {
  unsigned char bytes[sizeof(T)];
  to_little_endian_bytes(value, bytes);
  out.write(reinterpret_cast<const char*>(bytes), sizeof(T));
}

// Reads a binary stream from its current position to its end. Offsets in messages count
// from that starting position. A stream that cannot report its size (a pipe) is first
// read into memory.
//
// The stream is read in blocks of up to kBlockBytes into a buffer, and fields are decoded
// from the buffer (memcpy + byte order), so a field costs a bounds test, not an istream
// call; every read is still checked against the bytes left in the file, and errors name
// the file and the byte offset.
class BinaryReader {
 public:
  static constexpr std::size_t kBlockBytes = std::size_t{1} << 20;

  BinaryReader(std::istream& in, std::string path);

  const std::string& path() const { return path_; }
  std::uint64_t offset() const { return offset_; }
  std::uint64_t size() const { return size_; }
  std::uint64_t remaining() const { return size_ - offset_; }

  // Reads one little-endian T; `what` names it in the message when the file ends first.
  template <typename T>
  T read(const char* what) {
    const unsigned char* p = take(sizeof(T), what);
    return from_little_endian_bytes<T>(p);
  }

  // A double that must be finite (NaN and infinities are rejected at their offset).
  double read_finite_double(const char* what) {
    const double v = read<double>(what);
    if (!std::isfinite(v)) fail_not_finite(offset_ - sizeof(double), what, v);
    return v;
  }

  // Bytes up to and including a '\0' terminator; returns them without the terminator.
  std::string read_c_string(const char* what);

  // Throws unless `count` items of at least `min_item_bytes` each fit in the bytes left.
  // `count_offset` is where the count was read (the message points there).
  void check_count(std::uint64_t count, std::uint64_t min_item_bytes, const char* what,
                   std::uint64_t count_offset) const;

  // Throws when bytes are left after the last record.
  void expect_end() const;

  [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const;

 private:
  // A pointer to the next n (<= kBlockBytes) bytes, which it consumes; throws when the
  // file ends first.
  const unsigned char* take(std::size_t n, const char* what) {
    if (static_cast<std::size_t>(end_ - pos_) >= n) {
      const unsigned char* p = pos_;
      pos_ += n;
      offset_ += n;
      return p;
    }
    return take_slow(n, what);
  }
  const unsigned char* take_slow(std::size_t n, const char* what);
  // Moves the unread bytes to the front of the buffer and reads more after them, until at
  // least `want` bytes are buffered or the file ends.
  void refill(std::size_t want);
  [[noreturn]] void fail_not_finite(std::uint64_t at, const char* what, double v) const;

  std::istream* in_;
  std::string path_;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;    // bytes consumed
  std::uint64_t buffered_ = 0;  // bytes of the file that have been read into buffer_
  std::unique_ptr<unsigned char[]> buffer_;
  std::size_t capacity_ = 0;
  const unsigned char* pos_ = nullptr;  // the next unread byte in buffer_
  const unsigned char* end_ = nullptr;  // one past the last buffered byte
};

}  // namespace geomloss::sfm
