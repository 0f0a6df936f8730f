#include "studies/figure8.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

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
      // Forwards, or backwards where a step forwards leaves the limits (the
      // tip function answers NaN there).
      double h = options.fd_step_kpa;
      Eigen::Vector2d q = *uv;
      q[c] += h;
      Vec3 tq = tip(PlanePressures(mean_kpa, q));
      if (!tq.allFinite()) {
        h = -h;
        q[c] = (*uv)[c] + h;
        tq = tip(PlanePressures(mean_kpa, q));
      }
      j.col(c) = (tq.head<2>() - t.head<2>()) / h;
    }
    if (!j.allFinite()) break;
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

// The unit direction at angle a in the plane of equal mean.
Vec3 PlaneDirection(double a) {
  const Vec3 e1 = Vec3(2.0, -1.0, -1.0) / std::sqrt(6.0);
  const Vec3 e2 = Vec3(0.0, 1.0, -1.0) / std::sqrt(2.0);
  return std::cos(a) * e1 + std::sin(a) * e2;
}

// How far from (mean, mean, mean) along w the pressures stay within [lo, hi].
double RayToBand(double mean_kpa, const Vec3& w, double lo_kpa, double hi_kpa) {
  double rho = HUGE_VAL;
  for (int i = 0; i < 3; ++i) {
    if (w[i] > 1e-12) rho = std::min(rho, (hi_kpa - mean_kpa) / w[i]);
    if (w[i] < -1e-12) rho = std::min(rho, (lo_kpa - mean_kpa) / w[i]);
  }
  return std::max(rho, 0.0);
}

// Distance from `o` along the unit `dir` to the closed polygon's nearest
// edge crossing; 0 when the ray crosses none (o outside the polygon).
double RayToPolygon(const Eigen::Vector2d& o, const Eigen::Vector2d& dir,
                    const std::vector<Eigen::Vector2d>& poly) {
  double best = HUGE_VAL;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Eigen::Vector2d a = poly[k], b = poly[(k + 1) % poly.size()];
    const Eigen::Vector2d e = b - a;
    const double den = dir[0] * (-e[1]) - dir[1] * (-e[0]);
    if (std::abs(den) < 1e-15) continue;
    const Eigen::Vector2d r = a - o;
    // o + t dir = a + s e  ->  t dir - s e = r
    const double t = (r[0] * (-e[1]) - r[1] * (-e[0])) / den;
    const double u = (dir[0] * r[1] - dir[1] * r[0]) / den;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return std::isfinite(best) ? best : 0.0;
}

}  // namespace

double WorkspaceHalfWidthMm(const TipFunction& model_tip, double mean_kpa, double lo_kpa, double hi_kpa,
                            const Eigen::Vector2d& centre_xy, int samples) {
  if (samples < 8) throw InputError("workspace: at least 8 samples of its edge");
  std::vector<Eigen::Vector2d> poly;
  for (int k = 0; k < samples; ++k) {
    const Vec3 w = PlaneDirection(2.0 * std::numbers::pi * k / samples);
    double rho = RayToBand(mean_kpa, w, lo_kpa, hi_kpa);
    // Where the model finds no tip at the edge (e.g. no equilibrium), the
    // workspace is taken to end nearer, conservatively.
    for (int attempt = 0; attempt < 6; ++attempt, rho *= 0.8) {
      Vec3 tip = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      try {
        tip = model_tip(Vec3::Constant(mean_kpa) + rho * w);
      } catch (const Error&) {
      }
      if (tip.allFinite()) {
        poly.push_back(tip.head<2>());
        break;
      }
    }
  }
  if (poly.size() < 3) return 0.0;
  // The 2:1 figure-8 of x half width 1, (sin t, sin 2t / 2), densely.
  double s = HUGE_VAL;
  const int n = 720;
  for (int j = 0; j < n; ++j) {
    const double t = 2.0 * std::numbers::pi * (j + 0.5) / n;
    const Eigen::Vector2d u(std::sin(t), 0.5 * std::sin(2.0 * t));
    const double len = u.norm();
    if (len < 1e-6) continue;
    s = std::min(s, RayToPolygon(centre_xy, u / len, poly) / len);
  }
  return std::isfinite(s) ? s : 0.0;
}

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
  // NaN sizes and centre: from the workspace.
  for (double v : {half_width_x_mm, half_width_y_mm, centre_x_mm, centre_y_mm}) {
    if (std::isinf(v)) {
      *error = "figure-8 options must be finite numbers";
      return false;
    }
  }
  if (!std::isfinite(margin_pct)) {
    *error = "figure-8 options must be finite numbers";
    return false;
  }
  if (half_width_x_mm <= 0.0 || half_width_y_mm <= 0.0) {
    *error = "figure-8 half widths must be positive";
    return false;
  }
  if (!(workspace_fill > 0.0 && workspace_fill <= 1.0)) {
    *error = "figure-8 --fill (workspace_fill) must be in (0, 1]";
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

namespace {

// The figure-8 of the given size and centre (MakeFigure8's work once the
// size is known).
Figure8 BuildFigure8(const Figure8Options& options, const TipFunction& tip, const PressureLimits& limits,
                     double mean_kpa, double lo, double hi, double hx, double hy, double cx, double cy) {
  Figure8 f;
  const int n = options.waypoints;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * k / (n - 1);
    const Eigen::Vector2d xy(cx + hx * std::sin(t), cy + hy * std::sin(2.0 * t));
    Vec3 tip_mm;
    const double res = SolveOnSurface(tip, mean_kpa, xy, options.reach, &uv, &tip_mm);
    const Vec3 p = PlanePressures(mean_kpa, uv);
    if (!(res <= options.reach.tolerance_mm)) {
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
    f.targets_mm.emplace_back(xy[0], xy[1], tip_mm[2]);
  }
  const ReachCheck check = CheckReachable(f.targets_mm, tip, limits, options.reach);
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
  f.half_width_x_mm = hx;
  f.half_width_y_mm = hy;
  f.centre_x_mm = cx;
  f.centre_y_mm = cy;
  return f;
}

}  // namespace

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
  // The model is never asked beyond the limits: NaN there.
  const TipFunction tip = [&model_tip, &limits](const Vec3& p) -> Vec3 {
    if (!limits.Contains(p)) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    return model_tip(p);
  };
  double cx = options.centre_x_mm, cy = options.centre_y_mm;
  if (std::isnan(cx) || std::isnan(cy)) {
    const Vec3 middle = tip(Vec3::Constant(mean_kpa));
    if (std::isnan(cx)) cx = middle[0];
    if (std::isnan(cy)) cy = middle[1];
  }
  double hx = options.half_width_x_mm, hy = options.half_width_y_mm;
  const bool from_workspace = std::isnan(hx) && std::isnan(hy);
  double workspace_mm = std::numeric_limits<double>::quiet_NaN();
  if (from_workspace) {
    workspace_mm = WorkspaceHalfWidthMm(tip, mean_kpa, lo, hi, Eigen::Vector2d(cx, cy));
    if (!(workspace_mm > 0.0)) {
      throw InputError("figure-8: the workspace at mean pressure " + FormatDouble(mean_kpa) +
                       " kPa within the safe band [" + FormatDouble(lo) + ", " + FormatDouble(hi) +
                       "] kPa leaves no room around its centre (" + FormatDouble(cx) + ", " +
                       FormatDouble(cy) + ") mm");
    }
    hx = options.workspace_fill * workspace_mm;
    hy = 0.5 * hx;
  } else if (std::isnan(hx)) {
    hx = 2.0 * hy;
  } else if (std::isnan(hy)) {
    hy = 0.5 * hx;
  }
  Figure8 f;
  // The workspace's edge is sampled, not exact: a figure-8 sized from it that
  // still grazes the edge is shrunk a little, a few times at most.
  for (int attempt = 0;; ++attempt) {
    try {
      f = BuildFigure8(options, tip, limits, mean_kpa, lo, hi, hx, hy, cx, cy);
      break;
    } catch (const Error& e) {
      if (!from_workspace || attempt >= 5 || e.kind() != ErrorKind::kInput) throw;
      hx *= 0.85;
      hy *= 0.85;
    }
  }
  f.workspace_half_width_mm = workspace_mm;
  f.sized_from_workspace = from_workspace;
  f.mean_pressure_kpa = mean_kpa;
  f.min_pressure_kpa = f.max_pressure_kpa = f.pressures_kpa.front();
  for (const Vec3& p : f.pressures_kpa) {
    f.min_pressure_kpa = f.min_pressure_kpa.cwiseMin(p);
    f.max_pressure_kpa = f.max_pressure_kpa.cwiseMax(p);
  }
  f.comments = {
      "figure8 waypoints=" + std::to_string(options.waypoints) +
          " half_width_x_mm=" + FormatDouble(hx) + " half_width_y_mm=" + FormatDouble(hy) +
          " centre_mm=(" + FormatDouble(cx) + ", " + FormatDouble(cy) + ")" +
          " mean_pressure_kpa=" + FormatDouble(mean_kpa) +
          (from_workspace ? " workspace_half_width_mm=" + FormatDouble(workspace_mm) +
                                " workspace_fill=" + FormatDouble(options.workspace_fill)
                          : std::string()),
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
