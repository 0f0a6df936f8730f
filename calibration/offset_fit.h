// The chamber offset d of the analytical model (axis to chamber centre, mm)
// identified from pressure -> tip pairs, for rigs whose geometry is not known
// from a configuration: with k and l0 fixed (from the elongation run), the d
// whose exact forward model (eqs. 11-21) puts the tips closest to the
// measured ones, in the least-squares sense; with it, the body's rotation
// about its axis in the tip's frame (AnalyticalParameters::rotation_deg),
// which has a closed form for each d (the 2-D Procrustes angle).
//
//   AnalyticalParameters p = CalibrateElongation(run, options).parameters;
//   OffsetFitResult r = FitChamberOffset(pairs.pressures_kpa, pairs.tips_mm, p);
//   p.d_mm = r.d_mm;  p.rotation_deg = r.rotation_deg;
#pragma once

#include <string>
#include <vector>

#include "core/types.h"
#include "models/analytical_model.h"

namespace softik {

struct OffsetFitOptions {
  double d_min_mm = 0.5;   // search interval of d, mm (0 < min < max)
  double d_max_mm = 500.0;
  int scan_points = 64;     // log-spaced coarse scan, then golden-section refinement
  bool fit_rotation = true;  // false: keep params' rotation_deg
  bool IsValid(std::string* error) const;
};

struct OffsetFitResult {
  double d_mm = 0.0;
  double rotation_deg = 0.0;      // fitted, or params' when !fit_rotation; in (-180, 180]
  double rms_tip_error_mm = 0.0;  // at d_mm, over the rows
  // The best d lies at the search interval's end: not identified by the data.
  bool at_bound = false;
  int n = 0;  // rows used
};

// Minimises the mean squared distance between AnalyticalTipMm(params with d
// and rotation, p_i) and tips_i over d and the rotation (params' k, l0 and
// cap fixed). Throws an input Error
// for invalid options or params, rows of different counts, non-finite values,
// or rows that never bend the actuator (every row with equal pressures: d is
// then not identifiable).
OffsetFitResult FitChamberOffset(const std::vector<Vec3>& pressures_kpa, const std::vector<Vec3>& tips_mm,
                                 const AnalyticalParameters& params, const OffsetFitOptions& options = {});

}  // namespace softik
