#include "solvers/spline_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "core/csv.h"
#include "core/error.h"
#include "core/parallel.h"

namespace softik {
namespace {

using Matrix = Eigen::MatrixXd;

// One distinct commanded pressure: its tensor basis (64 indices and values)
// and, per fold, the sum of its tips and the number of rows.
struct Point {
  Vec3 pressures_kpa = Vec3::Zero();
  std::array<int, 64> index{};
  std::array<double, 64> value{};
  std::vector<Vec3> tip_sum;  // per fold
  std::vector<int> count;     // per fold
  Vec3 total_sum = Vec3::Zero();
  int total = 0;
};

void FillBasis(const SplineBox& box, Point* p) {
  const int n = box.basis_per_axis();
  SplineAxisBasis b[3];
  for (int k = 0; k < 3; ++k) {
    b[k] = EvaluateSplineAxis(p->pressures_kpa[k], box.min_kpa[k], box.max_kpa[k], box.intervals);
  }
  int m = 0;
  for (int a = 0; a < 4; ++a) {
    for (int c = 0; c < 4; ++c) {
      for (int e = 0; e < 4; ++e, ++m) {
        p->index[m] = ((b[0].first + a) * n + (b[1].first + c)) * n + b[2].first + e;
        p->value[m] = b[0].value[a] * b[1].value[c] * b[2].value[e];
      }
    }
  }
}

// Sum over the three chambers of the second-difference penalty D2'D2 along
// that chamber, on the n x n x n coefficient grid.
Matrix Penalty(int n) {
  Matrix d2tt = Matrix::Zero(n, n);
  for (int r = 0; r + 2 < n; ++r) {
    const double d[3] = {1.0, -2.0, 1.0};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) d2tt(r + a, r + b) += d[a] * d[b];
    }
  }
  const int size = n * n * n;
  Matrix p = Matrix::Zero(size, size);
  const auto at = [n](int i, int j, int k) { return (i * n + j) * n + k; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        for (int o = 0; o < n; ++o) {
          p(at(i, j, k), at(o, j, k)) += d2tt(i, o);
          p(at(i, j, k), at(i, o, k)) += d2tt(j, o);
          p(at(i, j, k), at(i, j, o)) += d2tt(k, o);
        }
      }
    }
  }
  return p;
}

// The weighted normal equations of the points, leaving fold `out` out (-1:
// none): G = B'WB and R = B'WY, W the row counts, Y the mean tips.
void Normal(const std::vector<Point>& points, int out, int size, Matrix* g, Matrix* r) {
  *g = Matrix::Zero(size, size);
  *r = Matrix::Zero(size, 3);
  for (const Point& p : points) {
    const int w = out < 0 ? p.total : p.total - p.count[static_cast<std::size_t>(out)];
    if (w == 0) continue;
    const Vec3 sum = out < 0 ? p.total_sum : Vec3(p.total_sum - p.tip_sum[static_cast<std::size_t>(out)]);
    for (int a = 0; a < 64; ++a) {
      const double wa = p.value[a];
      if (wa == 0.0) continue;
      for (int b = 0; b < 64; ++b) (*g)(p.index[a], p.index[b]) += w * wa * p.value[b];
      for (int k = 0; k < 3; ++k) (*r)(p.index[a], k) += wa * sum[k];
    }
  }
}

// Coefficients of (G + lambda P + ridge I) c = R, as three axes' vectors.
std::array<std::vector<double>, 3> Solve(const Matrix& g, const Matrix& r, const Matrix& penalty, double lambda) {
  const double scale = g.trace() / penalty.trace();
  Matrix a = g + (lambda * scale) * penalty;
  a.diagonal().array() += 1e-12 * g.trace() / static_cast<double>(g.rows());
  const Eigen::LLT<Matrix> llt(a);
  if (llt.info() != Eigen::Success) throw RuntimeError("spline fit: the normal equations are not positive definite");
  const Matrix c = llt.solve(r);
  std::array<std::vector<double>, 3> out;
  for (int k = 0; k < 3; ++k) out[static_cast<std::size_t>(k)].assign(c.col(k).data(), c.col(k).data() + c.rows());
  return out;
}

// Sum of squared tip errors of fold `fold`'s rows, and their number.
std::pair<double, int> FoldError(const SplineForwardModel& f, const std::vector<Point>& points, int fold,
                                 bool by_rows) {
  double ss = 0.0;
  int n = 0;
  for (const Point& p : points) {
    const int c = p.count[static_cast<std::size_t>(fold)];
    if (c == 0) continue;
    const Vec3 mean = p.tip_sum[static_cast<std::size_t>(fold)] / c;
    // By rows: the squared errors of the left-out repetitions about their
    // own mean add a constant to every candidate, so their mean's error,
    // counted c times, ranks the candidates the same.
    ss += (by_rows ? c : 1) * (f.Tip(p.pressures_kpa) - mean).squaredNorm();
    n += by_rows ? c : 1;
  }
  return {ss, n};
}

int DefaultIntervals(const std::vector<Point>& points) {
  std::size_t most = 0;
  for (int k = 0; k < 3; ++k) {
    std::set<double> levels;
    for (const Point& p : points) levels.insert(p.pressures_kpa[k]);
    most = std::max(most, levels.size());
  }
  return std::clamp(static_cast<int>(most) - 1, 2, 6);
}

}  // namespace

bool SplineFitOptions::IsValid(std::string* error) const {
  if (intervals != 0 && (intervals < 1 || intervals > SplineBox::kMaxIntervals)) {
    *error = "spline: intervals must be 0 (from the data) or in [1, " + std::to_string(SplineBox::kMaxIntervals) + "]";
    return false;
  }
  if (smoothing.empty() ||
      std::any_of(smoothing.begin(), smoothing.end(), [](double l) { return !(l > 0.0 && std::isfinite(l)); })) {
    *error = "spline: smoothing candidates must be finite and > 0";
    return false;
  }
  if (folds < 2 || folds > 100) {
    *error = "spline: folds must be in [2, 100]";
    return false;
  }
  if (threads < 0) {
    *error = "spline: threads must be >= 0";
    return false;
  }
  return true;
}

namespace {

// An input Error unless the points vary every chamber and are at least 8.
void RequireSpread(const std::vector<Point>& points) {
  for (int k = 0; k < 3; ++k) {
    std::set<double> levels;
    for (const Point& p : points) levels.insert(p.pressures_kpa[k]);
    if (levels.size() < 2) {
      throw InputError("spline: chamber " + std::to_string(k + 1) + " has one commanded level only; the samples "
                       "cannot determine a spline (a grid or scattered pressures varying every chamber)");
    }
  }
  if (points.size() < 8) {
    throw InputError("spline: " + std::to_string(points.size()) +
                     " distinct commanded pressures; at least 8 are needed");
  }
}

}  // namespace

std::unique_ptr<SplineForwardModel> FitSplineForward(const std::vector<SampleRow>& rows,
                                                     const PressureLimits& limits,
                                                     const SplineFitOptions& options, SplineFitReport* report) {
  if (std::string why; !options.IsValid(&why)) throw InputError(why);
  // Folds: the repetitions when every row has one and there are at least 2.
  std::set<long> reps;
  bool all_reps = !rows.empty();
  for (const SampleRow& r : rows) {
    if (!r.rep) {
      all_reps = false;
      break;
    }
    reps.insert(*r.rep);
  }
  const bool by_rows = all_reps && reps.size() >= 2;
  const std::vector<long> rep_list(reps.begin(), reps.end());
  const int folds = by_rows ? static_cast<int>(std::min<std::size_t>(rep_list.size(), 10)) : options.folds;

  // The distinct commanded pressures, in sorted order.
  std::map<std::array<double, 3>, std::size_t> index;
  std::vector<Point> points;
  SplineBox box;
  box.min_kpa = Vec3::Constant(limits.min_kpa);
  box.max_kpa = Vec3::Constant(limits.max_kpa);
  for (const SampleRow& r : rows) {
    const Vec3& p = r.pressures_kpa;
    if (!(p.minCoeff() >= kLowestLimitKpa && p.maxCoeff() <= kHighestLimitKpa)) {
      throw InputError("spline: commanded pressure (" + FormatDouble(p[0]) + ", " + FormatDouble(p[1]) + ", " +
                       FormatDouble(p[2]) + ") kPa is outside [-101.325, 1000] kPa");
    }
    box.min_kpa = box.min_kpa.cwiseMin(p);
    box.max_kpa = box.max_kpa.cwiseMax(p);
    index.emplace(std::array<double, 3>{p[0], p[1], p[2]}, 0);
  }
  points.resize(index.size());
  {
    std::size_t i = 0;
    for (auto& [key, at] : index) {
      at = i;
      points[i].pressures_kpa = Vec3(key[0], key[1], key[2]);
      points[i].tip_sum.assign(static_cast<std::size_t>(folds), Vec3::Zero());
      points[i].count.assign(static_cast<std::size_t>(folds), 0);
      ++i;
    }
  }
  for (const SampleRow& r : rows) {
    Point& p = points[index.at({r.pressures_kpa[0], r.pressures_kpa[1], r.pressures_kpa[2]})];
    const std::size_t fold =
        by_rows ? static_cast<std::size_t>(std::lower_bound(rep_list.begin(), rep_list.end(), *r.rep) -
                                            rep_list.begin()) % static_cast<std::size_t>(folds)
                : static_cast<std::size_t>(&p - points.data()) % static_cast<std::size_t>(folds);
    p.tip_sum[fold] += r.tip_mm;
    ++p.count[fold];
    p.total_sum += r.tip_mm;
    ++p.total;
  }
  RequireSpread(points);
  box.intervals = options.intervals != 0 ? options.intervals : DefaultIntervals(points);
  for (Point& p : points) FillBasis(box, &p);
  const int size = box.coefficients();
  const Matrix penalty = Penalty(box.basis_per_axis());

  // Cross-validation: every (fold, candidate) fit, in parallel; each result
  // lands in its own slot, so the choice is the same for any thread count.
  const std::size_t nc = options.smoothing.size();
  std::vector<Matrix> g(static_cast<std::size_t>(folds)), r(static_cast<std::size_t>(folds));
  ParallelFor(static_cast<std::size_t>(folds), options.threads, [&](std::size_t f) {
    Normal(points, static_cast<int>(f), size, &g[f], &r[f]);
  });
  std::vector<std::pair<double, int>> errors(static_cast<std::size_t>(folds) * nc, {0.0, 0});
  ParallelFor(errors.size(), options.threads, [&](std::size_t i) {
    const std::size_t f = i / nc, c = i % nc;
    if (g[f].trace() == 0.0) return;  // nothing left to fit
    const SplineForwardModel model(box, Solve(g[f], r[f], penalty, options.smoothing[c]));
    errors[i] = FoldError(model, points, static_cast<int>(f), by_rows);
  });
  std::vector<double> cv(nc);
  std::size_t best = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    double ss = 0.0;
    int n = 0;
    for (std::size_t f = 0; f < static_cast<std::size_t>(folds); ++f) {
      ss += errors[f * nc + c].first;
      n += errors[f * nc + c].second;
    }
    cv[c] = n > 0 ? std::sqrt(ss / n) : std::numeric_limits<double>::infinity();
    if (cv[c] < cv[best]) best = c;
  }
  Matrix g_all, r_all;
  Normal(points, -1, size, &g_all, &r_all);
  auto model = std::make_unique<SplineForwardModel>(box, Solve(g_all, r_all, penalty, options.smoothing[best]));
  if (report != nullptr) {
    report->box = box;
    report->smoothing = options.smoothing[best];
    report->folds = folds;
    report->cross_validation = by_rows ? "repetitions (" + std::to_string(folds) + " folds)"
                                       : std::to_string(folds) + " folds of the distinct pressures";
    report->cv_rms_mm = cv;
    double ss = 0.0;
    int n = 0;
    for (const Point& p : points) {
      ss += p.total * (model->Tip(p.pressures_kpa) - p.total_sum / p.total).squaredNorm();
      n += p.total;
    }
    report->fit_rms_mm = std::sqrt(ss / n);
    report->rows = rows.size();
    report->points = points.size();
  }
  return model;
}

}  // namespace softik
