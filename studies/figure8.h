// The paper's figure-8 target path: a figure-8 (lemniscate of Gerono) in the
// xy projection whose z follows the rig's workspace, every waypoint checked
// reachable within the limits on the rig's model (a TipFunction).
//
//   Figure8 f = MakeFigure8(Figure8Options{}, tip_fn, limits);
//   WriteTargets("figure8.csv", ToTargets(f), f.comments);
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "studies/reach.h"

namespace softik {

struct Figure8Options {
  int waypoints = 41;              // the paper's 41; first and last coincide (closed path)
  double half_width_x_mm = 40.0;   // x = cx + half_width_x sin(t)
  double half_width_y_mm = 20.0;   // y = cy + half_width_y sin(2t)
  double centre_x_mm = 0.0;
  double centre_y_mm = 0.0;
  // z follows the workspace surface of tips whose pressures have this mean:
  // each waypoint's z is the model's tip z for the pressures with that mean
  // that reach its (x, y). NaN (the default): the middle of the limits.
  double mean_pressure_kpa = std::numeric_limits<double>::quiet_NaN();
  // The surface's pressures must keep this share of the limits' span (%) from
  // either limit, so the path stays well inside the pressure box.
  double margin_pct = 10.0;
  ReachOptions reach;
  bool IsValid(std::string* error) const;
};

struct Figure8 {
  std::vector<Vec3> targets_mm;      // in path order
  std::vector<Vec3> pressures_kpa;   // the model's pressures for each target (reachability check)
  double max_residual_mm = 0.0;      // worst reachability residual
  double mean_pressure_kpa = 0.0;    // the surface's mean pressure (options' or the middle)
  Vec3 min_pressure_kpa = Vec3::Zero();  // componentwise extremes of pressures_kpa
  Vec3 max_pressure_kpa = Vec3::Zero();
  std::vector<std::string> comments;  // provenance for the targets file
};

// Throws an input Error naming the first waypoint that cannot be placed on the
// surface within the margin, or that is not reachable within the limits.
Figure8 MakeFigure8(const Figure8Options& options, const TipFunction& model_tip,
                    const PressureLimits& limits);

struct ReachCheck {
  std::vector<ReachResult> results;  // one per target, in order
  double max_residual_mm = 0.0;
  int unreachable = 0;
};
// Checks every target in path order (each solve warm-started from the
// previous answer, the first from the middle of the limits).
ReachCheck CheckReachable(const std::vector<Vec3>& targets_mm, const TipFunction& model_tip,
                          const PressureLimits& limits, const ReachOptions& options);

std::vector<Target> ToTargets(const Figure8& figure8);
std::vector<Vec3> TargetTips(const std::vector<Target>& targets);

}  // namespace softik
