#include "studies/figure8.h"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "core/csv.h"
#include "core/error.h"

namespace softik {
namespace {

std::string Vec3Text(const Vec3& v) {
  return "(" + FormatDouble(v[0]) + ", " + FormatDouble(v[1]) + ", " + FormatDouble(v[2]) + ")";
}

// Pressures with mean `mean_kpa`, moved by (u, v) within the plane of equal mean.
Vec3 PlanePressures(double mean_kpa, const Eigen::Vector2d& uv) {
  const Vec3 e1 = Vec3(2.0, -1.0, -1.0) / std::sqrt(6.0);
  const Vec3 e2 = Vec3(0.0, 1.0, -1.0) / std::sqrt(2.0);
  return Vec3::Constant(mean_kpa) + uv[0] * e1 + uv[1] * e2;
}

// Newton on tip_xy(p(u, v)) = xy, from `uv`; returns the residual in mm.
double SolveOnSurface(const TipFunction& tip, double mean_kpa, const Eigen::Vector2d& xy,
                      const ReachOptions& options, Eigen::Vector2d* uv, Vec3* tip_mm) {
  Vec3 t = tip(PlanePressures(mean_kpa, *uv));
  double res = (t.head<2>() - xy).norm();
  double lambda = 1e-4;
  for (int it = 0; it < options.max_iterations && res > 0.01 * options.tolerance_mm; ++it) {
    Eigen::Matrix2d j;
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d q = *uv;
      q[c] += options.fd_step_kpa;
      j.col(c) = (tip(PlanePressures(mean_kpa, q)).head<2>() - t.head<2>()) / options.fd_step_kpa;
    }
    const Eigen::Vector2d r = t.head<2>() - xy;
    bool improved = false;
    for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
      Eigen::Matrix2d a = j.transpose() * j;
      a.diagonal() *= 1.0 + lambda;
      const Eigen::Vector2d step = a.ldlt().solve(-j.transpose() * r);
      const Eigen::Vector2d cand = *uv + step;
      const Vec3 tc = tip(PlanePressures(mean_kpa, cand));
      const double rc = (tc.head<2>() - xy).norm();
      if (std::isfinite(rc) && rc < res) {
        *uv = cand;
        t = tc;
        res = rc;
        lambda = std::max(lambda / 3.0, 1e-9);
        improved = true;
      } else {
        lambda = lambda * 10.0 + 1e-3;
      }
    }
    if (!improved) break;
  }
  *tip_mm = t;
  return res;
}

}  // namespace

bool Figure8Options::IsValid(std::string* error) const {
  if (waypoints < 5) {
    *error = "--waypoints must be at least 5";
    return false;
  }
  if (waypoints > 100000) {
    *error = "--waypoints must be at most 100000";
    return false;
  }
  if (std::isinf(mean_pressure_kpa)) {
    *error = "the figure-8's mean pressure must be finite (or NaN: the middle of the limits)";
    return false;
  }
  for (double v : {half_width_x_mm, half_width_y_mm, centre_x_mm, centre_y_mm, margin_pct}) {
    if (!std::isfinite(v)) {
      *error = "figure-8 options must be finite numbers";
      return false;
    }
  }
  if (half_width_x_mm <= 0.0 || half_width_y_mm <= 0.0) {
    *error = "figure-8 half widths must be positive";
    return false;
  }
  if (margin_pct < 0.0 || margin_pct >= 50.0) {
    *error = "figure-8 margin_pct must be in [0, 50)";
    return false;
  }
  return reach.IsValid(error);
}

ReachCheck CheckReachable(const std::vector<Vec3>& targets_mm, const TipFunction& model_tip,
                          const PressureLimits& limits, const ReachOptions& options) {
  ReachCheck check;
  Vec3 start = Vec3::Constant(0.5 * (limits.min_kpa + limits.max_kpa));
  for (const Vec3& target : targets_mm) {
    ReachResult r = SolvePressures(model_tip, target, limits, start, options);
    if (!r.reachable) {
      // A warm start can sit in a poor basin; retry from the middle of the box.
      ReachResult cold = SolvePressures(model_tip, target, limits,
                                        Vec3::Constant(0.5 * (limits.min_kpa + limits.max_kpa)),
                                        options);
      if (cold.residual_mm < r.residual_mm) r = cold;
    }
    check.max_residual_mm = std::max(check.max_residual_mm, r.residual_mm);
    check.unreachable += r.reachable ? 0 : 1;
    start = r.pressures_kpa;
    check.results.push_back(r);
  }
  return check;
}

Figure8 MakeFigure8(const Figure8Options& options, const TipFunction& model_tip,
                    const PressureLimits& limits) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  const double mean_kpa = std::isnan(options.mean_pressure_kpa)
                             ? 0.5 * (limits.min_kpa + limits.max_kpa)
                             : options.mean_pressure_kpa;
  const double margin_kpa = options.margin_pct / 100.0 * limits.span_kpa();
  const double lo = limits.min_kpa + margin_kpa, hi = limits.max_kpa - margin_kpa;
  if (mean_kpa < lo || mean_kpa > hi) {
    throw InputError("figure-8 mean pressure " + FormatDouble(mean_kpa) +
                     " kPa is outside the safe band [" + FormatDouble(lo) + ", " +
                     FormatDouble(hi) + "] kPa of the limits " + limits.ToString());
  }
  Figure8 f;
  const int n = options.waypoints;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * k / (n - 1);
    const Eigen::Vector2d xy(options.centre_x_mm + options.half_width_x_mm * std::sin(t),
                             options.centre_y_mm + options.half_width_y_mm * std::sin(2.0 * t));
    Vec3 tip;
    const double res = SolveOnSurface(model_tip, mean_kpa, xy, options.reach, &uv, &tip);
    const Vec3 p = PlanePressures(mean_kpa, uv);
    if (res > options.reach.tolerance_mm) {
      throw InputError("figure-8 waypoint " + std::to_string(k) + " at (x, y) = (" +
                       FormatDouble(xy[0]) + ", " + FormatDouble(xy[1]) +
                       ") mm is outside the workspace at mean pressure " +
                       FormatDouble(mean_kpa) + " kPa (closest tip " +
                       FormatDouble(res) + " mm away); make the figure-8 smaller");
    }
    if (p.minCoeff() < lo || p.maxCoeff() > hi) {
      throw InputError("figure-8 waypoint " + std::to_string(k) + " needs pressures " +
                       Vec3Text(p) + " kPa, outside the safe band [" + FormatDouble(lo) + ", " +
                       FormatDouble(hi) + "] kPa (" + FormatDouble(options.margin_pct) +
                       " % margin inside " + limits.ToString() + "); make the figure-8 smaller");
    }
    f.targets_mm.emplace_back(xy[0], xy[1], tip[2]);
  }
  const ReachCheck check = CheckReachable(f.targets_mm, model_tip, limits, options.reach);
  for (std::size_t k = 0; k < check.results.size(); ++k) {
    if (!check.results[k].reachable) {
      throw InputError("figure-8 waypoint " + std::to_string(k) + " " +
                       Vec3Text(f.targets_mm[k]) +
                       " mm is not reachable within the limits " + limits.ToString() +
                       ": the best pressures leave the tip " +
                       FormatDouble(check.results[k].residual_mm) + " mm away");
    }
    f.pressures_kpa.push_back(check.results[k].pressures_kpa);
  }
  f.max_residual_mm = check.max_residual_mm;
  f.mean_pressure_kpa = mean_kpa;
  f.min_pressure_kpa = f.max_pressure_kpa = f.pressures_kpa.front();
  for (const Vec3& p : f.pressures_kpa) {
    f.min_pressure_kpa = f.min_pressure_kpa.cwiseMin(p);
    f.max_pressure_kpa = f.max_pressure_kpa.cwiseMax(p);
  }
  f.comments = {
      "figure8 waypoints=" + std::to_string(n) +
          " half_width_x_mm=" + FormatDouble(options.half_width_x_mm) +
          " half_width_y_mm=" + FormatDouble(options.half_width_y_mm) +
          " centre_mm=(" + FormatDouble(options.centre_x_mm) + ", " +
          FormatDouble(options.centre_y_mm) + ")" +
          " mean_pressure_kpa=" + FormatDouble(mean_kpa),
      "reachable within limits " + limits.ToString() + ": max residual " +
          FormatDouble(f.max_residual_mm) + " mm (tolerance " +
          FormatDouble(options.reach.tolerance_mm) + " mm)",
  };
  return f;
}

std::vector<Target> ToTargets(const Figure8& figure8) {
  std::vector<Target> out;
  for (const Vec3& t : figure8.targets_mm) out.push_back(Target{t, std::nullopt});
  return out;
}

std::vector<Vec3> TargetTips(const std::vector<Target>& targets) {
  std::vector<Vec3> out;
  out.reserve(targets.size());
  for (const Target& t : targets) out.push_back(t.tip_mm);
  return out;
}

}  // namespace softik
