// Test data for the BP network and its trainers: a smooth, invertible
// pressures -> tip map (constant curvature with chamber lengths growing with
// pressure) sampled on the paper's 6x6x6 grid. Not the simulated rig: a
// stand-in that needs nothing but this header.
#pragma once

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"

namespace softik::testing {

// Tip (mm) of a 200 mm actuator whose chamber i (DATA.md angles) lengthens
// by 0.1 %/kPa plus a mild quadratic term; chambers 20 mm off the axis.
inline Vec3 SyntheticTip(const Vec3& p_kpa) {
  const double angles[3] = {std::numbers::pi / 2, 7 * std::numbers::pi / 6,
                            11 * std::numbers::pi / 6};
  const double d_mm = 20.0, l0_mm = 200.0;
  double l[3];
  double ux = 0.0, uy = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double p = p_kpa[i];
    l[i] = l0_mm * (1.0 + 1e-3 * p + 1e-6 * p * p);
    ux += l[i] * std::cos(angles[i]);
    uy += l[i] * std::sin(angles[i]);
  }
  const double lm = (l[0] + l[1] + l[2]) / 3.0;
  const double u = std::hypot(ux, uy);
  const double theta = 2.0 * u / (3.0 * d_mm);
  if (theta < 1e-9) return Vec3(0.0, 0.0, lm);
  const double r = lm * (1.0 - std::cos(theta)) / theta;
  // Bends away from the longest chamber.
  return Vec3(-r * ux / u, -r * uy / u, lm * std::sin(theta) / theta);
}

// The paper's grid: 0..200 kPa step 40 in each chamber, 216 pairs.
inline Pairs SyntheticGrid(double step_kpa = 40.0) {
  Pairs pairs;
  for (double p1 = 0; p1 <= 200.0 + 1e-9; p1 += step_kpa) {
    for (double p2 = 0; p2 <= 200.0 + 1e-9; p2 += step_kpa) {
      for (double p3 = 0; p3 <= 200.0 + 1e-9; p3 += step_kpa) {
        const Vec3 p(p1, p2, p3);
        pairs.pressures_kpa.push_back(p);
        pairs.tips_mm.push_back(SyntheticTip(p));
        pairs.repetitions.push_back(1);
      }
    }
  }
  return pairs;
}

// samples.csv text of the grid with `repeats` noisy repetitions (noise in mm).
inline std::string SyntheticSamplesCsv(double step_kpa, int repeats, double noise_mm,
                                       unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  std::string out = "# synthetic test grid\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep\n";
  const Pairs grid = SyntheticGrid(step_kpa);
  char line[256];
  for (std::size_t n = 0; n < grid.size(); ++n) {
    for (int r = 0; r < repeats; ++r) {
      const Vec3& p = grid.pressures_kpa[n];
      const Vec3& t = grid.tips_mm[n];
      std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n", p[0], p[1],
                    p[2], t[0] + noise(rng), t[1] + noise(rng), t[2] + noise(rng), r);
      out += line;
    }
  }
  return out;
}

}  // namespace softik::testing
