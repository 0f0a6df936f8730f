// The drive loop: joins an inverse model to a rig. Targets are solved in path
// order (InverseModel::PredictPath, so iterating models warm-start), each
// answer is commanded through Rig::SetPressures, and the tip is measured.
//
//   std::vector<RunRow> run = Drive(*model, *rig, targets_mm, DriveOptions{});
//   WriteRun("run.csv", run, DriveComments(*model, *rig));
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "hw/rig.h"
#include "models/inverse_model.h"

namespace softik {

struct DriveOptions {
  int measurements_per_waypoint = 1;  // tip measurements averaged at each waypoint
  bool vent_before = true;            // start from vented chambers
  bool vent_after = true;             // leave the rig vented
  bool read_pressures = false;        // RunRow::sensed_kpa from Rig::ReadPressures after each command
  bool IsValid(std::string* error) const;
};

// Throws an input Error naming both limits when the model's and the rig's
// pressure limits do not overlap (their intersection is not a valid range).
void RequireOverlappingLimits(const PressureLimits& model_limits, const PressureLimits& rig_limits);

// Drives `rig` along `targets_mm`. Refuses, before commanding anything (an
// input Error, RequireOverlappingLimits), a model whose limits do not overlap
// the rig's. A prediction outside the rig's own limits (a model made for
// other, overlapping limits) is clipped to them and marked clamped, so
// nothing outside the rig's limits is ever commanded and every command stays
// within the model's. Ticks `progress` once per waypoint when non-null.
std::vector<RunRow> Drive(const InverseModel& model, Rig& rig, const std::vector<Vec3>& targets_mm,
                          const DriveOptions& options, Progress* progress = nullptr);
// The same with the model's answers already computed (`plan[i]` for
// `targets_mm[i]`, e.g. PredictPath run in parallel for several models).
std::vector<RunRow> DrivePlan(const std::vector<Vec3>& targets_mm,
                              const std::vector<Prediction>& plan, Rig& rig,
                              const DriveOptions& options, Progress* progress = nullptr);

// A drive's position error: over the measured tips, over the noise-free tips
// when the rig knew them (every row has one, RunHasTrueTip: the simulated
// rig), and the waypoints whose command was clamped or unreachable.
struct DriveSummary {
  PositionMetrics measured;
  std::optional<PositionMetrics> truth;
  int not_ok = 0;
};
DriveSummary SummariseDrive(const std::vector<RunRow>& run, double length_at_rest_mm);

// Provenance comment lines for a run file: model, rig, length at rest.
std::vector<std::string> DriveComments(const InverseModel& model, const Rig& rig);

// The "length_at_rest_mm=..." comment DriveComments writes, read back; NaN
// when absent.
double LengthAtRestFromComments(const std::vector<std::string>& comments);

}  // namespace softik
