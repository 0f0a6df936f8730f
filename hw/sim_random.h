// Portable random numbers for the simulated rig: std::mt19937_64 (its output
// sequence is fixed by the C++ standard) with our own uniform and normal
// transforms, so a seed gives the same numbers with every standard library.
//
//   SimRandom rng(seed);
//   double u = rng.Uniform();  // [0, 1)
//   double g = rng.Normal();   // standard normal
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace softik {

class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed) : engine_(seed) {}
  // Uniform on [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Standard normal by Box-Muller (one value per call; the pair's twin is dropped,
  // which keeps the stream position independent of history).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace softik
