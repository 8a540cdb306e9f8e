// Small, portable random numbers for the synthetic scenes. std::mt19937 is portable but the
// standard distributions are not (their algorithms are implementation-defined), so every
// draw here is written out: the same seed gives the same bytes on every compiler.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>

#include "geomloss/util/hashing.h"

namespace geomloss::synthetic {

// SplitMix64's mix of z + gamma: a bijective 64-bit mixer.
inline std::uint64_t mix64(std::uint64_t z) { return util::splitmix64(z); }

// A seed derived from several keys, e.g. hash_seed({seed, image, row}): the order matters.
inline std::uint64_t hash_seed(std::initializer_list<std::uint64_t> keys) {
  std::uint64_t h = 0x243f6a8885a308d3ULL;
  for (std::uint64_t k : keys) h = mix64(h ^ mix64(k));
  return h;
}

// SplitMix64 generator: 64 bits of state, passes BigCrush, fine for graphics and noise.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : bits_(seed) {}

  std::uint64_t next() { return bits_.next(); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n) (n > 0); the modulo bias is below 2^-40 for any n < 2^24.
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  int range(int lo, int hi_inclusive) { return lo + below(hi_inclusive - lo + 1); }
  bool chance(double p) { return uniform() < p; }
  // Standard normal by Box-Muller (one value per call; simple and portable).
  double normal() {
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  util::SplitMix64 bits_;
};

namespace detail {
inline float lattice_value(std::int32_t ix, std::int32_t iy, std::uint32_t seed) {
  std::uint32_t h = static_cast<std::uint32_t>(ix) * 0x8da6b343u ^ static_cast<std::uint32_t>(iy) * 0xd8163841u ^
                    seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}
}  // namespace detail

// Value noise on the integer lattice, smoothly interpolated: a deterministic function of
// (x, y, seed) with values in [0, 1) and features about one unit across.
inline float value_noise(float x, float y, std::uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  float tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0f - 2.0f * tx);
  ty = ty * ty * (3.0f - 2.0f * ty);
  const float a = detail::lattice_value(ix, iy, seed), b = detail::lattice_value(ix + 1, iy, seed);
  const float c = detail::lattice_value(ix, iy + 1, seed), d = detail::lattice_value(ix + 1, iy + 1, seed);
  const float top = a + (b - a) * tx, bottom = c + (d - c) * tx;
  return top + (bottom - top) * ty;
}

// Fractal sum of `octaves` value noises, octave k at frequency 2^k / scale and weight 2^-k,
// normalised to [0, 1).
inline float fbm(float x, float y, float scale, int octaves, std::uint32_t seed) {
  float sum = 0, weight = 1, total = 0;
  float f = 1.0f / scale;
  for (int k = 0; k < octaves; ++k) {
    sum += weight * value_noise(x * f + 17.3f * static_cast<float>(k), y * f - 9.1f * static_cast<float>(k),
                                seed + 101u * static_cast<std::uint32_t>(k));
    total += weight;
    weight *= 0.5f;
    f *= 2.0f;
  }
  return total > 0 ? sum / total : 0.5f;
}

}  // namespace geomloss::synthetic
