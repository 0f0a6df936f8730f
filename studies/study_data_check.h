// What `softik study paper` needs of its data (the samples of --data and the
// elongation run of --elongation, or what it collected), checked before the
// work starts: one input Error naming the file when the study cannot run on
// it, else notes on what it works around (an incomplete grid, no rep column,
// an elongation run that does not start at 0 kPa).
//
//   const StudyDataCheck check = CheckStudyData(samples, elongation, limits);
//   for (const std::string& note : check.notes) ...;  // one line each
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"

namespace softik {

// The grid the samples' commanded pressures lie on: the distinct levels of
// all three chambers together, and which of their levels^3 combinations
// have no row.
struct GridCoverage {
  std::vector<double> levels;  // sorted, every chamber's levels together
  std::size_t points = 0;      // distinct commanded pressure vectors
  std::size_t expected = 0;    // levels^3, or 0 when not a grid (below)
  std::vector<Vec3> missing;   // sorted (p1 slowest); empty when not a grid
  // At least half of levels^3 present: the pressures are a grid, complete
  // or with `missing` points; otherwise scattered pressures.
  bool is_grid() const { return expected > 0; }
};
GridCoverage FindGridCoverage(const Pairs& pairs);

struct StudyDataCheck {
  std::vector<double> p1_levels;   // the samples' distinct p1 levels, sorted
  GridCoverage grid;               // the grid the samples lie on
  std::vector<std::string> notes;  // one line each, naming the file
};

// Throws an input Error (one line, naming the file, and its line where one
// row is at fault) when
// - a row's commanded pressures (samples or elongation) are outside `limits`;
// - the samples have fewer than three distinct p1 levels (the paper split
//   trains on the 1st, 3rd, ... and the models need two trained levels in
//   every chamber), or p2 or p3 takes one level only in the training rows;
// - the paper split leaves fewer than 8 training pairs beyond the
//   validation rows (`validation_fraction` of them, at least one);
// - the elongation run has fewer than 3 rows, a single pressure, or the same
//   z_mm on every row.
// A file read by ReadSamples is named by its path; rows made in memory by
// "the samples" and "the elongation run".
StudyDataCheck CheckStudyData(const SampleFile& samples, const SampleFile& elongation,
                              const PressureLimits& limits, double validation_fraction = 0.2);

}  // namespace softik
