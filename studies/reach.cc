#include "studies/reach.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"

namespace softik {

bool ReachOptions::IsValid(std::string* error) const {
  if (!(tolerance_mm > 0.0) || !std::isfinite(tolerance_mm)) {
    *error = "reach tolerance_mm must be a positive number";
    return false;
  }
  if (max_iterations < 1) {
    *error = "reach max_iterations must be at least 1";
    return false;
  }
  if (!(fd_step_kpa > 0.0) || !std::isfinite(fd_step_kpa)) {
    *error = "reach fd_step_kpa must be a positive number";
    return false;
  }
  return true;
}

Mat3 TipJacobian(const TipFunction& tip, const Vec3& p_kpa, const Vec3& tip_at_p_mm,
                 const PressureLimits& limits, double step_kpa) {
  Mat3 j;
  for (int c = 0; c < 3; ++c) {
    Vec3 q = p_kpa;
    double h = step_kpa;
    if (q[c] + h > limits.max_kpa) h = -h;
    q[c] += h;
    j.col(c) = (tip(q) - tip_at_p_mm) / h;
  }
  return j;
}

ReachResult SolvePressures(const TipFunction& tip, const Vec3& target_mm,
                           const PressureLimits& limits, const Vec3& start_kpa,
                           const ReachOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  ReachResult r;
  r.pressures_kpa = limits.Clamp(start_kpa);
  r.tip_mm = tip(r.pressures_kpa);
  r.residual_mm = (r.tip_mm - target_mm).norm();
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations && r.residual_mm > 0.01 * options.tolerance_mm;
       ++it) {
    r.iterations = it + 1;
    const Mat3 j = TipJacobian(tip, r.pressures_kpa, r.tip_mm, limits, options.fd_step_kpa);
    const Vec3 residual = r.tip_mm - target_mm;
    const Mat3 jtj = j.transpose() * j;
    const Vec3 g = j.transpose() * residual;
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Mat3 a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-9).matrix();
      const Vec3 step = a.ldlt().solve(-g);
      const Vec3 p = limits.Clamp(r.pressures_kpa + step);
      const Vec3 t = tip(p);
      const double res = (t - target_mm).norm();
      if (std::isfinite(res) && res < r.residual_mm) {
        const bool tiny = (p - r.pressures_kpa).norm() < 1e-9;
        r.pressures_kpa = p;
        r.tip_mm = t;
        r.residual_mm = res;
        lambda = std::max(lambda / 3.0, 1e-9);
        improved = true;
        if (tiny) it = options.max_iterations;
      } else {
        lambda *= 8.0;
      }
    }
    if (!improved) break;
  }
  r.reachable = r.residual_mm <= options.tolerance_mm;
  return r;
}

}  // namespace softik
