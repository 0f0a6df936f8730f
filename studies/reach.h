// Reachability on the rig's model: find pressures within the limits that put
// the tip on a target, for any pressures -> tip function (an ideal simulated
// rig, an analytical forward model, ...). Used to check trajectories.
//
//   ReachResult r = SolvePressures(tip_fn, target_mm, limits, start_kpa, {});
//   if (!r.reachable) ... r.residual_mm says how far the best safe answer is.
#pragma once

#include <functional>
#include <string>

#include "core/types.h"

namespace softik {

// The tip (mm) the rig's model gives for pressures (kPa). May throw.
using TipFunction = std::function<Vec3(const Vec3& p_kpa)>;

struct ReachOptions {
  double tolerance_mm = 0.25;  // reachable when the tip is this close to the target
  int max_iterations = 60;     // damped Gauss-Newton iterations
  double fd_step_kpa = 0.25;   // finite-difference step of the Jacobian
  bool IsValid(std::string* error) const;
};

struct ReachResult {
  Vec3 pressures_kpa = Vec3::Zero();  // within the limits
  Vec3 tip_mm = Vec3::Zero();         // the model's tip for pressures_kpa
  double residual_mm = 0.0;           // |tip - target|
  int iterations = 0;
  bool reachable = false;             // residual_mm <= tolerance_mm
};

// Projected Levenberg-Marquardt on |tip(p) - target|^2 over the pressure box,
// started from `start_kpa` (clipped to the limits).
ReachResult SolvePressures(const TipFunction& tip, const Vec3& target_mm,
                           const PressureLimits& limits, const Vec3& start_kpa,
                           const ReachOptions& options);

// Forward-difference Jacobian d tip / d p (mm/kPa) at `p_kpa`, stepping
// inwards where a step outwards would leave the limits.
Mat3 TipJacobian(const TipFunction& tip, const Vec3& p_kpa, const Vec3& tip_at_p_mm,
                 const PressureLimits& limits, double step_kpa);

}  // namespace softik
