#include "calibration/elongation_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "calibration/elongation_residual.h"
#include "core/error.h"

namespace softik {
namespace {

constexpr double kKpaPerMpa = 1000.0;
// Commanded pressures beyond this are no rig's (core/types.h bounds limits to
// far less); they would overflow the residuals.
constexpr double kMaxAbsPressureKpa = 1e6;

// Why row (pressure, length) cannot be fitted, or "" when it can.
std::string RowProblem(double pressure_kpa, double length_mm, const CalibrationOptions& o) {
  if (!std::isfinite(pressure_kpa) || !std::isfinite(length_mm)) return "is not finite";
  if (std::fabs(pressure_kpa) > kMaxAbsPressureKpa) {
    return "pressure " + std::to_string(pressure_kpa) + " kPa is beyond +-1e6 kPa";
  }
  if (!(length_mm > 0.0)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", length_mm);
    return std::string("chamber length must be > 0 mm (z_mm - cap_mm = ") + buf + ")";
  }
  if (length_mm > o.length_max_mm) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6g mm is longer than %.6g mm", length_mm, o.length_max_mm);
    return std::string("chamber length (z_mm - cap_mm) ") + buf + ", no actuator's";
  }
  return "";
}

std::string Format(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

}  // namespace

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "calibration: " + what;
    return false;
  };
  std::string why;
  if (!geometry.IsValid(&why)) return fail(why);
  if (!std::isfinite(loss_scale_kpa) || !(loss_scale_kpa > 0.0)) {
    return fail("loss_scale_kpa must be finite and > 0");
  }
  if (!(k_min_per_mpa > 0.0 && k_min_per_mpa < k_max_per_mpa && std::isfinite(k_max_per_mpa))) {
    return fail("need 0 < k_min_per_mpa < k_max_per_mpa < inf");
  }
  if (!(l0_min_mm > 0.0 && l0_min_mm < l0_max_mm && std::isfinite(l0_max_mm))) {
    return fail("need 0 < l0_min_mm < l0_max_mm < inf");
  }
  if (!(length_max_mm > 0.0) || !std::isfinite(length_max_mm)) {
    return fail("length_max_mm must be finite and > 0");
  }
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  return true;
}

std::string ToString(CalibrationOptions::Loss loss) {
  switch (loss) {
    case CalibrationOptions::Loss::kNone: return "none";
    case CalibrationOptions::Loss::kHuber: return "huber";
    case CalibrationOptions::Loss::kCauchy: return "cauchy";
  }
  return "none";
}

CalibrationOptions::Loss ParseLoss(const std::string& text, const std::string& what) {
  if (text == "none") return CalibrationOptions::Loss::kNone;
  if (text == "huber") return CalibrationOptions::Loss::kHuber;
  if (text == "cauchy") return CalibrationOptions::Loss::kCauchy;
  throw InputError(what + ": expected none, huber or cauchy, got '" + text + "'");
}

namespace {

// The rows' problems as an input Error (a bad row, too few distinct
// pressures, lengths that cannot identify the parameters); returns the lowest pressure.
double CheckRows(const std::vector<double>& pressures_kpa, const std::vector<double>& lengths_mm,
                 const CalibrationOptions& options) {
  const int n = static_cast<int>(lengths_mm.size());
  double p_min = std::numeric_limits<double>::infinity(), p_max = -p_min;
  double l_min = p_min, l_max = -p_min;
  for (int i = 0; i < n; ++i) {
    const std::string problem = RowProblem(pressures_kpa[i], lengths_mm[i], options);
    if (!problem.empty()) {
      throw InputError("calibration: row " + std::to_string(i + 1) + ": " + problem);
    }
    p_min = std::min(p_min, pressures_kpa[i]);
    p_max = std::max(p_max, pressures_kpa[i]);
    l_min = std::min(l_min, lengths_mm[i]);
    l_max = std::max(l_max, lengths_mm[i]);
  }
  if (!(p_max > p_min)) {
    throw InputError("calibration: every row has the pressure " + Format("%.6g", p_min, 0) +
                     " kPa; the fit needs at least two distinct pressures");
  }
  if (options.fit_l0 && !(l_max > l_min)) {
    throw InputError("calibration: every row has the chamber length " + Format("%.6g", l_min, 0) +
                     " mm (z_mm - cap_mm); k and l0 cannot be identified without lengths that "
                     "change with pressure");
  }
  if (!options.fit_l0 && l_min == options.geometry.l0_mm && l_max == options.geometry.l0_mm) {
    throw InputError("calibration: every row has the chamber length l0 = " +
                     Format("%.6g", l_min, 0) +
                     " mm (z_mm - cap_mm); with l0 fixed, k cannot be identified without rows "
                     "that stretch the chambers");
  }

  return p_min;
}

// The fit's start (*k, *l0).
void StartValues(const std::vector<double>& pressures_kpa, const std::vector<double>& lengths_mm,
                 const CalibrationOptions& options, double p_min, double* k_out, double* l0_out) {
  const int n = static_cast<int>(lengths_mm.size());
  // Start: l0 from the rows at the lowest pressure, extrapolated to 0 kPa with
  // the geometry's k; k by linear least squares in 1/k for that l0.
  double l0 = options.geometry.l0_mm;
  if (options.fit_l0) {
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (pressures_kpa[i] == p_min) {
        sum += lengths_mm[i];
        ++count;
      }
    }
    const double l_low = sum / count;
    // Near 0 kPa, l ~ l0 (1 + k P / 4).
    l0 = l_low / (1.0 + options.geometry.k_per_mpa * p_min / kKpaPerMpa / 4.0);
    l0 = std::clamp(l0, options.l0_min_mm * 1.000001, options.l0_max_mm * 0.999999);
  }
  double k = options.geometry.k_per_mpa;
  {
    double gg = 0.0, gp = 0.0;
    for (int i = 0; i < n; ++i) {
      const double lambda = lengths_mm[i] / l0;
      const double g = lambda - 1.0 / (lambda * lambda * lambda);
      gg += g * g;
      gp += g * pressures_kpa[i] / kKpaPerMpa;
    }
    if (gp > 0.0 && gg > 0.0) k = gg / gp;
    if (!std::isfinite(k)) k = options.geometry.k_per_mpa;
    k = std::clamp(k, options.k_min_per_mpa * 1.000001, options.k_max_per_mpa * 0.999999);
  }

  *k_out = k;
  *l0_out = l0;
}

}  // namespace

CalibrationResult CalibrateElongation(const std::vector<double>& pressures_kpa,
                                      const std::vector<double>& lengths_mm,
                                      const CalibrationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (pressures_kpa.size() != lengths_mm.size()) {
    throw InputError("calibration: pressures and lengths differ in number");
  }
  const int n = static_cast<int>(lengths_mm.size());
  const int n_params = options.fit_l0 ? 2 : 1;
  if (n < n_params + 1) {
    throw InputError("calibration: needs at least " + std::to_string(n_params + 1) +
                     " rows, got " + std::to_string(n));
  }
  const double p_min = CheckRows(pressures_kpa, lengths_mm, options);
  double k = 0.0, l0 = 0.0;
  StartValues(pressures_kpa, lengths_mm, options, p_min, &k, &l0);

  double k_param = k, l0_param = l0;
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    ceres::LossFunction* loss = nullptr;
    switch (options.loss) {
      case CalibrationOptions::Loss::kNone: break;
      case CalibrationOptions::Loss::kHuber:
        loss = new ceres::HuberLoss(options.loss_scale_kpa);
        break;
      case CalibrationOptions::Loss::kCauchy:
        loss = new ceres::CauchyLoss(options.loss_scale_kpa);
        break;
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<ElongationResidual, 1, 1, 1>(
            new ElongationResidual{pressures_kpa[i], lengths_mm[i]}),
        loss, &k_param, &l0_param);
  }
  problem.SetParameterLowerBound(&k_param, 0, options.k_min_per_mpa);
  problem.SetParameterUpperBound(&k_param, 0, options.k_max_per_mpa);
  problem.SetParameterLowerBound(&l0_param, 0, options.l0_min_mm);
  problem.SetParameterUpperBound(&l0_param, 0, options.l0_max_mm);
  if (!options.fit_l0) problem.SetParameterBlockConstant(&l0_param);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-15;
  solver_options.gradient_tolerance = 1e-15;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.num_threads = 1;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(k_param) || !std::isfinite(l0_param)) {
    throw RuntimeError("calibration: Ceres failed: " + summary.message);
  }

  CalibrationResult r;
  r.parameters = options.geometry;
  r.parameters.k_per_mpa = k_param;
  r.parameters.l0_mm = l0_param;
  r.n = n;
  r.iterations = static_cast<int>(summary.iterations.size()) - 1;
  r.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " +
                  summary.message;
  r.pressures_kpa = pressures_kpa;
  r.lengths_mm = lengths_mm;
  double ssr = 0.0;
  for (int i = 0; i < n; ++i) {
    double res = 0.0;
    ElongationResidual{pressures_kpa[i], lengths_mm[i]}(&k_param, &l0_param, &res);
    r.residuals_kpa.push_back(res);
    ssr += res * res;
  }
  r.rms_residual_kpa = std::sqrt(ssr / n);

  // Standard errors: ceres::Covariance of the (robustified) problem, which
  // assumes unit residual variance, scaled by s^2 = SSR / (n - p).
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.num_threads = 1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> blocks = {{&k_param, &k_param}};
  if (options.fit_l0) {
    blocks.emplace_back(&l0_param, &l0_param);
  }
  if (!covariance.Compute(blocks, &problem)) {
    // The data do not determine the parameters (e.g. no row stretches the
    // chambers away from l0): bad input, not a solver failure.
    throw InputError("calibration: the data cannot identify " +
                     std::string(options.fit_l0 ? "k and l0" : "k") +
                     " (the fit's covariance is rank deficient: the lengths do not change "
                     "enough with pressure)");
  }
  const double s2 = n > n_params ? ssr / (n - n_params) : 0.0;
  double var = 0.0;
  covariance.GetCovarianceBlock(&k_param, &k_param, &var);
  r.k_stderr_per_mpa = std::sqrt(std::max(0.0, var * s2));
  if (options.fit_l0) {
    covariance.GetCovarianceBlock(&l0_param, &l0_param, &var);
    r.l0_stderr_mm = std::sqrt(std::max(0.0, var * s2));
  }
  r.mu0_mpa = r.parameters.mu0_mpa();
  // mu0 = A / (k A'): d mu0 / dk = -mu0 / k.
  r.mu0_stderr_mpa = std::isfinite(r.mu0_mpa) ? r.mu0_mpa * r.k_stderr_per_mpa / k_param
                                              : std::numeric_limits<double>::quiet_NaN();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

CalibrationResult CalibrateElongation(const SampleFile& run, const CalibrationOptions& options) {
  std::vector<double> p, l;
  p.reserve(run.rows.size());
  l.reserve(run.rows.size());
  const bool located = !run.path.empty() && run.lines.size() == run.rows.size();
  for (std::size_t i = 0; i < run.rows.size(); ++i) {
    const SampleRow& row = run.rows[i];
    p.push_back(row.pressures_kpa[0]);
    l.push_back(row.tip_mm.z() - options.geometry.cap_mm);
    if (located) {
      const std::string problem = RowProblem(p.back(), l.back(), options);
      if (!problem.empty()) throw FileError(run.path, run.lines[i], 0, "calibration: " + problem);
    }
  }
  return CalibrateElongation(p, l, options);
}

std::string CalibrationResult::BriefReport() const {
  std::string s;
  s += Format("k   = %.6g +- %.3g MPa^-1 (eqs. 19-21)\n", parameters.k_per_mpa, k_stderr_per_mpa);
  s += Format("l0  = %.6g +- %.3g mm\n", parameters.l0_mm, l0_stderr_mm);
  if (std::isfinite(mu0_mpa)) {
    s += Format("mu0 = %.6g +- %.3g MPa (eq. 22, ", mu0_mpa, mu0_stderr_mpa);
    s += Format("A = %.6g mm^2, A' = %.6g mm^2)\n", parameters.chamber_area_mm2,
                parameters.projected_area_mm2);
  } else {
    s += "mu0 = unknown (eq. 22 needs the areas A and A')\n";
  }
  s += Format("rms residual = %.4g kPa over n = %.0f rows\n", rms_residual_kpa, n);
  s += Format("geometry: d = %.6g mm, cap = %.6g mm", parameters.d_mm, parameters.cap_mm);
  if (parameters.rotation_deg != 0.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ", chambers turned by %.4g deg", parameters.rotation_deg);
    s += buf;
  }
  s += "\n";
  s += "ceres: " + std::to_string(iterations) + " iterations, " + termination + "\n";
  return s;
}

ElongationCurve MakeElongationCurve(const CalibrationResult& result, int points) {
  if (points < 2) throw InputError("elongation curve: needs at least 2 points");
  ElongationCurve c;
  c.data_pressure_kpa = result.pressures_kpa;
  c.data_length_mm = result.lengths_mm;
  if (result.pressures_kpa.empty()) return c;
  const auto [lo, hi] =
      std::minmax_element(result.pressures_kpa.begin(), result.pressures_kpa.end());
  for (int i = 0; i < points; ++i) {
    const double p = *lo + (*hi - *lo) * i / (points - 1);
    c.curve_pressure_kpa.push_back(p);
    c.curve_length_mm.push_back(AnalyticalLengthMm(result.parameters, p));
  }
  return c;
}

}  // namespace softik
