// HysteresisModel (kind "bp-hysteresis"): a hysteresis-aware inverse. Its
// input is the tip target and where the actuator comes from (the previous
// commanded pressures): a BP network gives the pressures the chambers must
// realise, f(tip), and a learned direction-dependent offset adds what the
// valves' play takes away on the way there (rate-independent hysteresis:
// the realised pressure lags the command by about h in the direction of
// motion):
//   p_i = f_i(tip) + h_i tanh((f_i(tip) - p_prev_i) / delta)      (kPa)
// Train it with solvers/train_beyond.h on samples in collection order.
//
//   auto m = TrainHysteresisModel(ordered_samples, options, limits, &summary);
//   std::vector<Prediction> path = m->PredictPath(targets);   // uses history
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "models/bp_network.h"
#include "models/inverse_model.h"

namespace softik {

class HysteresisModel final : public InverseModel {
 public:
  // `network`: tip (mm) -> realised pressures (kPa); `offset_kpa` h per
  // chamber (finite); `delta_kpa` > 0, the step over which the offset
  // switches direction. Throws an input Error otherwise.
  HysteresisModel(BpNetwork network, const Vec3& offset_kpa, double delta_kpa,
                  const PressureLimits& limits);

  std::string_view kind() const override { return "bp-hysteresis"; }
  std::string name() const override;  // "BP 3-13-3 + hysteresis"
  const BpNetwork& network() const { return network_; }
  const Vec3& offset_kpa() const { return offset_kpa_; }
  double delta_kpa() const { return delta_kpa_; }

  // Pressures for `tip_mm` coming from the commanded `previous_kpa` (raw,
  // before the limits policy). Allocation-free.
  Vec3 Evaluate(const Vec3& tip_mm, const Vec3& previous_kpa) const;
  // The history the model assumes when it has none: vented chambers
  // (limits().safe_kpa()), as a drive starts.
  Vec3 NoHistoryKpa() const;

  // Body: {"network": {...}, "offset_kpa": [3], "delta_kpa", "no_history": "vented"}.
  void SaveBody(nlohmann::json* body) const override;
  static std::unique_ptr<HysteresisModel> FromBody(const nlohmann::json& body,
                                                   const PressureLimits& limits,
                                                   const std::string& path);

 protected:
  // No history: coming from vented chambers.
  Raw PredictRaw(const Vec3& tip_mm) const override;
  // Coming from the previous target's commanded pressures.
  Raw PredictRawFrom(const Vec3& tip_mm, const Vec3& previous_kpa) const override;

 private:
  BpNetwork network_;
  Vec3 offset_kpa_;
  double delta_kpa_;
};

}  // namespace softik
