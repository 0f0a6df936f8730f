// The metrics of CLI.md, in one place: pressure-prediction accuracy (MAPE with
// 0 kPa targets excluded and counted, max APE, R^2, RMSE) and the position
// error of a drive (Table 1).
#pragma once

#include <vector>

#include "core/types.h"

namespace softik {

struct PressureMetrics {
  int n_pairs = 0;           // (row, chamber) pairs: 3 x rows
  double mape_pct = 0.0;     // mean |F-T|/|T| x 100 over pairs with T != 0 (NaN if none)
  int n_zero_excluded = 0;   // pairs left out of MAPE and max APE because T = 0
  double max_ape_pct = 0.0;  // largest of those percentages (NaN if none)
  double r2 = 0.0;           // mean over chambers of 1 - SS_res/SS_tot
  double rmse_kpa = 0.0;     // root mean square of F-T over all pairs
  double rmse_pct_span = 0.0;  // rmse_kpa as % of p_max - p_min
};

// `predicted` and `truth` hold one pressure vector (kPa) per test row, in the
// same order. A chamber whose true pressures are all equal (SS_tot = 0)
// contributes 1 to R^2 if it is predicted exactly and 0 otherwise. Throws a
// runtime Error if the sizes differ or are zero.
PressureMetrics ComputePressureMetrics(const std::vector<Vec3>& predicted,
                                       const std::vector<Vec3>& truth,
                                       const PressureLimits& limits);

struct PositionMetrics {
  int n = 0;
  double mean_mm = 0.0;
  double max_mm = 0.0;
  double std_mm = 0.0;  // sample standard deviation (n - 1), 0 for one waypoint
  double mean_pct_length = 0.0;  // mean_mm as % of the actuator's length at rest
};

// `errors_mm`: Euclidean distance from target to measured tip per waypoint.
PositionMetrics ComputePositionMetrics(const std::vector<double>& errors_mm,
                                       double length_at_rest_mm);

}  // namespace softik
