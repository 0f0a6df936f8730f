// The forward-model inversion baseline: any ForwardModel (pressures -> tip;
// a BP forward network or the calibrated analytical model) inverted per target
// with NLopt within the pressure limits (bound constraints), minimising
// 0.5 |f(p) - target|^2 with the forward model's analytic Jacobian.
//
//   InversionModel inv(std::make_unique<AnalyticalForwardModel>(params), {}, limits);
//   Prediction p = inv.Predict(target);             // deterministic multi-start
//   std::vector<Prediction> path = inv.PredictPath(targets);  // warm-started
//
// A target is unreachable when the best residual exceeds options.tolerance_mm;
// its pressures are then the best ones found, always within the limits.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "models/inverse_model.h"

namespace softik {

struct InversionOptions {
  enum class Algorithm {
    kSlsqp,  // NLopt LD_SLSQP
    kLbfgs,  // NLopt LD_LBFGS
  };
  Algorithm algorithm = Algorithm::kSlsqp;
  double tolerance_mm = 1.0;      // reachable iff the best |f(p) - target| <= this
  int max_evaluations = 200;      // per start
  double xtol_rel = 1e-10;        // relative tolerance on the (normalised) pressures
  // Cold starts, deterministic: the box centre, then the 8 points at 1/4 and
  // 3/4 of the box per chamber, then the 8 near-corners at 1/10 and 9/10 (at
  // most 17); stops early as soon as a start reaches `early_exit_mm`. The best
  // start wins.
  int starts = 9;
  double early_exit_mm = 1e-6;

  // tolerance_mm > 0, early_exit_mm in [0, tolerance_mm], max_evaluations >= 1,
  // xtol_rel in (0, 1), starts in [1, 17].
  bool IsValid(std::string* error) const;
  // {"algorithm": "slsqp", "tolerance_mm": ..., ...}
  void ToJson(nlohmann::json* j) const;
  // Missing members keep their defaults; wrong types or invalid values throw an
  // input Error naming `path`.
  static InversionOptions FromJson(const nlohmann::json& j, const std::string& path);
};

// "slsqp" / "lbfgs".
std::string_view ToString(InversionOptions::Algorithm algorithm);
// Throws an input Error naming `what` for anything else.
InversionOptions::Algorithm ParseInversionAlgorithm(std::string_view text,
                                                    std::string_view what = "--algorithm");

class InversionModel : public InverseModel {
 public:
  // Throws an input Error if `forward` is null or options are invalid.
  InversionModel(std::unique_ptr<ForwardModel> forward, const InversionOptions& options,
                 const PressureLimits& limits);

  std::string_view kind() const override { return "inversion"; }
  std::string name() const override;  // "inversion of <forward kind>"
  const ForwardModel& forward() const { return *forward_; }
  const InversionOptions& options() const { return options_; }

  // One inversion, from `start_kpa` (clipped to the limits) when non-null,
  // else multi-start. Pressures within the limits; residual in mm.
  struct Solution {
    Vec3 pressures_kpa = Vec3::Zero();
    double residual_mm = 0.0;
    int evaluations = 0;  // forward-model evaluations, over all starts
    int starts = 0;       // starts tried
  };
  Solution Solve(const Vec3& tip_mm, const Vec3* start_kpa = nullptr) const;

  // Body: {"forward_kind": "...", "forward": {...}, "options": {...}}.
  void SaveBody(nlohmann::json* body) const override;
  // Reads what SaveBody wrote, loading the forward model by its kind
  // (models/model_file.h LoadForwardModel); throws an input Error naming `path`.
  static std::unique_ptr<InversionModel> FromBody(const nlohmann::json& body,
                                                  const PressureLimits& limits,
                                                  const std::string& path);

 protected:
  Raw PredictRaw(const Vec3& tip_mm) const override;
  // Warm start from `previous_kpa`; falls back to multi-start when that ends
  // beyond the tolerance.
  Raw PredictRawFrom(const Vec3& tip_mm, const Vec3& previous_kpa) const override;

 private:
  std::unique_ptr<ForwardModel> forward_;
  InversionOptions options_;
};

}  // namespace softik
