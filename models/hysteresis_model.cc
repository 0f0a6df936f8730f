#include "models/hysteresis_model.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/model_file.h"

namespace softik {

HysteresisModel::HysteresisModel(BpNetwork network, const Vec3& offset_kpa, double delta_kpa,
                                 const PressureLimits& limits)
    : InverseModel(limits),
      network_(std::move(network)),
      offset_kpa_(offset_kpa),
      delta_kpa_(delta_kpa) {
  if (network_.hidden() < 1) throw InputError("bp-hysteresis model: empty network");
  if (!offset_kpa_.allFinite()) throw InputError("bp-hysteresis model: offsets must be finite");
  if (!(delta_kpa_ > 0.0) || !std::isfinite(delta_kpa_)) {
    throw InputError("bp-hysteresis model: delta must be a finite number > 0 kPa");
  }
}

std::string HysteresisModel::name() const {
  return "BP 3-" + std::to_string(network_.hidden()) + "-3 + hysteresis";
}

Vec3 HysteresisModel::NoHistoryKpa() const { return Vec3::Constant(limits().safe_kpa()); }

Vec3 HysteresisModel::Evaluate(const Vec3& tip_mm, const Vec3& previous_kpa) const {
  const Vec3 realised = network_.Evaluate(tip_mm);
  Vec3 p;
  for (int i = 0; i < 3; ++i) {
    p[i] = realised[i] + offset_kpa_[i] * std::tanh((realised[i] - previous_kpa[i]) / delta_kpa_);
  }
  return p;
}

InverseModel::Raw HysteresisModel::PredictRaw(const Vec3& tip_mm) const {
  return PredictRawFrom(tip_mm, NoHistoryKpa());
}

InverseModel::Raw HysteresisModel::PredictRawFrom(const Vec3& tip_mm,
                                                  const Vec3& previous_kpa) const {
  Raw raw;
  raw.pressures_kpa = Evaluate(tip_mm, previous_kpa);
  raw.reachable = network_.InInputRange(tip_mm);  // as BpInverseModel
  return raw;
}

void HysteresisModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json net;
  network_.ToJson(&net);
  *body = nlohmann::json::object();
  (*body)["network"] = std::move(net);
  (*body)["offset_kpa"] = {offset_kpa_[0], offset_kpa_[1], offset_kpa_[2]};
  (*body)["delta_kpa"] = delta_kpa_;
  (*body)["no_history"] = "vented";
}

std::unique_ptr<HysteresisModel> HysteresisModel::FromBody(const nlohmann::json& body,
                                                           const PressureLimits& limits,
                                                           const std::string& path) {
  BpNetwork net = BpNetwork::FromJson(JsonMember(body, "network", path), path);
  const auto& off = JsonMember(body, "offset_kpa", path);
  if (!off.is_array() || off.size() != 3) {
    throw FileError(path, 0, 0, "model file: 'offset_kpa' must be an array of 3 numbers");
  }
  Vec3 offset;
  for (int i = 0; i < 3; ++i) {
    if (!off[i].is_number() || !std::isfinite(off[i].get<double>())) {
      throw FileError(path, 0, 0, "model file: 'offset_kpa' must hold finite numbers");
    }
    offset[i] = off[i].get<double>();
  }
  const double delta = JsonNumber(body, "delta_kpa", path);
  if (!(delta > 0.0)) throw FileError(path, 0, 0, "model file: 'delta_kpa' must be > 0");
  if (body.contains("no_history") && body["no_history"] != "vented") {
    throw FileError(path, 0, 0, "model file: 'no_history' must be \"vented\"");
  }
  return std::make_unique<HysteresisModel>(std::move(net), offset, delta, limits);
}

}  // namespace softik
