// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): the one 64-bit mixer and counter-based stream
// behind every seeded choice in geomloss (synthetic scenes, visibility subsampling, training
// batches and crops). Written out rather than taken from <random>: the standard distributions'
// algorithms are implementation-defined, these give the same numbers on every platform.
#pragma once

#include <cstdint>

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

}  // namespace geomloss::util
