// The paper's data-collection protocols on any Rig (CLI.md `softik collect`):
// the equal-pressure elongation run and the pressure grid, each point measured
// after settling, with the measured pressures, repetition and time recorded
// and the provenance in comment lines (DATA.md).
//
//   SampleFile f = CollectGrid(rig, GridProtocol{});   // 216 points x 5 passes
//   WriteSamples("samples.csv", f);                     // atomic
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "hw/rig.h"

namespace softik {

// Equal pressures in all three chambers from the lower to the upper limit in
// steps of step_kpa (the upper limit always included), each repetition a
// fresh ramp up from vented (the loading branch, as in the paper's Fig. 9).
struct ElongationProtocol {
  double step_kpa = 20.0;
  int repeats = 5;
  bool IsValid(std::string* error) const;
};

// Every combination of levels_kpa in the three chambers, visited in a fixed
// serpentine order (p1 slowest, p3 fastest, each inner sweep reversing
// direction) so that consecutive points differ by one level of one chamber and
// the hysteresis acts in both directions; `repeats` passes over the whole grid,
// vented between passes (the paper's "five groups"). Empty levels_kpa (the
// default): level_count levels evenly spaced across the rig's limits, the
// paper's 0, 40, ..., 200 kPa on its 0:200 limits.
struct GridProtocol {
  std::vector<double> levels_kpa;
  int level_count = 6;  // used when levels_kpa is empty
  int repeats = 5;
  bool IsValid(std::string* error) const;
  // levels_kpa, or GridLevels(limits, level_count) when it is empty.
  std::vector<double> LevelsFor(const PressureLimits& limits) const;
};

// `count` (>= 2) levels evenly spaced from limits.min_kpa to limits.max_kpa,
// both included exactly; the interior levels are rounded to 1e-9 kPa (1.6,
// not 1.6000000000000014, on -20:34).
std::vector<double> GridLevels(const PressureLimits& limits, int count = 6);

// Parses "MIN:MAX:STEP" (MAX included when reached to 1e-9; the levels after
// MIN rounded to 1e-9 kPa) or a comma list "0,50,100" of kPa levels (as
// written); throws an input Error naming `what` otherwise.
std::vector<double> ParseLevels(std::string_view text, std::string_view what = "--levels");

// The elongation run's pressure levels within `limits`: min, min + step, ...
// (rounded to 1e-9 kPa after the first), and max.
std::vector<double> ElongationLevels(const PressureLimits& limits, const ElongationProtocol& p);
// The grid's visiting order for one pass.
std::vector<Vec3> SerpentineGrid(const std::vector<double>& levels_kpa);

// Where a resumable collection's rows go as they are measured (hw/sample_journal.h,
// `collect --resume`).
class CollectSink {
 public:
  virtual ~CollectSink() = default;
  // Called once before measuring, with the provenance comments; returns how
  // many rows (in measurement order) were measured by an earlier run and are
  // skipped now.
  virtual std::size_t Begin(const std::vector<std::string>& comments) = 0;
  // Each new row as soon as it is measured.
  virtual void Row(const SampleRow& row) = 0;
  // Called after Begin when the rig replayed every skipped row
  // (Rig::Replay), so that its state and clock are as if it had measured
  // them: a new row's t_s then continues the earlier run's as it is.
  virtual void ClockContinues() {}
};

// Run the protocols on `rig`; throw an input Error if the protocol is invalid
// or reaches beyond rig.limits(), and pass on the rig's errors. Rows are in
// measurement order; rep counts passes from 1. With a `sink`, the rows it
// already holds are skipped (the first new point is approached from vented),
// each new row goes to it, and the result holds only the new rows. A rig
// that can (Rig::Replay: the simulated one) replays the skipped rows first,
// so a resumed collection measures what an uninterrupted one would have;
// otherwise the first new point is approached from vented.
SampleFile CollectElongation(Rig& rig, const ElongationProtocol& protocol,
                             CollectSink* sink = nullptr);
SampleFile CollectGrid(Rig& rig, const GridProtocol& protocol, CollectSink* sink = nullptr);

}  // namespace softik
