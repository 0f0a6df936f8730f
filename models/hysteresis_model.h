// HysteresisModel (kind "bp-hysteresis"): a hysteresis-aware inverse, in
// one of two forms.
//
// Play form (trained when the samples carry the sensors' pressures, m1_kpa
// ...): a BP network gives the pressures the chambers must realise for the
// tip, f(tip), and a Prandtl-Ishlinskii model of each chamber's valve (a
// weighted sum of play operators of the command history, PlayOperators,
// fitted to commanded -> measured pressures) is inverted for the command
// that realises them, from the operators' state. Along a path
// (PredictPath) the model tracks that state from its own commands, starting
// vented, as a drive does; a single query assumes the vented state.
//
// Offset form (samples without measured pressures): the network's pressures
// plus a learned direction-dependent offset, from the previous command only:
//   p_i = f_i(tip) + h_i tanh((f_i(tip) - p_prev_i) / delta)      (kPa)
// Train either with solvers/train_beyond.h on samples in collection order.
//
//   auto m = TrainHysteresisModel(ordered_samples, options, limits, &summary);
//   std::vector<Prediction> path = m->PredictPath(targets);   // uses history
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "models/bp_network.h"
#include "models/inverse_model.h"

namespace softik {

// Prandtl-Ishlinskii play operators per chamber: the pressure a chamber
// realises for a command history,
//   y_i = c_i + sum_j w_ij z_ij,   z_ij <- max(x_i - r_j, min(x_i + r_j, z_ij))
// for each command x; r_j half-widths (kPa, shared by the chambers), w_ij >= 0
// weights, c_i an offset (kPa).
struct PlayOperators {
  std::vector<double> widths_kpa;
  std::array<std::vector<double>, 3> weights;
  Vec3 intercept_kpa = Vec3::Zero();

  using State = std::array<std::vector<double>, 3>;  // z_ij
  // Widths finite and >= 0 (at most 32), weights finite, >= 0, one per width.
  bool IsValid(std::string* error) const;
  // Every operator at `kpa` (e.g. vented).
  State Rest(double kpa) const;
  // Moves the operators to `command_kpa`; returns the realised pressures.
  Vec3 Apply(const Vec3& command_kpa, State* state) const;
  // The command that realises `target_kpa` from `state` (each chamber's
  // output is non-decreasing in its command), searched in [lo_kpa, hi_kpa];
  // the nearer end when the target is beyond what that range realises.
  Vec3 Invert(const Vec3& target_kpa, const State& state, double lo_kpa, double hi_kpa) const;
};

class HysteresisModel final : public InverseModel {
 public:
  // The play form: `network` tip (mm) -> realised pressures (kPa), `play`
  // valid. Throws an input Error otherwise.
  HysteresisModel(BpNetwork network, PlayOperators play, const PressureLimits& limits);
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
  // The play form's operators; null in the offset form.
  const PlayOperators* play() const { return play_ ? &*play_ : nullptr; }

  // Pressures for `tip_mm` coming from the commanded `previous_kpa` (raw,
  // before the limits policy). Allocation-free.
  Vec3 Evaluate(const Vec3& tip_mm, const Vec3& previous_kpa) const;
  // The history the model assumes when it has none: vented chambers
  // (limits().safe_kpa()), as a drive starts.
  Vec3 NoHistoryKpa() const;

  // Body: {"network": {...}, "play": {"widths_kpa": [J], "weights": [[J] x 3],
  // "intercept_kpa": [3]}, "no_history": "vented"} in the play form,
  // {"network": {...}, "offset_kpa": [3], "delta_kpa", "no_history": "vented"}
  // in the offset form.
  void SaveBody(nlohmann::json* body) const override;
  static std::unique_ptr<HysteresisModel> FromBody(const nlohmann::json& body,
                                                   const PressureLimits& limits,
                                                   const std::string& path);

 protected:
  // No history: coming from vented chambers.
  Raw PredictRaw(const Vec3& tip_mm) const override;
  // Coming from the previous target's commanded pressures.
  Raw PredictRawFrom(const Vec3& tip_mm, const Vec3& previous_kpa) const override;
  // The play form tracks the operators' state along the path.
  std::unique_ptr<PathState> StartPath() const override;

 private:
  class PlayPath;
  // The play form's command for `tip_mm` from `state`.
  Raw PlayAnswer(const Vec3& tip_mm, const PlayOperators::State& state) const;

  BpNetwork network_;
  Vec3 offset_kpa_ = Vec3::Zero();
  double delta_kpa_ = 1.0;
  std::optional<PlayOperators> play_;
};

}  // namespace softik
