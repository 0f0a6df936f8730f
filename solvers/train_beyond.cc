#include "solvers/train_beyond.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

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

}  // namespace softik
