// SPDX-License-Identifier: GPL-3.0-or-later
// The one random number generator of the engine: small, fast and the same on every platform
// (std:: distributions are not), so a seed means the same run everywhere.
#pragma once

#include <cstdint>

namespace sspc {

/// SplitMix64 (Steele, Lea, Flood 2014).
class SplitMix64 {
  public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias < 2^-32 for our n).
    std::uint32_t below(std::uint32_t n) {
        return std::uint32_t((std::uint64_t(std::uint32_t(next() >> 32)) * n) >> 32);
    }

  private:
    std::uint64_t state_;
};

}  // namespace sspc
