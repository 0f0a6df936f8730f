// The one model interface: tip target (mm) -> chamber pressures (kPa).
// Every model kind (bp, analytical, inversion, ...) derives from InverseModel
// and implements PredictRaw; the public Predict* methods pass every answer
// through the limits policy (core/types.h ApplyLimits), so no model can hand
// out a pressure outside its limits.
//
//   std::unique_ptr<InverseModel> m = LoadModel("bp.json").model;
//   Prediction p = m->Predict(Vec3(0, -20, 200));
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/types.h"

namespace softik {

class InverseModel {
 public:
  explicit InverseModel(const PressureLimits& limits) : limits_(limits) {}
  virtual ~InverseModel() = default;
  InverseModel(const InverseModel&) = delete;
  InverseModel& operator=(const InverseModel&) = delete;

  // The model file's "kind": "bp", "analytical", "inversion", ...
  virtual std::string_view kind() const = 0;
  // A short human-readable name, e.g. "BP 3-13-3".
  virtual std::string name() const = 0;
  const PressureLimits& limits() const { return limits_; }

  // Pressures for one tip target (mm), within limits().
  Prediction Predict(const Vec3& tip_mm) const;
  // Independent targets, each solved on its own (cold start).
  std::vector<Prediction> PredictBatch(const std::vector<Vec3>& tips_mm) const;
  // Targets along a path: models that iterate start from the previous
  // target's answer (warm start).
  std::vector<Prediction> PredictPath(const std::vector<Vec3>& tips_mm) const;

  // d pressures / d tip (kPa/mm) of the model's own answer at `tip_mm`
  // (before the limits policy), where the kind has it in closed form;
  // nullopt otherwise, and callers difference Predict (studies/closed_loop.h).
  virtual std::optional<Mat3> Jacobian(const Vec3& tip_mm) const;

  // Writes the kind-specific body of the model file (everything needed to
  // predict except the limits, which the envelope carries).
  virtual void SaveBody(nlohmann::json* body) const = 0;

 protected:
  struct Raw {
    Vec3 pressures_kpa = Vec3::Zero();
    bool reachable = true;  // false: no pressures within the limits reach the target
  };
  // The model's own answer, before the limits policy.
  virtual Raw PredictRaw(const Vec3& tip_mm) const = 0;
  // Answer warm-started from the previous target's raw pressures; the default
  // ignores `previous_kpa`.
  virtual Raw PredictRawFrom(const Vec3& tip_mm, const Vec3& previous_kpa) const;

  // What PredictPath keeps between targets: Next answers a target, then
  // Commanded receives the pressures that answer became (within the limits),
  // which are what the actuator is driven with.
  class PathState {
   public:
    virtual ~PathState() = default;
    virtual Raw Next(const Vec3& tip_mm) = 0;
    virtual void Commanded(const Vec3& pressures_kpa) = 0;
  };
  // The default: PredictRaw for the first target, then PredictRawFrom the
  // previous commanded pressures. A model whose answer depends on more of the
  // history (hysteresis) returns its own.
  virtual std::unique_ptr<PathState> StartPath() const;

 private:
  class WarmStartPath;
  PressureLimits limits_;
};

// Pressures -> tip (mm), with its Jacobian d tip / d pressure (mm/kPa); the
// inversion model inverts any ForwardModel.
class ForwardModel {
 public:
  ForwardModel() = default;
  virtual ~ForwardModel() = default;
  ForwardModel(const ForwardModel&) = delete;
  ForwardModel& operator=(const ForwardModel&) = delete;

  // "bp", "analytical", ...
  virtual std::string_view kind() const = 0;
  // Tip for pressures `p_kpa`; fills `jacobian_mm_per_kpa` when non-null.
  virtual Vec3 Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa = nullptr) const = 0;
  virtual void SaveBody(nlohmann::json* body) const = 0;
};

}  // namespace softik
