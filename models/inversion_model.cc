#include "models/inversion_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <vector>

#include "core/error.h"
#include "models/model_file.h"

namespace softik {
namespace {

constexpr int kMaxStarts = 17;

// Start points in the normalised box [0, 1]^3: the centre, the 8 points at
// 1/4 and 3/4, the 8 near-corners at 1/10 and 9/10.
Vec3 StartPoint(int index) {
  if (index == 0) return Vec3(0.5, 0.5, 0.5);
  const int k = (index - 1) % 8;
  const bool inner = index <= 8;
  const double lo = inner ? 0.25 : 0.1, hi = inner ? 0.75 : 0.9;
  return Vec3((k & 1) ? hi : lo, (k & 2) ? hi : lo, (k & 4) ? hi : lo);
}

// What the NLopt objective sees; it also tracks the best point evaluated, so
// that an NLopt failure (e.g. roundoff-limited) still leaves a usable answer.
struct ObjectiveData {
  const ForwardModel* forward = nullptr;
  Vec3 target = Vec3::Zero();
  double min_kpa = 0.0;
  double span_kpa = 1.0;
  int evaluations = 0;
  double best_f = std::numeric_limits<double>::infinity();
  Vec3 best_x = Vec3::Zero();
};

// 0.5 |f(p) - target|^2 (mm^2) over normalised pressures x, p = min + span x;
// gradient span J^T (f - target).
double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto* d = static_cast<ObjectiveData*>(data);
  (void)n;
  const Vec3 xv(x[0], x[1], x[2]);
  const Vec3 p = Vec3::Constant(d->min_kpa) + d->span_kpa * xv;
  Mat3 j;
  const Vec3 r = d->forward->Tip(p, grad != nullptr ? &j : nullptr) - d->target;
  ++d->evaluations;
  double f = 0.5 * r.squaredNorm();
  if (!std::isfinite(f)) f = std::numeric_limits<double>::max();
  if (grad != nullptr) {
    const Vec3 g = d->span_kpa * (j.transpose() * r);
    for (int i = 0; i < 3; ++i) grad[i] = std::isfinite(g[i]) ? g[i] : 0.0;
  }
  if (f < d->best_f) {
    d->best_f = f;
    d->best_x = xv;
  }
  return f;
}

nlopt::algorithm ToNlopt(InversionOptions::Algorithm a) {
  return a == InversionOptions::Algorithm::kLbfgs ? nlopt::LD_LBFGS : nlopt::LD_SLSQP;
}

}  // namespace

bool InversionOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = "inversion options: " + what;
    return false;
  };
  if (!std::isfinite(tolerance_mm) || !(tolerance_mm > 0.0)) {
    return fail("tolerance_mm must be finite and > 0");
  }
  if (!std::isfinite(early_exit_mm) || early_exit_mm < 0.0 || early_exit_mm > tolerance_mm) {
    return fail("early_exit_mm must be in [0, tolerance_mm]");
  }
  if (max_evaluations < 1) return fail("max_evaluations must be >= 1");
  if (!(xtol_rel > 0.0 && xtol_rel < 1.0)) return fail("xtol_rel must be in (0, 1)");
  if (starts < 1 || starts > kMaxStarts) return fail("starts must be in [1, 17]");
  return true;
}

std::string_view ToString(InversionOptions::Algorithm algorithm) {
  return algorithm == InversionOptions::Algorithm::kLbfgs ? "lbfgs" : "slsqp";
}

InversionOptions::Algorithm ParseInversionAlgorithm(std::string_view text, std::string_view what) {
  if (text == "slsqp") return InversionOptions::Algorithm::kSlsqp;
  if (text == "lbfgs") return InversionOptions::Algorithm::kLbfgs;
  throw InputError(std::string(what) + ": expected slsqp or lbfgs, got '" + std::string(text) +
                   "'");
}

void InversionOptions::ToJson(nlohmann::json* j) const {
  (*j)["algorithm"] = std::string(ToString(algorithm));
  (*j)["tolerance_mm"] = tolerance_mm;
  (*j)["max_evaluations"] = max_evaluations;
  (*j)["xtol_rel"] = xtol_rel;
  (*j)["starts"] = starts;
  (*j)["early_exit_mm"] = early_exit_mm;
}

InversionOptions InversionOptions::FromJson(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) throw FileError(path, 0, 0, "model file: 'options' must be an object");
  InversionOptions o;
  if (j.contains("algorithm")) {
    const auto& a = j.at("algorithm");
    if (!a.is_string()) throw FileError(path, 0, 0, "model file: 'algorithm' must be a string");
    try {
      o.algorithm = ParseInversionAlgorithm(a.get<std::string>(), "algorithm");
    } catch (const Error& e) {
      throw FileError(path, 0, 0, std::string("model file: ") + e.what());
    }
  }
  auto integer = [&](const char* key, int* out) {
    if (!j.contains(key)) return;
    const auto& v = j.at(key);
    if (!v.is_number_integer()) {
      throw FileError(path, 0, 0, std::string("model file: '") + key + "' must be an integer");
    }
    const auto value = v.get<long long>();
    if (value < -1000000000LL || value > 1000000000LL) {
      throw FileError(path, 0, 0, std::string("model file: '") + key + "' is out of range");
    }
    *out = static_cast<int>(value);
  };
  if (j.contains("tolerance_mm")) o.tolerance_mm = JsonNumber(j, "tolerance_mm", path);
  if (j.contains("xtol_rel")) o.xtol_rel = JsonNumber(j, "xtol_rel", path);
  if (j.contains("early_exit_mm")) o.early_exit_mm = JsonNumber(j, "early_exit_mm", path);
  integer("max_evaluations", &o.max_evaluations);
  integer("starts", &o.starts);
  std::string why;
  if (!o.IsValid(&why)) throw FileError(path, 0, 0, "model file: " + why);
  return o;
}

InversionModel::InversionModel(std::unique_ptr<ForwardModel> forward,
                               const InversionOptions& options, const PressureLimits& limits)
    : InverseModel(limits), forward_(std::move(forward)), options_(options) {
  if (forward_ == nullptr) throw InputError("inversion model: no forward model");
  std::string why;
  if (!options_.IsValid(&why)) throw InputError(why);
  if (!limits.IsValid(&why)) throw InputError(why);
}

std::string InversionModel::name() const {
  return "inversion of " + std::string(forward_->kind()) + " forward model (" +
         std::string(ToString(options_.algorithm)) + ")";
}

InversionModel::Solution InversionModel::Solve(const Vec3& tip_mm, const Vec3* start_kpa) const {
  Solution sol;
  if (!tip_mm.allFinite()) {
    sol.pressures_kpa = Vec3::Constant(limits().safe_kpa());
    sol.residual_mm = std::numeric_limits<double>::infinity();
    return sol;
  }
  ObjectiveData data;
  data.forward = forward_.get();
  data.target = tip_mm;
  data.min_kpa = limits().min_kpa;
  data.span_kpa = limits().span_kpa();

  nlopt::opt opt(ToNlopt(options_.algorithm), 3);
  opt.set_lower_bounds(std::vector<double>(3, 0.0));
  opt.set_upper_bounds(std::vector<double>(3, 1.0));
  opt.set_min_objective(Objective, &data);
  opt.set_xtol_rel(options_.xtol_rel);
  opt.set_ftol_abs(1e-30);
  opt.set_maxeval(options_.max_evaluations);
  const double early_f = 0.5 * options_.early_exit_mm * options_.early_exit_mm;
  if (early_f > 0.0) opt.set_stopval(early_f);

  std::vector<double> x(3);
  const int n_starts = start_kpa != nullptr ? 1 : options_.starts;
  for (int s = 0; s < n_starts; ++s) {
    Vec3 x0 = StartPoint(s);
    if (start_kpa != nullptr) {
      x0 = ((limits().Clamp(*start_kpa) - Vec3::Constant(data.min_kpa)) / data.span_kpa)
               .cwiseMax(0.0)
               .cwiseMin(1.0);
    }
    for (int i = 0; i < 3; ++i) x[i] = x0[i];
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      // NLopt gave up (roundoff, a forced stop, ...): the best point evaluated
      // so far, tracked by the objective, still stands.
    }
    ++sol.starts;
    if (data.best_f <= early_f) break;
  }
  sol.evaluations = data.evaluations;
  const Vec3 best_x = data.best_x.cwiseMax(0.0).cwiseMin(1.0);
  sol.pressures_kpa = limits().Clamp(Vec3::Constant(data.min_kpa) + data.span_kpa * best_x);
  sol.residual_mm = std::isfinite(data.best_f) ? std::sqrt(2.0 * data.best_f)
                                                : std::numeric_limits<double>::infinity();
  return sol;
}

InverseModel::Raw InversionModel::PredictRaw(const Vec3& tip_mm) const {
  const Solution s = Solve(tip_mm, nullptr);
  return Raw{s.pressures_kpa, s.residual_mm <= options_.tolerance_mm};
}

InverseModel::Raw InversionModel::PredictRawFrom(const Vec3& tip_mm,
                                                 const Vec3& previous_kpa) const {
  Solution s = Solve(tip_mm, &previous_kpa);
  if (!(s.residual_mm <= options_.tolerance_mm)) {
    const Solution cold = Solve(tip_mm, nullptr);
    if (cold.residual_mm < s.residual_mm) s = cold;
  }
  return Raw{s.pressures_kpa, s.residual_mm <= options_.tolerance_mm};
}

void InversionModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json fwd, opts;
  forward_->SaveBody(&fwd);
  options_.ToJson(&opts);
  (*body)["forward_kind"] = std::string(forward_->kind());
  (*body)["forward"] = fwd;
  (*body)["options"] = opts;
}

std::unique_ptr<InversionModel> InversionModel::FromBody(const nlohmann::json& body,
                                                         const PressureLimits& limits,
                                                         const std::string& path) {
  const auto& kind = JsonMember(body, "forward_kind", path);
  if (!kind.is_string()) throw FileError(path, 0, 0, "model file: 'forward_kind' must be a string");
  auto forward = LoadForwardModel(kind.get<std::string>(), JsonMember(body, "forward", path), path);
  const InversionOptions options = InversionOptions::FromJson(JsonMember(body, "options", path), path);
  return std::make_unique<InversionModel>(std::move(forward), options, limits);
}

}  // namespace softik
