// SplitMix64 (Steele, Lea and Flood 2014; the finaliser of Java's
// SplittableRandom): a bijective 64-bit mixer that decorrelates seeds derived
// from one another (restart r of seed s, run k of a sweep). The same input
// gives the same output on every platform.
#pragma once

#include <cstdint>

namespace softik {

constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace softik
