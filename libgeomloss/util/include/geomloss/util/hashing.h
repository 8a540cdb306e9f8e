// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): the one 64-bit mixer and counter-based stream
// behind every seeded choice in geomloss (synthetic scenes, visibility subsampling, training
// batches and crops). Written out rather than taken from <random>: the standard distributions'
// algorithms are implementation-defined, these give the same numbers on every platform.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace geomloss::util {

// The golden-ratio increment of the SplitMix64 state.
inline constexpr std::uint64_t kSplitMix64Gamma = 0x9e3779b97f4a7c15ULL;

// The mix of x + gamma: a bijective 64-bit hash.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += kSplitMix64Gamma;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The SplitMix64 generator: next() is splitmix64 of the state, which then advances by gamma.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t state) : state_(state) {}

  constexpr std::uint64_t next() {
    const std::uint64_t z = splitmix64(state_);
    state_ += kSplitMix64Gamma;
    return z;
  }

 private:
  std::uint64_t state_;
};

// A 64-bit hash of a byte string (SplitMix64 over its 8-byte words, then its length): stable
// across platforms and runs, for fingerprints of data; not for security.
inline std::uint64_t hash_bytes(std::string_view bytes) {
  std::uint64_t h = splitmix64(0x6765'6f6d'6c6f'7373ULL);  // "geomloss"
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t word = 0;
    for (int k = 0; k < 8; ++k) word |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i + k])) << (8 * k);
    h = splitmix64(h ^ word);
  }
  std::uint64_t tail = 0;
  for (int k = 0; i < bytes.size(); ++i, ++k) tail |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * k);
  return splitmix64(splitmix64(h ^ tail) ^ bytes.size());
}

}  // namespace geomloss::util
