// Closed-loop correction along a path: at each waypoint command the model's
// pressures, measure the tip, and correct the pressures with a damped,
// step-limited, box-constrained Gauss-Newton step on the model's Jacobian
// until the error is under a tolerance or the iteration budget is spent.
// Works with every model kind (the Jacobian comes from the inverse model by
// differentiation, or from a ForwardModel when one is given) and every rig
// (only the Rig interface); every command is clipped to the limits first.
//
//   ClosedLoopRun run = DriveClosedLoop(*model, *rig, targets_mm, ClosedLoopOptions{});
//   WriteFileAtomic("run.csv", FormatClosedLoopRun(run, DriveComments(*model, *rig)));
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/progress.h"
#include "core/types.h"
#include "hw/rig.h"
#include "models/inverse_model.h"

namespace softik {

struct ClosedLoopOptions {
  int max_iterations = 5;         // corrections per waypoint (0: open loop)
  double tolerance_mm = 0.75;     // stop correcting when the measured error is below this
  double damping = 1e-3;          // Levenberg term: lambda^2 = damping * trace(J^T J) / 3
  // Largest change of any chamber in one correction, kPa; 0: an eighth of
  // the span the drive works in (the rig's and the model's limits), 25 kPa
  // on 0:200.
  double max_step_kpa = 0.0;
  double jacobian_step_mm = 1.0;  // central-difference step on the inverse model
  int measurements_per_iteration = 1;  // tip measurements averaged after each command
  // Update the Jacobian from each observed (pressure step, tip step) pair
  // (Broyden's rank-one update) when the step is at least this fraction of
  // the span (4 kPa on 0:200); 0 turns the update off. Smaller steps are
  // dominated by camera noise.
  double broyden_min_step_fraction = 0.02;
  // If the last correction made things worse, command the best pressures
  // seen at this waypoint again (one more command) and measure there.
  bool return_to_best = true;
  bool vent_before = true;  // start from vented chambers (as Drive does)
  bool vent_after = true;   // leave the rig vented
  bool IsValid(std::string* error) const;
};

// One waypoint of a closed-loop drive.
struct ClosedLoopWaypoint {
  RunRow row;                      // final commanded pressures, measured tip, error, status
  int iterations = 0;              // corrections applied (0: the open-loop answer was kept)
  int commands = 0;                // SetPressures calls at this waypoint
  double error_before_mm = 0.0;    // measured error of the open-loop command
  // Measured error after 0, 1, ..., iterations corrections ([0] = before).
  std::vector<double> error_history_mm;
  double seconds = 0.0;            // wall time at this waypoint (prediction, rig, correction)
};

struct ClosedLoopRun {
  std::vector<ClosedLoopWaypoint> waypoints;
  double seconds = 0.0;  // wall time of the whole drive
  // Mean over waypoints of the error after k corrections, k = 0 ..
  // max_iterations; a waypoint that stopped early keeps its final error.
  std::vector<double> MeanErrorByIteration(int max_iterations) const;
  // The plain drive rows (DATA.md run.csv), for Table 1.
  std::vector<RunRow> Rows() const;
  double MeanIterations() const;
  double MeanCommands() const;
};

// Drives `rig` along `targets_mm` with correction. The open-loop plan is
// model.PredictPath(targets_mm) (as Drive); `forward`, when non-null, gives
// the Jacobian d tip / d p at the commanded pressures instead of the inverse
// model's own d p / d tip. Commands stay within both the rig's and the
// model's limits. Throws an input Error for invalid options, no targets, or
// disjoint limits; rig failures propagate.
ClosedLoopRun DriveClosedLoop(const InverseModel& model, Rig& rig,
                              const std::vector<Vec3>& targets_mm,
                              const ClosedLoopOptions& options,
                              const ForwardModel* forward = nullptr,
                              Progress* progress = nullptr);

// d p / d tip (kPa/mm) of `model` at `tip_mm`: analytic for the BP network,
// central differences of Predict (step `step_mm`) for every other kind.
Mat3 InverseJacobian(const InverseModel& model, const Vec3& tip_mm, double step_mm);

// The damped, box-constrained correction: the pressure step dp (kPa) that
// minimises |J dp - error|^2 + lambda^2 |dp|^2 with p + dp inside `limits`
// (chambers that would leave the box are held at the limit and the rest
// re-solved), then scaled so no chamber moves by more than max_step_kpa.
// `error_mm` = target - measured; `j_mm_per_kpa` = d tip / d p.
Vec3 CorrectionStep(const Mat3& j_mm_per_kpa, const Vec3& error_mm, const Vec3& p_kpa,
                    const PressureLimits& limits, double damping, double max_step_kpa);

// A run file (DATA.md's run.csv columns) with extra columns: iterations,
// commands, error_before_mm, seconds is left out so the file is reproducible.
std::string FormatClosedLoopRun(const ClosedLoopRun& run, const std::vector<std::string>& comments);

}  // namespace softik
