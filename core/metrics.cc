#include "core/metrics.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace softik {

PressureMetrics ComputePressureMetrics(const std::vector<Vec3>& predicted,
                                       const std::vector<Vec3>& truth,
                                       const PressureLimits& limits) {
  if (predicted.size() != truth.size() || truth.empty()) {
    throw RuntimeError("metrics need as many predictions as true values, and at least one");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = truth.size();
  PressureMetrics m;
  m.n_pairs = static_cast<int>(3 * n);
  double ape_sum = 0.0, ape_max = 0.0, sq_sum = 0.0, r2_sum = 0.0;
  int ape_n = 0;
  for (int c = 0; c < 3; ++c) {
    double mean = 0.0;
    for (const auto& t : truth) mean += t[c];
    mean /= static_cast<double>(n);
    double ss_res = 0.0, ss_tot = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = predicted[i][c] - truth[i][c];
      ss_res += e * e;
      ss_tot += (truth[i][c] - mean) * (truth[i][c] - mean);
      if (truth[i][c] == 0.0) {
        ++m.n_zero_excluded;
      } else {
        const double ape = std::fabs(e) / std::fabs(truth[i][c]) * 100.0;
        ape_sum += ape;
        ape_max = std::max(ape_max, ape);
        ++ape_n;
      }
    }
    sq_sum += ss_res;
    r2_sum += ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : (ss_res == 0.0 ? 1.0 : 0.0);
  }
  m.mape_pct = ape_n > 0 ? ape_sum / ape_n : nan;
  m.max_ape_pct = ape_n > 0 ? ape_max : nan;
  m.r2 = r2_sum / 3.0;
  m.rmse_kpa = std::sqrt(sq_sum / static_cast<double>(3 * n));
  m.rmse_pct_span = m.rmse_kpa / limits.span_kpa() * 100.0;
  return m;
}

PositionMetrics ComputePositionMetrics(const std::vector<double>& errors_mm,
                                       double length_at_rest_mm) {
  PositionMetrics m;
  m.n = static_cast<int>(errors_mm.size());
  if (errors_mm.empty()) throw RuntimeError("position metrics need at least one waypoint");
  double sum = 0.0;
  for (double e : errors_mm) {
    sum += e;
    m.max_mm = std::max(m.max_mm, e);
  }
  m.mean_mm = sum / m.n;
  double ss = 0.0;
  for (double e : errors_mm) ss += (e - m.mean_mm) * (e - m.mean_mm);
  m.std_mm = m.n > 1 ? std::sqrt(ss / (m.n - 1)) : 0.0;
  m.mean_pct_length = m.mean_mm / length_at_rest_mm * 100.0;
  return m;
}

}  // namespace softik
