// Seeded random numbers that are the same on every platform and standard library.
//
// std::mt19937_64 is specified bit for bit by the C++ standard, but the distributions
// (std::uniform_real_distribution, std::shuffle, ...) are not: libstdc++, libc++ and MSVC
// turn the same engine output into different numbers. The transforms here use only integer
// arithmetic and exact floating-point scaling, so a seed gives the same sequence everywhere.
#pragma once

#include <cstdint>
#include <random>
#include <utility>

namespace violinhand {

class DeterministicRandom {
 public:
  explicit DeterministicRandom(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1): the top 53 bits of one engine output times 2^-53 (exact).
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform in [low, high).
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }

  /// Uniform integer in [0, n), n >= 1, without modulo bias: outputs in the incomplete last
  /// block of n values below 2^64 are drawn again.
  std::uint64_t Index(std::uint64_t n) {
    const std::uint64_t excess = (0 - n) % n;  // 2^64 mod n
    std::uint64_t r = engine_();
    while (r < excess) r = engine_();
    return r % n;
  }

  /// Fisher-Yates shuffle of [first, first + count).
  template <typename T>
  void Shuffle(T* first, std::uint64_t count) {
    for (std::uint64_t i = count; i > 1; --i) std::swap(first[i - 1], first[Index(i)]);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace violinhand
