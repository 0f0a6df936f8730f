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

#include <Eigen/Core>

#include "core/dataset.h"
#include "core/types.h"
#include "studies/reach.h"

namespace softik {

struct Figure8Options {
  int waypoints = 41;              // the paper's 41; first and last coincide (closed path)
  // x = cx + half_width_x sin(t), y = cy + half_width_y sin(2t), mm. NaN (the
  // default): sized to the rig's workspace, half_width_x = workspace_fill
  // times the largest half width whose figure-8 (half_width_y = half_width_x
  // / 2) stays inside the workspace at the surface's mean pressure within the
  // margin; one given and the other NaN: the other from that 2:1 aspect.
  double half_width_x_mm = std::numeric_limits<double>::quiet_NaN();
  double half_width_y_mm = std::numeric_limits<double>::quiet_NaN();
  // NaN (the default): the model's tip (x, y) at equal pressures of the
  // surface's mean, the middle of the workspace.
  double centre_x_mm = std::numeric_limits<double>::quiet_NaN();
  double centre_y_mm = std::numeric_limits<double>::quiet_NaN();
  // z follows the workspace surface of tips whose pressures have this mean:
  // each waypoint's z is the model's tip z for the pressures with that mean
  // that reach its (x, y). NaN (the default): the middle of the limits.
  double mean_pressure_kpa = std::numeric_limits<double>::quiet_NaN();
  // The surface's pressures must keep this share of the limits' span (%) from
  // either limit, so the path stays well inside the pressure box.
  double margin_pct = 10.0;
  // Share of the largest figure-8 that fits, for sizes taken from the
  // workspace, in (0, 1].
  double workspace_fill = 0.7;
  ReachOptions reach;
  bool IsValid(std::string* error) const;
};

struct Figure8 {
  std::vector<Vec3> targets_mm;      // in path order
  double half_width_x_mm = 0.0;      // as used (given or from the workspace)
  double half_width_y_mm = 0.0;
  double centre_x_mm = 0.0;
  double centre_y_mm = 0.0;
  double workspace_half_width_mm = 0.0;  // the largest x half width that fits (NaN if not measured)
  bool sized_from_workspace = false;
  std::vector<Vec3> pressures_kpa;   // the model's pressures for each target (reachability check)
  double max_residual_mm = 0.0;      // worst reachability residual
  double mean_pressure_kpa = 0.0;    // the surface's mean pressure (options' or the middle)
  Vec3 min_pressure_kpa = Vec3::Zero();  // componentwise extremes of pressures_kpa
  Vec3 max_pressure_kpa = Vec3::Zero();
  std::vector<std::string> comments;  // provenance for the targets file
};

// Throws an input Error naming the first waypoint that cannot be placed on the
// surface within the margin, or that is not reachable within the limits. The
// model is only asked for pressures within the limits.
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

// The largest x half width (mm) of a 2:1 figure-8 centred at `centre_xy`
// whose points all lie inside the image, under model_tip, of the boundary of
// the pressures with mean `mean_kpa` within [lo_kpa, hi_kpa]; the workspace's
// edge is sampled at `samples` pressures (the model is asked nothing else).
double WorkspaceHalfWidthMm(const TipFunction& model_tip, double mean_kpa, double lo_kpa, double hi_kpa,
                            const Eigen::Vector2d& centre_xy, int samples = 96);

std::vector<Target> ToTargets(const Figure8& figure8);
std::vector<Vec3> TargetTips(const std::vector<Target>& targets);

}  // namespace softik
