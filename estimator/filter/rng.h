// The filter's random numbers: xoshiro256** (Blackman & Vigna), seeded through splitmix64.
// Fast, seedable, no allocation, identical streams on every platform (std:: distributions
// differ between standard libraries, so none are used).
#pragma once

#include <cstdint>

#include "common/rng.h"

namespace cfid::filter {

using cfid::splitmix64;

// The filter's distributions over the common generator.
class Rng : public Xoshiro256 {
 public:
  explicit Rng(uint64_t seed = 1) : Xoshiro256(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32
  // for every n the filter uses, far under its Monte Carlo error).
  uint32_t below(uint32_t n) {
    return static_cast<uint32_t>(((next() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }
};

}  // namespace cfid::filter
