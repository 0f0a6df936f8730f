#include "studies/sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "core/csv.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/seed.h"

namespace softik {
namespace {

bool ValidTrainers(const std::vector<std::string>& trainers, std::string* error) {
  if (trainers.empty()) {
    *error = "--trainers: at least one trainer (lm, gd)";
    return false;
  }
  for (const auto& t : trainers) {
    if (t != "lm" && t != "gd") {
      *error = "--trainers: unknown trainer '" + t + "' (lm, gd)";
      return false;
    }
  }
  return true;
}

// Mean squared error of z-scored pressures, with the z-scores of `scale_rows`.
double StandardisedMse(const std::vector<Vec3>& predicted, const std::vector<Vec3>& truth,
                       const std::vector<Vec3>& scale_rows) {
  Vec3 mean = Vec3::Zero();
  for (const auto& r : scale_rows) mean += r;
  mean /= static_cast<double>(scale_rows.size());
  Vec3 var = Vec3::Zero();
  for (const auto& r : scale_rows) var += (r - mean).cwiseAbs2();
  var /= static_cast<double>(scale_rows.size());
  Vec3 sd;
  for (int c = 0; c < 3; ++c) sd[c] = var[c] > 0.0 && std::isfinite(var[c]) ? std::sqrt(var[c]) : 1.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum += (predicted[i] - truth[i]).cwiseQuotient(sd).squaredNorm();
  }
  return sum / (3.0 * static_cast<double>(truth.size()));
}

// A free-text CSV field: no separators or line breaks.
std::string CsvText(std::string text) {
  for (char& c : text) {
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  }
  return text;
}

}  // namespace

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t index) {
  return SplitMix64(SplitMix64(seed) ^ (index * 0xd1b54a32d192ed03ULL + 1));
}

SweepData MakeSweepData(const Pairs& pairs, SplitKind split, double validation_fraction,
                        std::uint64_t seed, const PressureLimits& limits) {
  if (!(validation_fraction > 0.0 && validation_fraction <= 0.5)) {
    throw InputError("--validation must be in (0, 0.5]");
  }
  const Split s = MakeSplit(pairs, split);
  std::vector<std::size_t> train = s.train;
  // Fisher-Yates with splitmix64: the same on every platform.
  for (std::size_t i = train.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(DeriveSeed(seed, 1000003 + i) % i);
    std::swap(train[i - 1], train[j]);
  }
  std::size_t n_val = static_cast<std::size_t>(std::lround(validation_fraction * train.size()));
  n_val = std::max<std::size_t>(n_val, 1);
  if (train.size() < n_val + 4) {
    throw InputError("too few training rows (" + std::to_string(train.size()) +
                     ") to hold out validation rows and still fit a network");
  }
  std::vector<std::size_t> val(train.begin(), train.begin() + static_cast<long>(n_val));
  std::vector<std::size_t> fit(train.begin() + static_cast<long>(n_val), train.end());
  std::sort(val.begin(), val.end());
  std::sort(fit.begin(), fit.end());
  SweepData d;
  d.fit = Subset(pairs, fit);
  d.validation = Subset(pairs, val);
  d.test = Subset(pairs, s.test);
  d.limits = limits;
  return d;
}

bool HiddenSweepOptions::IsValid(std::string* error) const {
  if (from < 1 || to < from || to > 200) {
    *error = "--from/--to: need 1 <= from <= to <= 200";
    return false;
  }
  if (repeats < 1 || repeats > 10000) {
    *error = "--repeats must be in [1, 10000]";
    return false;
  }
  if (!(lr > 0.0) || !std::isfinite(lr)) {
    *error = "--lr must be a positive number";
    return false;
  }
  return ValidTrainers(trainers, error);
}

bool LrSweepOptions::IsValid(std::string* error) const {
  if (lrs.empty()) {
    *error = "--lrs: at least one learning rate";
    return false;
  }
  for (double lr : lrs) {
    if (!(lr > 0.0) || !std::isfinite(lr)) {
      *error = "--lrs: every learning rate must be a positive number";
      return false;
    }
  }
  if (hidden < 1 || hidden > 200) {
    *error = "--hidden must be in [1, 200]";
    return false;
  }
  if (repeats < 1 || repeats > 10000) {
    *error = "--repeats must be in [1, 10000]";
    return false;
  }
  return ValidTrainers(trainers, error);
}

std::vector<SweepRunSpec> HiddenSweepSpecs(const HiddenSweepOptions& options, std::uint64_t seed) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  std::vector<SweepRunSpec> specs;
  for (int h = options.from; h <= options.to; ++h) {
    for (const auto& trainer : options.trainers) {
      for (int r = 0; r < options.repeats; ++r) {
        SweepRunSpec s;
        s.index = specs.size();
        s.hidden = h;
        s.trainer = trainer;
        s.lr = trainer == "gd" ? options.lr : 0.0;
        s.repeat = r;
        s.seed = DeriveSeed(seed, s.index);
        specs.push_back(s);
      }
    }
  }
  return specs;
}

std::vector<SweepRunSpec> LrSweepSpecs(const LrSweepOptions& options, std::uint64_t seed) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  std::vector<SweepRunSpec> specs;
  for (const auto& trainer : options.trainers) {
    const std::vector<double> lrs = trainer == "gd" ? options.lrs : std::vector<double>{0.0};
    for (double lr : lrs) {
      for (int r = 0; r < options.repeats; ++r) {
        SweepRunSpec s;
        s.index = specs.size();
        s.hidden = options.hidden;
        s.trainer = trainer;
        s.lr = lr;
        s.repeat = r;
        s.seed = DeriveSeed(seed, s.index);
        specs.push_back(s);
      }
    }
  }
  return specs;
}

std::vector<SweepRunResult> RunSweep(const std::vector<SweepRunSpec>& specs, const SweepData& data,
                                     const TrainCallback& train, int threads,
                                     const std::string& label) {
  std::vector<SweepRunResult> results(specs.size());
  Progress bar(label, specs.size());
  // Larger networks first (a training's cost grows with the hidden size), so
  // that the last trainings to start are short and no thread idles long at
  // the end. Results are stored by index: the order never changes them.
  std::vector<std::size_t> order(specs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return specs[a].hidden > specs[b].hidden; });
  ParallelFor(specs.size(), threads, [&](std::size_t k) {
    const std::size_t i = order[k];
    SweepRunResult& r = results[i];
    r.spec = specs[i];
    r.trained = train(specs[i], data.fit);
    if (!r.trained.model) throw RuntimeError("sweep: training " + std::to_string(i) + " gave no model");
    auto score = [&](const Pairs& rows, PressureMetrics* metrics, double* loss) {
      std::vector<Vec3> predicted;
      predicted.reserve(rows.size());
      for (const auto& p : r.trained.model->PredictBatch(rows.tips_mm)) predicted.push_back(p.pressures_kpa);
      *metrics = ComputePressureMetrics(predicted, rows.pressures_kpa, data.limits);
      *loss = StandardisedMse(predicted, rows.pressures_kpa, data.fit.pressures_kpa);
    };
    score(data.validation, &r.validation, &r.validation_loss);
    score(data.test, &r.test, &r.test_loss);
    bar.Tick();
  });
  return results;
}

Summary5 Summarise(std::vector<double> v) {
  Summary5 s;
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  s.n = static_cast<int>(v.size());
  if (v.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.min = s.q1 = s.median = s.q3 = s.max = s.mean = nan;
    return s;
  }
  std::sort(v.begin(), v.end());
  // Linear interpolation between order statistics (type 7, as R and NumPy).
  auto quantile = [&](double q) {
    const double h = q * static_cast<double>(v.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(h));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  s.min = v.front();
  s.max = v.back();
  s.q1 = quantile(0.25);
  s.median = quantile(0.5);
  s.q3 = quantile(0.75);
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  return s;
}

HiddenChoice ChooseHidden(const std::vector<SweepRunResult>& results) {
  if (results.empty()) throw RuntimeError("sweep: no runs to choose from");
  std::map<std::pair<std::string, int>, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < results.size(); ++i) {
    groups[{results[i].spec.trainer, results[i].spec.hidden}].push_back(i);
  }
  HiddenChoice best;
  bool have = false;
  for (const auto& [key, runs] : groups) {
    std::vector<double> r2;
    for (std::size_t i : runs) r2.push_back(results[i].validation.r2);
    const Summary5 s = Summarise(r2);
    if (s.n == 0) continue;
    const bool better = !have || s.median > best.median_validation_r2 ||
                        (s.median == best.median_validation_r2 &&
                         (s.mean > best.mean_validation_r2 ||
                          (s.mean == best.mean_validation_r2 &&
                           (key.second < best.hidden ||
                            (key.second == best.hidden && key.first < best.trainer)))));
    if (!better) continue;
    have = true;
    best.trainer = key.first;
    best.hidden = key.second;
    best.median_validation_r2 = s.median;
    best.mean_validation_r2 = s.mean;
    best.run = runs.front();
    for (std::size_t i : runs) {
      const double v = results[i].validation.r2;
      if (std::isfinite(v) && (!std::isfinite(results[best.run].validation.r2) ||
                               v > results[best.run].validation.r2)) {
        best.run = i;
      }
    }
  }
  if (!have) throw RuntimeError("sweep: every training gave a non-finite validation R^2");
  return best;
}

LrChoice ChooseLr(const std::vector<SweepRunResult>& results, const std::string& trainer) {
  std::map<double, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (results[i].spec.trainer == trainer) groups[results[i].spec.lr].push_back(i);
  }
  if (groups.empty()) throw RuntimeError("sweep: no " + trainer + " runs to choose a learning rate from");
  LrChoice best;
  best.trainer = trainer;
  best.mean_validation_loss = std::numeric_limits<double>::infinity();
  bool have = false;
  for (const auto& [lr, runs] : groups) {
    double sum = 0.0;
    for (std::size_t i : runs) sum += results[i].validation_loss;
    const double mean = sum / static_cast<double>(runs.size());
    if (!std::isfinite(mean)) continue;
    if (have && !(mean < best.mean_validation_loss)) continue;
    have = true;
    best.lr = lr;
    best.mean_validation_loss = mean;
    best.run = runs.front();
    for (std::size_t i : runs) {
      if (results[i].validation_loss < results[best.run].validation_loss) best.run = i;
    }
  }
  if (!have) throw RuntimeError("sweep: every " + trainer + " training diverged");
  return best;
}

nlohmann::ordered_json SweepJson(const std::string& kind, const std::vector<SweepRunResult>& results,
                                 const nlohmann::ordered_json& best, bool with_seconds) {
  nlohmann::ordered_json j;
  j["sweep"] = kind;
  j["runs"] = nlohmann::ordered_json::array();
  for (const auto& r : results) {
    nlohmann::ordered_json run;
    run["index"] = r.spec.index;
    run["hidden"] = r.spec.hidden;
    run["lr"] = r.spec.lr;
    run["trainer"] = r.spec.trainer;
    run["repeat"] = r.spec.repeat;
    run["seed"] = r.spec.seed;
    run["r2"] = JsonDouble(r.test.r2);
    run["test_loss"] = JsonDouble(r.test_loss);
    run["iterations"] = r.trained.iterations;
    run["train_loss"] = JsonDouble(r.trained.train_loss);
    run["validation_r2"] = JsonDouble(r.validation.r2);
    run["validation_loss"] = JsonDouble(r.validation_loss);
    run["mape_pct"] = JsonDouble(r.test.mape_pct);
    run["max_ape_pct"] = JsonDouble(r.test.max_ape_pct);
    run["termination"] = r.trained.termination;
    if (with_seconds) run["seconds"] = JsonDouble(r.trained.seconds);
    j["runs"].push_back(run);
  }
  j["best"] = best;
  return j;
}

std::string SweepRunsCsv(const std::vector<SweepRunResult>& results) {
  CsvWriter w({"index", "hidden", "trainer", "lr", "repeat", "seed", "iterations", "train_loss",
               "validation_r2", "validation_loss", "r2", "test_loss", "mape_pct", "max_ape_pct",
               "termination"});
  for (const auto& r : results) {
    w.Add(static_cast<long>(r.spec.index)).Add(r.spec.hidden).Add(r.spec.trainer).Add(r.spec.lr);
    w.Add(r.spec.repeat).Add(std::to_string(r.spec.seed)).Add(r.trained.iterations);
    w.Add(r.trained.train_loss).Add(r.validation.r2).Add(r.validation_loss).Add(r.test.r2);
    w.Add(r.test_loss).Add(r.test.mape_pct).Add(r.test.max_ape_pct).Add(CsvText(r.trained.termination));
    w.EndRow();
  }
  return w.str();
}

std::string SweepLossesCsv(const std::vector<SweepRunResult>& results) {
  CsvWriter w({"run", "trainer", "lr", "iteration", "loss"});
  for (const auto& r : results) {
    for (std::size_t k = 0; k < r.trained.loss_history.size(); ++k) {
      w.Add(static_cast<long>(r.spec.index)).Add(r.spec.trainer).Add(r.spec.lr);
      w.Add(static_cast<long>(10 * k)).Add(r.trained.loss_history[k]);
      w.EndRow();
    }
  }
  return w.str();
}

}  // namespace softik
