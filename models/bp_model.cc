#include "models/bp_model.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/model_file.h"

namespace softik {
namespace {

BpNetwork ReadNetwork(const nlohmann::json& body, const char* direction, const std::string& path) {
  const auto& d = JsonMember(body, "direction", path);
  if (!d.is_string() || d.get<std::string>() != direction) {
    throw FileError(path, 0, 0,
                    std::string("model file: bp 'direction' must be \"") + direction + "\"");
  }
  return BpNetwork::FromJson(JsonMember(body, "network", path), path);
}

}  // namespace

BpInverseModel::BpInverseModel(BpNetwork network, const PressureLimits& limits)
    : InverseModel(limits), network_(std::move(network)) {
  if (network_.hidden() < 1) throw InputError("BP inverse model: empty network");
}

std::string BpInverseModel::name() const {
  return "BP 3-" + std::to_string(network_.hidden()) + "-3";
}

std::optional<Mat3> BpInverseModel::Jacobian(const Vec3& tip_mm) const {
  Mat3 j;
  network_.Evaluate(tip_mm, &j);
  return j;
}

InverseModel::Raw BpInverseModel::PredictRaw(const Vec3& tip_mm) const {
  Raw raw;
  raw.pressures_kpa = network_.Evaluate(tip_mm);  // eq. (8)
  // A target outside the tips the network was trained on is one it cannot
  // vouch for: its answer is an extrapolation, reported unreachable.
  raw.reachable = network_.InInputRange(tip_mm);
  return raw;
}

void BpInverseModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json net;
  network_.ToJson(&net);
  *body = nlohmann::json::object();
  (*body)["direction"] = "inverse";
  (*body)["network"] = std::move(net);
}

std::unique_ptr<BpInverseModel> BpInverseModel::FromBody(const nlohmann::json& body,
                                                         const PressureLimits& limits,
                                                         const std::string& path) {
  return std::make_unique<BpInverseModel>(ReadNetwork(body, "inverse", path), limits);
}

BpForwardModel::BpForwardModel(BpNetwork network) : network_(std::move(network)) {
  if (network_.hidden() < 1) throw InputError("BP forward model: empty network");
}

Vec3 BpForwardModel::Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa) const {
  return network_.Evaluate(p_kpa, jacobian_mm_per_kpa);
}

void BpForwardModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json net;
  network_.ToJson(&net);
  *body = nlohmann::json::object();
  (*body)["direction"] = "forward";
  (*body)["network"] = std::move(net);
}

std::unique_ptr<BpForwardModel> BpForwardModel::FromBody(const nlohmann::json& body,
                                                         const std::string& path) {
  return std::make_unique<BpForwardModel>(ReadNetwork(body, "forward", path));
}

}  // namespace softik
