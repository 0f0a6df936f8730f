#include "solvers/train_beyond.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "core/error.h"
#include "core/parallel.h"
#include "core/seed.h"
#include "solvers/train_bp.h"

namespace softik {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Least-squares h >= 0 of r on s (one per chamber, or one shared), and the
// residual sum of squares. A play lags in the direction of motion, so the
// command leads the realised pressure: h < 0 is not physical and is clipped.
void FitOffset(const std::vector<Vec3>& r, const std::vector<Vec3>& s, bool shared, Vec3* h,
               double* ss) {
  Vec3 num = Vec3::Zero(), den = Vec3::Zero();
  for (std::size_t n = 0; n < r.size(); ++n) {
    num += r[n].cwiseProduct(s[n]);
    den += s[n].cwiseProduct(s[n]);
  }
  if (shared) {
    const double d = den.sum();
    *h = Vec3::Constant(d > 1e-12 ? std::max(0.0, num.sum() / d) : 0.0);
  } else {
    for (int i = 0; i < 3; ++i) (*h)[i] = den[i] > 1e-12 ? std::max(0.0, num[i] / den[i]) : 0.0;
  }
  *ss = 0.0;
  for (std::size_t n = 0; n < r.size(); ++n) *ss += (r[n] - h->cwiseProduct(s[n])).squaredNorm();
}

std::vector<Vec3> Directions(const std::vector<HistorySample>& rows, double delta_kpa) {
  std::vector<Vec3> s(rows.size());
  for (std::size_t n = 0; n < rows.size(); ++n) {
    for (int i = 0; i < 3; ++i) {
      s[n][i] = std::tanh((rows[n].commanded_kpa[i] - rows[n].previous_kpa[i]) / delta_kpa);
    }
  }
  return s;
}

}  // namespace

bool EnsembleOptions::IsValid(std::string* error) const {
  if (members < 2 || members > 1000) {
    *error = "ensemble: members must be in [2, 1000] (got " + std::to_string(members) + ")";
    return false;
  }
  if (num_threads < 0) {
    *error = "ensemble: threads must be >= 0";
    return false;
  }
  return true;
}

std::unique_ptr<EnsembleModel> TrainEnsemble(const Pairs& train, const EnsembleOptions& options,
                                             const TrainerOptions& base,
                                             const PressureLimits& limits,
                                             EnsembleSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (!base.IsValid(&why)) throw InputError(why);
  if (!limits.IsValid(&why)) throw InputError("ensemble: " + why);
  if (train.size() < 2) throw InputError("ensemble: needs at least two training pairs");
  const std::size_t k_members = static_cast<std::size_t>(options.members);
  std::vector<BpNetwork> members(k_members);
  std::vector<double> mse(k_members, 0.0);
  ParallelFor(k_members, options.num_threads, [&](std::size_t k) {
    TrainerOptions o = base;
    o.seed = SplitMix64(base.seed ^ SplitMix64(k + 1));
    o.num_threads = 1;
    std::vector<Vec3> tips, pressures;
    tips.reserve(train.size());
    pressures.reserve(train.size());
    if (options.bootstrap) {
      std::mt19937_64 rng(o.seed);  // its output sequence is fixed by the standard
      for (std::size_t n = 0; n < train.size(); ++n) {
        const std::size_t i = static_cast<std::size_t>(rng() % train.size());
        tips.push_back(train.tips_mm[i]);
        pressures.push_back(train.pressures_kpa[i]);
      }
    } else {
      tips = train.tips_mm;
      pressures = train.pressures_kpa;
    }
    TrainingSummary s;
    members[k] = TrainBpNetwork(tips, pressures, o, &s);
    mse[k] = s.final_mse;
  });
  // The flag level: the largest spread the ensemble shows where it has data.
  EnsembleModel probe(members, 0.0, limits);
  double threshold = 0.0;
  for (const Vec3& t : train.tips_mm) threshold = std::max(threshold, probe.Uncertainty(t).maxCoeff());
  auto model = std::make_unique<EnsembleModel>(std::move(members), threshold, limits);
  if (summary != nullptr) {
    summary->members = options.members;
    summary->flag_threshold_kpa = threshold;
    summary->member_mse = mse;
    summary->seconds = SecondsSince(start);
  }
  return model;
}

std::vector<HistorySample> WithHistory(const SampleFile& file, const PressureLimits& limits) {
  std::vector<HistorySample> out;
  out.reserve(file.rows.size());
  for (std::size_t n = 0; n < file.rows.size(); ++n) {
    HistorySample h;
    h.commanded_kpa = file.rows[n].pressures_kpa;
    h.tip_mm = file.rows[n].tip_mm;
    for (int i = 0; i < 3; ++i) {
      h.previous_kpa[i] = limits.safe_kpa();
      for (std::size_t m = n; m-- > 0;) {
        if (file.rows[m].rep != file.rows[n].rep) break;  // a new pass starts vented
        const double c = file.rows[m].pressures_kpa[i];
        if (std::abs(c - h.commanded_kpa[i]) > 1e-9) {
          h.previous_kpa[i] = c;
          break;
        }
      }
    }
    out.push_back(h);
  }
  return out;
}

bool HysteresisOptions::IsValid(std::string* error) const {
  if (delta_candidates_kpa.empty()) {
    *error = "hysteresis: at least one delta candidate needed";
    return false;
  }
  for (double d : delta_candidates_kpa) {
    if (!(d > 0.0) || !std::isfinite(d)) {
      *error = "hysteresis: delta candidates must be finite numbers > 0 kPa";
      return false;
    }
  }
  if (alternations < 1 || alternations > 100) {
    *error = "hysteresis: alternations must be in [1, 100]";
    return false;
  }
  return true;
}

std::unique_ptr<HysteresisModel> TrainHysteresisModel(const std::vector<HistorySample>& rows,
                                                      const HysteresisOptions& options,
                                                      const TrainerOptions& trainer,
                                                      const PressureLimits& limits,
                                                      HysteresisSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (!limits.IsValid(&why)) throw InputError("hysteresis: " + why);
  if (rows.empty()) throw InputError("hysteresis: no training rows");
  std::vector<Vec3> tips, commanded;
  for (const HistorySample& r : rows) {
    if (!r.commanded_kpa.allFinite() || !r.previous_kpa.allFinite() || !r.tip_mm.allFinite()) {
      throw InputError("hysteresis: a training row is not finite");
    }
    tips.push_back(r.tip_mm);
    commanded.push_back(r.commanded_kpa);
  }
  Vec3 h = Vec3::Zero();
  double delta = options.delta_candidates_kpa.front();
  std::vector<Vec3> s = Directions(rows, delta);
  BpNetwork f;
  TrainingSummary ts;
  std::vector<Vec3> residual(rows.size());
  for (int a = 0; a < options.alternations; ++a) {
    std::vector<Vec3> targets(rows.size());
    for (std::size_t n = 0; n < rows.size(); ++n) targets[n] = commanded[n] - h.cwiseProduct(s[n]);
    f = TrainBpNetwork(tips, targets, trainer, &ts);
    for (std::size_t n = 0; n < rows.size(); ++n) residual[n] = commanded[n] - f.Evaluate(tips[n]);
    if (a == 0) {  // choose delta on the first fit's residuals
      double best_ss = std::numeric_limits<double>::infinity();
      for (double d : options.delta_candidates_kpa) {
        const std::vector<Vec3> sd = Directions(rows, d);
        Vec3 hd;
        double ss;
        FitOffset(residual, sd, options.shared_offset, &hd, &ss);
        if (ss < best_ss) {
          best_ss = ss;
          delta = d;
        }
      }
      s = Directions(rows, delta);
    }
    double ss;
    FitOffset(residual, s, options.shared_offset, &h, &ss);
  }
  auto model = std::make_unique<HysteresisModel>(f, h, delta, limits);
  if (summary != nullptr) {
    double ss_model = 0.0, ss_plain = 0.0;
    for (std::size_t n = 0; n < rows.size(); ++n) {
      ss_plain += residual[n].squaredNorm();
      ss_model += (residual[n] - h.cwiseProduct(s[n])).squaredNorm();
    }
    const double count = 3.0 * static_cast<double>(rows.size());
    summary->offset_kpa = h;
    summary->delta_kpa = delta;
    summary->final_mse = ts.final_mse;
    summary->residual_rms_kpa = std::sqrt(ss_model / count);
    summary->plain_rms_kpa = std::sqrt(ss_plain / count);
    summary->rows = static_cast<int>(rows.size());
    summary->seconds = SecondsSince(start);
  }
  return model;
}

std::vector<double> PlayWidthGrid(const PressureLimits& limits) {
  const double scale = limits.span_kpa() / 200.0;
  std::vector<double> widths = {0.0};
  for (double r : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0}) widths.push_back(r * scale);
  return widths;
}

namespace {

// argmin |F theta - y|^2 with theta_k >= 0 for k >= 1 (theta_0, the
// offset, free): Lawson and Hanson's active-set method, each least-squares
// step solved by column-pivoting QR on the passive columns (the play
// features are nearly collinear, so the normal equations would lose digits).
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& f, const Eigen::VectorXd& y) {
  const Eigen::Index n = f.cols();
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  passive[0] = true;
  const auto solve_passive = [&] {
    std::vector<Eigen::Index> cols;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (passive[static_cast<std::size_t>(k)]) cols.push_back(k);
    }
    Eigen::MatrixXd fp(f.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c) fp.col(static_cast<Eigen::Index>(c)) = f.col(cols[c]);
    const Eigen::VectorXd sp = fp.colPivHouseholderQr().solve(y);
    Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
    for (std::size_t c = 0; c < cols.size(); ++c) s[cols[c]] = sp[static_cast<Eigen::Index>(c)];
    return s;
  };
  Eigen::VectorXd theta = solve_passive();
  const double tol = 1e-10 * std::max(1.0, (f.transpose() * y).cwiseAbs().maxCoeff());
  for (Eigen::Index outer = 0; outer < 3 * n; ++outer) {
    const Eigen::VectorXd gradient = f.transpose() * (y - f * theta);
    Eigen::Index best = -1;
    for (Eigen::Index k = 1; k < n; ++k) {
      if (!passive[static_cast<std::size_t>(k)] && gradient[k] > tol &&
          (best < 0 || gradient[k] > gradient[best])) {
        best = k;
      }
    }
    if (best < 0) break;
    passive[static_cast<std::size_t>(best)] = true;
    for (Eigen::Index inner = 0; inner < 3 * n; ++inner) {
      const Eigen::VectorXd s = solve_passive();
      double alpha = 1.0;
      for (Eigen::Index k = 1; k < n; ++k) {
        if (passive[static_cast<std::size_t>(k)] && s[k] <= 0.0) {
          alpha = std::min(alpha, theta[k] / (theta[k] - s[k]));
        }
      }
      if (alpha >= 1.0) {
        theta = s;
        break;
      }
      theta += alpha * (s - theta);
      for (Eigen::Index k = 1; k < n; ++k) {
        if (passive[static_cast<std::size_t>(k)] && theta[k] <= 1e-14) {
          passive[static_cast<std::size_t>(k)] = false;
          theta[k] = 0.0;
        }
      }
    }
  }
  return theta;
}

}  // namespace

PlayOperators FitPlayOperators(const SampleFile& file, const std::vector<bool>& use,
                               const PressureLimits& limits, double* rms_kpa, double* plain_rms_kpa) {
  return FitPlayOperators(file, use, limits, PlayWidthGrid(limits), rms_kpa, plain_rms_kpa);
}

PlayOperators FitPlayOperators(const SampleFile& file, const std::vector<bool>& use,
                               const PressureLimits& limits, const std::vector<double>& widths_kpa,
                               double* rms_kpa, double* plain_rms_kpa) {
  if (use.size() != file.rows.size()) throw InputError("play operators: one use flag per row");
  for (const SampleRow& r : file.rows) {
    if (!r.measured_kpa) {
      throw InputError("play operators: every row needs the measured pressures (m1_kpa, m2_kpa, m3_kpa)");
    }
  }
  PlayOperators play;
  play.widths_kpa = widths_kpa;
  const std::size_t nw = play.widths_kpa.size();
  double ss = 0.0, ss_plain = 0.0;
  std::size_t n_used = 0;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> z(nw, limits.safe_kpa());
    const auto fitted = static_cast<Eigen::Index>(std::count(use.begin(), use.end(), true));
    if (fitted == 0) throw InputError("play operators: no rows to fit");
    Eigen::MatrixXd design(fitted, static_cast<Eigen::Index>(nw + 1));
    Eigen::VectorXd measured(fitted);
    Eigen::Index row = 0;
    Eigen::VectorXd f(static_cast<Eigen::Index>(nw + 1));
    for (std::size_t n = 0; n < file.rows.size(); ++n) {
      const SampleRow& r = file.rows[n];
      if (n > 0 && r.rep != file.rows[n - 1].rep) z.assign(nw, limits.safe_kpa());
      const double x = r.pressures_kpa[i];
      f[0] = 1.0;
      for (std::size_t j = 0; j < nw; ++j) {
        z[j] = std::max(x - play.widths_kpa[j], std::min(x + play.widths_kpa[j], z[j]));
        f[static_cast<Eigen::Index>(j + 1)] = z[j];
      }
      if (!use[n]) continue;
      const double m = (*r.measured_kpa)[i];
      design.row(row) = f.transpose();
      measured[row++] = m;
      ss_plain += (m - x) * (m - x);
    }
    const Eigen::VectorXd theta = NonNegativeLeastSquares(design, measured);
    play.intercept_kpa[i] = theta[0];
    play.weights[static_cast<std::size_t>(i)].assign(theta.data() + 1, theta.data() + theta.size());
    ss += (measured - design * theta).squaredNorm();
    n_used = static_cast<std::size_t>(fitted);
  }
  if (rms_kpa != nullptr) *rms_kpa = std::sqrt(ss / (3.0 * static_cast<double>(n_used)));
  if (plain_rms_kpa != nullptr) *plain_rms_kpa = std::sqrt(ss_plain / (3.0 * static_cast<double>(n_used)));
  if (std::string why; !play.IsValid(&why)) throw InputError("play operators: the fit gave no valid model: " + why);
  return play;
}

std::unique_ptr<HysteresisModel> TrainPlayHysteresisModel(const SampleFile& file, const std::vector<bool>& use,
                                                          const TrainerOptions& trainer,
                                                          const PressureLimits& limits,
                                                          PlayHysteresisSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  if (std::string why; !limits.IsValid(&why)) throw InputError("hysteresis: " + why);
  PlayHysteresisSummary s;
  PlayOperators play = FitPlayOperators(file, use, limits, &s.play_rms_kpa, &s.plain_rms_kpa);
  std::vector<Vec3> tips, realised;
  for (std::size_t n = 0; n < file.rows.size(); ++n) {
    if (!use[n]) continue;
    tips.push_back(file.rows[n].tip_mm);
    realised.push_back(*file.rows[n].measured_kpa);
  }
  TrainingSummary ts;
  BpNetwork f = TrainBpNetwork(tips, realised, trainer, &ts);
  s.widths_kpa = play.widths_kpa;
  s.weights = play.weights;
  s.final_mse = ts.final_mse;
  s.rows = static_cast<int>(tips.size());
  auto model = std::make_unique<HysteresisModel>(std::move(f), std::move(play), limits);
  s.seconds = SecondsSince(start);
  if (summary != nullptr) *summary = s;
  return model;
}

}  // namespace softik
