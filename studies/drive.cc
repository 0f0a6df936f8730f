#include "studies/drive.h"

#include <algorithm>
#include <limits>

#include "core/csv.h"
#include "core/error.h"

namespace softik {

bool DriveOptions::IsValid(std::string* error) const {
  if (measurements_per_waypoint < 1 || measurements_per_waypoint > 1000) {
    *error = "measurements per waypoint must be in [1, 1000]";
    return false;
  }
  return true;
}

void RequireOverlappingLimits(const PressureLimits& model_limits, const PressureLimits& rig_limits) {
  PressureLimits both;
  both.min_kpa = std::max(model_limits.min_kpa, rig_limits.min_kpa);
  both.max_kpa = std::min(model_limits.max_kpa, rig_limits.max_kpa);
  std::string why;
  if (!both.IsValid(&why)) {
    throw InputError("drive: the model's limits " + model_limits.ToString() + " kPa and the rig's " +
                     rig_limits.ToString() + " kPa do not overlap; no pressure satisfies both");
  }
}

std::vector<RunRow> Drive(const InverseModel& model, Rig& rig, const std::vector<Vec3>& targets_mm,
                          const DriveOptions& options, Progress* progress) {
  if (targets_mm.empty()) throw InputError("drive: no targets");
  RequireOverlappingLimits(model.limits(), rig.limits());
  return DrivePlan(targets_mm, model.PredictPath(targets_mm), rig, options, progress);
}

std::vector<RunRow> DrivePlan(const std::vector<Vec3>& targets_mm,
                              const std::vector<Prediction>& plan, Rig& rig,
                              const DriveOptions& options, Progress* progress) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (targets_mm.empty()) throw InputError("drive: no targets");
  if (plan.size() != targets_mm.size()) throw RuntimeError("drive: one prediction per target needed");
  const PressureLimits& rig_limits = rig.limits();
  if (options.vent_before) rig.Vent();
  std::vector<RunRow> rows;
  rows.reserve(targets_mm.size());
  for (std::size_t i = 0; i < targets_mm.size(); ++i) {
    RunRow row;
    row.target_mm = targets_mm[i];
    row.status = plan[i].status;
    row.commanded_kpa = rig_limits.Clamp(plan[i].pressures_kpa);
    if ((row.commanded_kpa - plan[i].pressures_kpa).cwiseAbs().maxCoeff() > 1e-9 &&
        row.status == PredictionStatus::kOk) {
      row.status = PredictionStatus::kClamped;
    }
    rig.SetPressures(row.commanded_kpa);
    Vec3 sum = Vec3::Zero();
    for (int m = 0; m < options.measurements_per_waypoint; ++m) sum += rig.MeasureTip();
    row.measured_mm = sum / options.measurements_per_waypoint;
    row.error_mm = (row.measured_mm - row.target_mm).norm();
    if (options.read_pressures) row.sensed_kpa = rig.ReadPressures();
    row.true_mm = rig.TrueTip();
    if (row.true_mm) row.true_error_mm = (*row.true_mm - row.target_mm).norm();
    rows.push_back(row);
    if (progress != nullptr) progress->Tick();
  }
  if (options.vent_after) rig.Vent();
  return rows;
}

DriveSummary SummariseDrive(const std::vector<RunRow>& run, double length_at_rest_mm) {
  DriveSummary s;
  std::vector<double> errors;
  errors.reserve(run.size());
  for (const RunRow& r : run) {
    errors.push_back(r.error_mm);
    s.not_ok += r.status != PredictionStatus::kOk;
  }
  s.measured = ComputePositionMetrics(errors, length_at_rest_mm);
  if (RunHasTrueTip(run)) {
    std::vector<double> truth;
    truth.reserve(run.size());
    for (const RunRow& r : run) truth.push_back(r.true_error_mm);
    s.truth = ComputePositionMetrics(truth, length_at_rest_mm);
  }
  return s;
}

std::vector<std::string> DriveComments(const InverseModel& model, const Rig& rig) {
  return {
      "drive model=" + std::string(model.kind()) + " name=\"" + model.name() + "\"",
      "rig " + rig.Describe(),
      "length_at_rest_mm=" + FormatDouble(rig.length_at_rest_mm()),
  };
}

double LengthAtRestFromComments(const std::vector<std::string>& comments) {
  const std::string key = "length_at_rest_mm=";
  for (const std::string& c : comments) {
    if (c.rfind(key, 0) == 0) {
      try {
        std::size_t used = 0;
        const double v = std::stod(c.substr(key.size()), &used);
        if (used == c.size() - key.size()) return v;
      } catch (const std::exception&) {
      }
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace softik

