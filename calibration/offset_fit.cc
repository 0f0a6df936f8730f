#include "calibration/offset_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "models/cc_kinematics.h"

namespace softik {

bool OffsetFitOptions::IsValid(std::string* error) const {
  if (!(std::isfinite(d_min_mm) && std::isfinite(d_max_mm) && d_min_mm > 0.0 && d_max_mm > d_min_mm)) {
    *error = "chamber offset fit: need 0 < d_min_mm < d_max_mm, finite";
    return false;
  }
  if (scan_points < 3 || scan_points > 100000) {
    *error = "chamber offset fit: scan_points must be in [3, 100000]";
    return false;
  }
  return true;
}

OffsetFitResult FitChamberOffset(const std::vector<Vec3>& pressures_kpa, const std::vector<Vec3>& tips_mm,
                                 const AnalyticalParameters& params, const OffsetFitOptions& options) {
  std::string why;
  if (!options.IsValid(&why) || !params.IsValid(&why)) throw InputError(why);
  if (pressures_kpa.size() != tips_mm.size() || pressures_kpa.empty()) {
    throw InputError("chamber offset fit: need as many tips as pressure rows, at least one");
  }
  // The chamber lengths do not depend on d: computed once.
  std::vector<std::array<double, 3>> lengths(pressures_kpa.size());
  bool bends = false;
  for (std::size_t i = 0; i < pressures_kpa.size(); ++i) {
    const Vec3& p = pressures_kpa[i];
    if (!p.allFinite() || !tips_mm[i].allFinite()) {
      throw InputError("chamber offset fit: row " + std::to_string(i + 1) + " is not finite");
    }
    for (int c = 0; c < 3; ++c) lengths[i][c] = AnalyticalLengthMm(params, p[c]);
    bends = bends || p.maxCoeff() > p.minCoeff();
  }
  if (!bends) {
    throw InputError("chamber offset fit: every row has equal pressures; the chamber offset d "
                     "needs rows that bend the actuator");
  }
  // Model tips in the body's frame at d; the rotation about z that carries
  // them closest to the measured tips maximises sum a.(R b) in the xy-plane.
  std::vector<Vec3> model(lengths.size());
  const auto rotation_for = [&](double d_mm) {
    double cross = 0.0, dot = 0.0;
    for (std::size_t i = 0; i < lengths.size(); ++i) {
      double tip[3];
      cc::TipFromLengths(lengths[i].data(), d_mm, params.cap_mm, tip);
      model[i] = Vec3(tip[0], tip[1], tip[2]);
      cross += model[i].x() * tips_mm[i].y() - model[i].y() * tips_mm[i].x();
      dot += model[i].x() * tips_mm[i].x() + model[i].y() * tips_mm[i].y();
    }
    if (!options.fit_rotation) return params.rotation_deg * std::numbers::pi / 180.0;
    return std::isfinite(cross) && std::isfinite(dot) ? std::atan2(cross, dot) : 0.0;
  };
  const auto cost_at = [&](double d_mm, double* rotation_rad) {
    const double r = rotation_for(d_mm);
    if (rotation_rad != nullptr) *rotation_rad = r;
    const double c = std::cos(r), s = std::sin(r);
    double sum = 0.0;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const Vec3& a = model[i];
      sum += (Vec3(c * a.x() - s * a.y(), s * a.x() + c * a.y(), a.z()) - tips_mm[i]).squaredNorm();
    }
    return std::isfinite(sum) ? sum / static_cast<double>(model.size()) : HUGE_VAL;
  };
  const auto cost = [&](double d_mm) { return cost_at(d_mm, nullptr); };
  // Coarse scan in log d, then golden-section search between the best
  // point's neighbours.
  const double a = std::log(options.d_min_mm), b = std::log(options.d_max_mm);
  const int n = options.scan_points;
  int best = 0;
  double best_cost = HUGE_VAL;
  for (int k = 0; k < n; ++k) {
    const double c = cost(std::exp(a + (b - a) * k / (n - 1)));
    if (c < best_cost) best_cost = c, best = k;
  }
  double lo = a + (b - a) * std::max(0, best - 1) / (n - 1);
  double hi = a + (b - a) * std::min(n - 1, best + 1) / (n - 1);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = cost(std::exp(x1)), f2 = cost(std::exp(x2));
  for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
    if (f1 <= f2) {
      hi = x2, x2 = x1, f2 = f1;
      x1 = hi - g * (hi - lo), f1 = cost(std::exp(x1));
    } else {
      lo = x1, x1 = x2, f1 = f2;
      x2 = lo + g * (hi - lo), f2 = cost(std::exp(x2));
    }
  }
  OffsetFitResult r;
  r.d_mm = std::exp(f1 <= f2 ? x1 : x2);
  double c = std::min(f1, f2);
  if (best_cost < c) {  // a scan point beat the refinement (flat or ragged cost)
    r.d_mm = std::exp(a + (b - a) * best / (n - 1));
    c = best_cost;
  }
  double rotation_rad = 0.0;
  c = cost_at(r.d_mm, &rotation_rad);
  r.rotation_deg = rotation_rad * 180.0 / std::numbers::pi;
  r.rms_tip_error_mm = std::sqrt(c);
  r.at_bound = best == 0 || best == n - 1;
  r.n = static_cast<int>(lengths.size());
  return r;
}

}  // namespace softik
