// The BP network behind softik's model interfaces: BpInverseModel (kind "bp",
// tip mm -> pressures kPa, the paper's eq. 8) and BpForwardModel (pressures
// kPa -> tip mm with its Jacobian, for the NLopt inversion baseline). Train
// them with solvers/train_bp.h; load an inverse model with LoadModel.
//
//   auto model = TrainBpInverse(train_pairs, options, limits, &summary);
//   Prediction p = model->Predict(Vec3(0, -20, 200));
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "models/bp_network.h"
#include "models/inverse_model.h"

namespace softik {

// Network inputs: tip (x, y, z mm); outputs: pressures (p1, p2, p3 kPa).
// A target outside the network's input range (the training tips' box plus
// its margin, bp_network.h) is reported unreachable: the network has no
// forward check, and there it would extrapolate.
class BpInverseModel final : public InverseModel {
 public:
  BpInverseModel(BpNetwork network, const PressureLimits& limits);

  std::string_view kind() const override { return "bp"; }
  std::string name() const override;  // "BP 3-13-3"
  const BpNetwork& network() const { return network_; }

  // Body: {"direction": "inverse", "network": {...BpNetwork::ToJson}}.
  void SaveBody(nlohmann::json* body) const override;
  // The network's own Jacobian (BpNetwork::Evaluate).
  std::optional<Mat3> Jacobian(const Vec3& tip_mm) const override;
  // Reads SaveBody's output; throws an input Error naming `path` otherwise.
  static std::unique_ptr<BpInverseModel> FromBody(const nlohmann::json& body,
                                                  const PressureLimits& limits,
                                                  const std::string& path);

 protected:
  // The network's pressures, always "reachable"; the limits policy clips.
  Raw PredictRaw(const Vec3& tip_mm) const override;

 private:
  BpNetwork network_;
};

// Network inputs: pressures (kPa); outputs: tip (mm).
class BpForwardModel final : public ForwardModel {
 public:
  explicit BpForwardModel(BpNetwork network);

  std::string_view kind() const override { return "bp"; }
  const BpNetwork& network() const { return network_; }
  // Tip (mm) for `p_kpa`; `jacobian_mm_per_kpa` = d tip / d p when non-null.
  // Allocation-free.
  Vec3 Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa = nullptr) const override;

  // Body: {"direction": "forward", "network": {...}}.
  void SaveBody(nlohmann::json* body) const override;
  static std::unique_ptr<BpForwardModel> FromBody(const nlohmann::json& body,
                                                  const std::string& path);

 private:
  BpNetwork network_;
};

}  // namespace softik
