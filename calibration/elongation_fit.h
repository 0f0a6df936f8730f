// Material identification from an elongation run (all chambers at the same
// pressure): fits k (and l0) of eqs. (19)-(21) with Ceres (robust loss, bounds),
// derives mu0 by eq. (22), standard errors from ceres::Covariance.
//
//   CalibrationResult r = CalibrateElongation(ReadElongation("elong.csv"), {});
//   AnalyticalInverseModel model(r.parameters, limits);
//   ElongationCurve fig9 = MakeElongationCurve(r);
//
// The residual of each row is the pressure the law predicts from the measured
// length minus the commanded pressure, in kPa; the length is z_mm - cap_mm
// (z_mm itself in the paper's model, cap_mm = 0).
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "models/analytical_model.h"

namespace softik {

struct CalibrationOptions {
  enum class Loss { kNone, kHuber, kCauchy };
  // Fixed constants carried into the model: d, cap and eq. (22)'s areas; its
  // k and l0 are only the fallback start values (see below).
  AnalyticalParameters geometry;
  Loss loss = Loss::kHuber;
  double loss_scale_kpa = 5.0;  // the robust loss's scale, kPa
  bool fit_l0 = true;           // false: l0 stays geometry.l0_mm
  // Bounds on the parameters.
  double k_min_per_mpa = 1e-3;
  double k_max_per_mpa = 1e3;
  double l0_min_mm = 1.0;
  double l0_max_mm = 1e4;
  // A row's chamber length above this is not a measurement of an actuator
  // (and would overflow the law's stretch terms): an input error.
  double length_max_mm = 1e5;
  int max_iterations = 200;

  // geometry valid, loss_scale_kpa > 0, 0 < k_min < k_max, 0 < l0_min < l0_max,
  // max_iterations >= 1.
  bool IsValid(std::string* error) const;
};

// "none" / "huber" / "cauchy"; ParseLoss throws an input Error naming `what`.
std::string ToString(CalibrationOptions::Loss loss);
CalibrationOptions::Loss ParseLoss(const std::string& text, const std::string& what = "--loss");

struct CalibrationResult {
  AnalyticalParameters parameters;  // geometry with the fitted k and l0
  double k_stderr_per_mpa = 0.0;
  double l0_stderr_mm = 0.0;        // 0 when l0 is not fitted
  double mu0_mpa = 0.0;             // eq. (22); NaN when the areas are unknown
  double mu0_stderr_mpa = 0.0;      // from k's standard error (delta method)
  double rms_residual_kpa = 0.0;    // over all rows, without the robust loss
  int n = 0;                        // rows fitted
  int iterations = 0;
  std::string termination;          // Ceres' termination type and message
  double seconds = 0.0;
  // The data as fitted, one entry per row.
  std::vector<double> pressures_kpa;
  std::vector<double> lengths_mm;
  std::vector<double> residuals_kpa;

  // Several lines: values with standard errors, RMS residual, n, termination.
  std::string BriefReport() const;
};

// Fits rows (commanded pressure, chamber length). Throws an input Error for
// invalid options, fewer rows than parameters + 1, lengths that are not in
// (0, length_max_mm], pressures beyond +-1e6 kPa, and
// data that cannot identify the parameters (one pressure only, one length
// only, a rank-deficient covariance), and a runtime Error when Ceres fails.
CalibrationResult CalibrateElongation(const std::vector<double>& pressures_kpa,
                                      const std::vector<double>& lengths_mm,
                                      const CalibrationOptions& options);
// An elongation run (core/dataset.h ReadElongation): p1 of each row, length
// z_mm - geometry.cap_mm. A row the fit cannot use is an input Error naming
// the run's file:line (SampleFile::path, lines) when it was read from one.
// The run need not hold 0 kPa (a vacuum run from -20 kPa, or one from
// 20 kPa): l0 is the fitted law's length at 0 kPa either way.
CalibrationResult CalibrateElongation(const SampleFile& run, const CalibrationOptions& options);

// The report's Fig. 9: the data and the fitted curve length(pressure) by the
// exact inverse of eqs. (19)-(21), `points` evenly spaced pressures spanning
// the data's range (points >= 2).
struct ElongationCurve {
  std::vector<double> data_pressure_kpa;
  std::vector<double> data_length_mm;
  std::vector<double> curve_pressure_kpa;
  std::vector<double> curve_length_mm;
};
ElongationCurve MakeElongationCurve(const CalibrationResult& result, int points = 101);

}  // namespace softik
