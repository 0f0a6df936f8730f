// Fits the spline forward model (models/spline_model.h) to samples: a
// penalised regression spline (P-spline: cubic B-splines on uniform knots
// with a second-difference penalty along each chamber, Eilers and Marx),
// through the samples averaged per commanded pressure, each weighted by its
// repetitions. The penalty's weight is chosen by cross-validation over the
// repetitions (rows with `rep`: each repetition left out in turn, predicted
// from the others' mean) or, without repetitions, over 5 folds of the
// distinct pressures. A full grid is not needed: where data are missing the
// penalty continues the spline smoothly (linearly along each chamber).
//
//   SplineFitReport report;
//   auto forward = FitSplineForward(rows, limits, SplineFitOptions{}, &report);
//   InversionModel inv(std::move(forward), InversionOptions{}, limits);
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "models/spline_model.h"

namespace softik {

struct SplineFitOptions {
  // Knot spans per chamber; 0: the largest number of distinct commanded
  // levels of a chamber less one, within [2, 6] (5 on the paper's grid, so
  // the knots are its levels).
  int intervals = 0;
  // Smoothing candidates, relative to the data's weight (the penalty is
  // scaled by trace(B'WB) / trace(P)); the lowest cross-validated error wins.
  std::vector<double> smoothing = {1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0};
  int folds = 5;    // without repetitions: folds of the distinct pressures
  int threads = 1;  // 0 = all cores; the result is the same for any count

  bool IsValid(std::string* error) const;
};

struct SplineFitReport {
  SplineBox box;
  double smoothing = 0.0;  // the chosen candidate
  std::string cross_validation;  // "repetitions (5 folds)" or "5 folds of the distinct pressures"
  int folds = 0;
  std::vector<double> cv_rms_mm;  // per candidate: RMS tip error of the left-out rows
  double fit_rms_mm = 0.0;        // RMS over the averaged points, weighted by repetitions
  std::size_t rows = 0, points = 0;
};

// The knot box covers the limits and every commanded pressure. Throws an
// input Error when the rows cannot determine a spline (fewer than 8 distinct
// pressures, or fewer than 2 levels in some chamber) or pressures are outside
// [-101.325, 1000] kPa.
std::unique_ptr<SplineForwardModel> FitSplineForward(const std::vector<SampleRow>& rows,
                                                     const PressureLimits& limits,
                                                     const SplineFitOptions& options,
                                                     SplineFitReport* report = nullptr);

}  // namespace softik
