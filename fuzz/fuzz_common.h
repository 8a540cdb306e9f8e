// Helpers shared by the libFuzzer targets (fuzz/README.md). Every target feeds the input to
// one sfm/ or datasets/ reader and catches geomloss::sfm::FormatError only: any other exception escapes
// (libFuzzer reports it as a crash: "deadly signal" after std::terminate), as do sanitizer
// reports, timeouts and allocations above -malloc_limit_mb.
#pragma once

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

namespace geomloss::fuzz {

inline std::string_view as_view(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline std::istringstream as_stream(std::string_view bytes) {
  return std::istringstream(std::string(bytes), std::ios::in | std::ios::binary);
}

// The first byte chooses a mode (byte % modes); the rest is the file. False for an empty
// input.
inline bool split_selector(const std::uint8_t* data, std::size_t size, unsigned modes,
                           unsigned* mode, std::string_view* rest) {
  if (size == 0) return false;
  *mode = data[0] % modes;
  *rest = as_view(data + 1, size - 1);
  return true;
}

// Splits at the first occurrence of `marker`: (before, after). When the marker is missing:
// (bytes, empty) and found = false.
inline std::pair<std::string_view, std::string_view> split_at(std::string_view bytes,
                                                              std::string_view marker,
                                                              bool* found) {
  const std::size_t at = bytes.find(marker);
  if (at == std::string_view::npos) {
    *found = false;
    return {bytes, {}};
  }
  *found = true;
  return {bytes.substr(0, at), bytes.substr(at + marker.size())};
}

}  // namespace geomloss::fuzz
