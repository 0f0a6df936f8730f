#include "solvers/global_init.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>

#include "core/error.h"
#include "core/metrics.h"

namespace softik {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool ParseAlgorithm(const std::string& name, nlopt::algorithm* a) {
  if (name == "esch") {
    *a = nlopt::GN_ESCH;
  } else if (name == "crs2") {
    *a = nlopt::GN_CRS2_LM;
  } else if (name == "isres") {
    *a = nlopt::GN_ISRES;
  } else {
    return false;
  }
  return true;
}

struct Objective {
  const StandardisedData* data = nullptr;
  int hidden = 0;
  int evaluations = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x;
};

double Evaluate(unsigned n, const double* x, double* grad, void* context) {
  auto* o = static_cast<Objective*>(context);
  if (grad != nullptr) std::fill(grad, grad + n, 0.0);  // derivative-free algorithms only
  const std::vector<double> p(x, x + n);
  double mse = StandardisedMse(o->hidden, p, *o->data);
  if (!std::isfinite(mse)) mse = 1e30;
  ++o->evaluations;
  if (mse < o->best) {
    o->best = mse;
    o->best_x = p;
  }
  return mse;
}

// Standardises rows as TrainBpNetwork does.
StandardisedData Standardise(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                             Standardisation* in, Standardisation* out) {
  if (inputs.empty() || inputs.size() != outputs.size()) {
    throw InputError("global init: needs one output per input and at least one row");
  }
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    if (!inputs[n].allFinite() || !outputs[n].allFinite()) {
      throw InputError("global init: row " + std::to_string(n + 1) + " is not finite");
    }
  }
  *in = Standardisation::Of(inputs);
  *out = Standardisation::Of(outputs);
  StandardisedData d;
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    d.inputs.push_back(in->Apply(inputs[n]));
    d.targets.push_back(out->Apply(outputs[n]));
  }
  return d;
}

double ValidationR2(const BpNetwork& net, const Pairs& validation, const PressureLimits& limits) {
  std::vector<Vec3> predicted;
  predicted.reserve(validation.size());
  for (const Vec3& t : validation.tips_mm) {
    predicted.push_back(ApplyLimits(limits, net.Evaluate(t), true).pressures_kpa);
  }
  return ComputePressureMetrics(predicted, validation.pressures_kpa, limits).r2;
}

// Cumulative cost (seconds or operations) when the best-so-far R^2 reaches `target`.
double CostToTarget(const std::vector<InitComparisonEntry>& entries, double target, bool operations) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& e : entries) {
    best = std::max(best, e.validation_r2);
    if (best >= target) return operations ? e.cumulative_operations : e.cumulative_seconds;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

bool NoLater(double a, double b) {
  return std::isfinite(a) && (!std::isfinite(b) || a <= b);
}

}  // namespace

double LossEvaluationOperations(int hidden, int rows) {
  return static_cast<double>(rows) * (32.0 * hidden + 3.0);
}

double LmIterationOperations(int hidden, int rows) {
  const double p = BpNumParameters(hidden);
  return static_cast<double>(rows) * 74.0 * hidden + LossEvaluationOperations(hidden, rows) +
         6.0 * static_cast<double>(rows) * p * p;
}

bool GlobalInitOptions::IsValid(std::string* error) const {
  nlopt::algorithm a;
  if (!ParseAlgorithm(algorithm, &a)) {
    *error = "global init: algorithm must be esch, crs2 or isres (got '" + algorithm + "')";
    return false;
  }
  if (max_evaluations < 10) {
    *error = "global init: max evaluations must be >= 10";
    return false;
  }
  if (!(max_seconds >= 0.0) || !std::isfinite(max_seconds)) {
    *error = "global init: max seconds must be a finite number >= 0";
    return false;
  }
  if (!(bound > 0.0) || !std::isfinite(bound)) {
    *error = "global init: bound must be a finite number > 0";
    return false;
  }
  return true;
}

std::vector<double> GlobalInitMinimise(const StandardisedData& data,
                                       const GlobalInitOptions& options,
                                       const TrainerOptions& lm, GlobalInitSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  const auto trainer = MakeTrainer(lm);  // validates lm
  if (data.size() == 0 || data.inputs.size() != data.targets.size()) {
    throw InputError("global init: no training rows, or inputs and targets differ in number");
  }
  nlopt::algorithm algorithm = nlopt::GN_ESCH;
  ParseAlgorithm(options.algorithm, &algorithm);
  const unsigned n = static_cast<unsigned>(BpNumParameters(lm.hidden));
  Objective objective;
  objective.data = &data;
  objective.hidden = lm.hidden;
  // The seeded Nguyen-Widrow start is the search's first point, so the search
  // can only improve on what LM would start from.
  std::vector<double> x = InitialParameters(lm, 0);
  for (double& v : x) v = std::clamp(v, -options.bound, options.bound);
  Evaluate(n, x.data(), nullptr, &objective);  // the search never ends worse than its start
  {
    nlopt::srand(lm.seed);
    nlopt::opt opt(algorithm, n);
    opt.set_lower_bounds(std::vector<double>(n, -options.bound));
    opt.set_upper_bounds(std::vector<double>(n, options.bound));
    opt.set_min_objective(Evaluate, &objective);
    opt.set_maxeval(options.max_evaluations);
    if (options.max_seconds > 0.0) opt.set_maxtime(options.max_seconds);
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      // Roundoff or a forced stop: keep the best point seen (below).
    }
  }
  if (!objective.best_x.empty()) x = objective.best_x;
  const double global_seconds = SecondsSince(start);
  TrainingRun refine = trainer->Minimise(data, &x);
  if (summary != nullptr) {
    summary->evaluations = objective.evaluations;
    summary->global_mse = objective.best;
    summary->global_seconds = global_seconds;
    summary->refine = refine;
    summary->seconds = SecondsSince(start);
  }
  return x;
}

BpNetwork TrainBpGlobal(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                        const GlobalInitOptions& options, const TrainerOptions& lm,
                        GlobalInitSummary* summary) {
  Standardisation in, out;
  const StandardisedData data = Standardise(inputs, outputs, &in, &out);
  BpNetwork net(lm.hidden, in, out);
  net.set_parameters(GlobalInitMinimise(data, options, lm, summary));
  return net;
}

bool InitComparisonOptions::IsValid(std::string* error) const {
  if (from < 1 || to < from || to > 200) {
    *error = "init comparison: need 1 <= from <= to <= 200";
    return false;
  }
  if (lm_restarts < 2 || lm_restarts > 1000) {
    *error = "init comparison: lm restarts must be in [2, 1000]";
    return false;
  }
  if (!(r2_tolerance >= 0.0) || !std::isfinite(r2_tolerance)) {
    *error = "init comparison: R^2 tolerance must be a finite number >= 0";
    return false;
  }
  if (!global.IsValid(error)) return false;
  TrainerOptions o = lm;
  o.hidden = from;
  return o.IsValid(error);
}

InitComparison CompareInitialisation(const Pairs& fit, const Pairs& validation,
                                     const InitComparisonOptions& options,
                                     const PressureLimits& limits) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (!limits.IsValid(&why)) throw InputError("init comparison: " + why);
  if (validation.size() == 0) throw InputError("init comparison: no validation rows");
  Standardisation in, out;
  const StandardisedData data = Standardise(fit.tips_mm, fit.pressures_kpa, &in, &out);
  InitComparison c;
  const int rows = static_cast<int>(data.size());
  double ms_total = 0.0, gl_total = 0.0, ms_ops_total = 0.0, gl_ops_total = 0.0;
  for (int m = options.from; m <= options.to; ++m) {
    TrainerOptions o = options.lm;
    o.hidden = m;
    o.restarts = 1;
    o.num_threads = 1;
    o.seed = options.lm.seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(m));
    const auto trainer = MakeTrainer(o);
    const double lm_iter_ops = LmIterationOperations(m, rows);
    const double eval_ops = LossEvaluationOperations(m, rows);
    // Multi-start LM: lm_restarts seeded starts, the lowest training MSE wins.
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> best_params;
    double best_mse = std::numeric_limits<double>::infinity();
    double first_seconds = 0.0;
    int iterations = 0, extra_iterations = 0;
    for (int r = 0; r < options.lm_restarts; ++r) {
      std::vector<double> p = InitialParameters(o, r);
      const TrainingRun run = trainer->Minimise(data, &p);
      if (r == 0) first_seconds = SecondsSince(t0);
      iterations += run.iterations;
      if (r > 0) extra_iterations += run.iterations;
      const double mse = std::isfinite(run.final_mse) ? run.final_mse
                                                      : std::numeric_limits<double>::infinity();
      if (best_params.empty() || mse < best_mse) {
        best_mse = mse;
        best_params = p;
      }
    }
    const double ms_seconds = SecondsSince(t0);
    BpNetwork net(m, in, out);
    net.set_parameters(best_params);
    ms_total += ms_seconds;
    const double ms_ops = iterations * lm_iter_ops;
    ms_ops_total += ms_ops;
    InitComparisonEntry me;
    me.hidden = m;
    me.validation_r2 = ValidationR2(net, validation, limits);
    me.train_mse = best_mse;
    me.seconds = ms_seconds;
    me.cumulative_seconds = ms_total;
    me.operations = ms_ops;
    me.cumulative_operations = ms_ops_total;
    me.lm_iterations = iterations;
    c.multistart.push_back(me);

    // Global search with what the extra starts cost, then one LM run.
    GlobalInitOptions g = options.global;
    if (options.budget == InitBudget::kEqualTime) {
      g.max_seconds = std::max(1e-3, ms_seconds - first_seconds);
    } else {
      g.max_seconds = 0.0;
      const double evals = std::floor(extra_iterations * lm_iter_ops / eval_ops);
      g.max_evaluations = static_cast<int>(
          std::clamp(evals, 10.0, static_cast<double>(options.global.max_evaluations)));
    }
    const auto t1 = std::chrono::steady_clock::now();
    GlobalInitSummary gs;
    const std::vector<double> gp = GlobalInitMinimise(data, g, o, &gs);
    const double gl_seconds = SecondsSince(t1);
    BpNetwork gnet(m, in, out);
    gnet.set_parameters(gp);
    gl_total += gl_seconds;
    const double gl_ops = gs.evaluations * eval_ops + gs.refine.iterations * lm_iter_ops;
    gl_ops_total += gl_ops;
    InitComparisonEntry ge;
    ge.hidden = m;
    ge.validation_r2 = ValidationR2(gnet, validation, limits);
    ge.train_mse = gs.refine.final_mse;
    ge.seconds = gl_seconds;
    ge.cumulative_seconds = gl_total;
    ge.operations = gl_ops;
    ge.cumulative_operations = gl_ops_total;
    ge.lm_iterations = gs.refine.iterations;
    ge.evaluations = gs.evaluations;
    c.global.push_back(ge);
  }
  c.multistart_best_r2 = -std::numeric_limits<double>::infinity();
  c.global_best_r2 = -std::numeric_limits<double>::infinity();
  for (const auto& e : c.multistart) c.multistart_best_r2 = std::max(c.multistart_best_r2, e.validation_r2);
  for (const auto& e : c.global) c.global_best_r2 = std::max(c.global_best_r2, e.validation_r2);
  c.best_r2 = std::max(c.multistart_best_r2, c.global_best_r2);
  c.target_r2 = c.best_r2 - options.r2_tolerance;
  c.multistart_seconds_to_target = CostToTarget(c.multistart, c.target_r2, false);
  c.global_seconds_to_target = CostToTarget(c.global, c.target_r2, false);
  c.multistart_operations_to_target = CostToTarget(c.multistart, c.target_r2, true);
  c.global_operations_to_target = CostToTarget(c.global, c.target_r2, true);
  c.global_no_later = NoLater(c.global_seconds_to_target, c.multistart_seconds_to_target);
  c.global_no_later_operations =
      NoLater(c.global_operations_to_target, c.multistart_operations_to_target);
  return c;
}

}  // namespace softik
