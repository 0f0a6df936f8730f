#include "models/hysteresis_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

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

bool PlayOperators::IsValid(std::string* error) const {
  if (widths_kpa.empty() || widths_kpa.size() > 32) {
    *error = "play operators: 1 to 32 widths";
    return false;
  }
  for (double r : widths_kpa) {
    if (!(r >= 0.0) || !std::isfinite(r) || r > kHighestLimitKpa) {
      *error = "play operators: widths must be finite, >= 0 and at most 1000 kPa";
      return false;
    }
  }
  for (const auto& w : weights) {
    if (w.size() != widths_kpa.size()) {
      *error = "play operators: one weight per width and chamber";
      return false;
    }
    for (double x : w) {
      if (!(x >= 0.0) || !std::isfinite(x) || x > 1e3) {
        *error = "play operators: weights must be finite, >= 0 and at most 1000";
        return false;
      }
    }
  }
  if (!intercept_kpa.allFinite() || intercept_kpa.cwiseAbs().maxCoeff() > kHighestLimitKpa) {
    *error = "play operators: the offsets must be finite pressures";
    return false;
  }
  return true;
}

PlayOperators::State PlayOperators::Rest(double kpa) const {
  State s;
  for (auto& z : s) z.assign(widths_kpa.size(), kpa);
  return s;
}

namespace {

// One chamber's output for command x from states z (without moving them).
double PlayOutput(const std::vector<double>& r, const std::vector<double>& w, const std::vector<double>& z,
                  double c, double x) {
  double y = c;
  for (std::size_t j = 0; j < r.size(); ++j) y += w[j] * std::max(x - r[j], std::min(x + r[j], z[j]));
  return y;
}

}  // namespace

Vec3 PlayOperators::Apply(const Vec3& command_kpa, State* state) const {
  Vec3 y;
  for (int i = 0; i < 3; ++i) {
    auto& z = (*state)[static_cast<std::size_t>(i)];
    y[i] = PlayOutput(widths_kpa, weights[static_cast<std::size_t>(i)], z, intercept_kpa[i], command_kpa[i]);
    for (std::size_t j = 0; j < z.size(); ++j) {
      z[j] = std::max(command_kpa[i] - widths_kpa[j], std::min(command_kpa[i] + widths_kpa[j], z[j]));
    }
  }
  return y;
}

Vec3 PlayOperators::Invert(const Vec3& target_kpa, const State& state, double lo_kpa, double hi_kpa) const {
  Vec3 x;
  for (int i = 0; i < 3; ++i) {
    const auto& w = weights[static_cast<std::size_t>(i)];
    const auto& z = state[static_cast<std::size_t>(i)];
    const auto g = [&](double c) { return PlayOutput(widths_kpa, w, z, intercept_kpa[i], c); };
    double lo = lo_kpa, hi = hi_kpa;
    if (g(lo) >= target_kpa[i]) {
      x[i] = lo;
    } else if (g(hi) <= target_kpa[i]) {
      x[i] = hi;
    } else {
      // Bisection to well below a sensor's resolution: 60 halvings of the range.
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (g(mid) < target_kpa[i] ? lo : hi) = mid;
      }
      x[i] = 0.5 * (lo + hi);
    }
  }
  return x;
}

HysteresisModel::HysteresisModel(BpNetwork network, PlayOperators play, const PressureLimits& limits)
    : InverseModel(limits), network_(std::move(network)) {
  if (network_.hidden() < 1) throw InputError("bp-hysteresis model: empty network");
  if (std::string why; !play.IsValid(&why)) throw InputError("bp-hysteresis model: " + why);
  play_ = std::move(play);
}

std::string HysteresisModel::name() const {
  return "BP 3-" + std::to_string(network_.hidden()) + "-3 + hysteresis";
}

Vec3 HysteresisModel::NoHistoryKpa() const { return Vec3::Constant(limits().safe_kpa()); }

Vec3 HysteresisModel::Evaluate(const Vec3& tip_mm, const Vec3& previous_kpa) const {
  if (play_) {
    PlayOperators::State state = play_->Rest(limits().safe_kpa());
    play_->Apply(previous_kpa, &state);
    return PlayAnswer(tip_mm, state).pressures_kpa;
  }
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

InverseModel::Raw HysteresisModel::PlayAnswer(const Vec3& tip_mm, const PlayOperators::State& state) const {
  // Search a little beyond the limits, so a target just outside them is
  // clipped there (and marked clamped) rather than found inside.
  const double margin = 0.05 * limits().span_kpa();
  Raw raw;
  raw.pressures_kpa =
      play_->Invert(network_.Evaluate(tip_mm), state, limits().min_kpa - margin, limits().max_kpa + margin);
  raw.reachable = network_.InInputRange(tip_mm);
  return raw;
}

// The play form along a path: the operators' state, moved by every command.
class HysteresisModel::PlayPath final : public InverseModel::PathState {
 public:
  explicit PlayPath(const HysteresisModel* model)
      : model_(model), state_(model->play_->Rest(model->limits().safe_kpa())) {}
  Raw Next(const Vec3& tip_mm) override { return model_->PlayAnswer(tip_mm, state_); }
  void Commanded(const Vec3& pressures_kpa) override { model_->play_->Apply(pressures_kpa, &state_); }

 private:
  const HysteresisModel* model_;
  PlayOperators::State state_;
};

std::unique_ptr<InverseModel::PathState> HysteresisModel::StartPath() const {
  if (!play_) return InverseModel::StartPath();
  return std::make_unique<PlayPath>(this);
}

void HysteresisModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json net;
  network_.ToJson(&net);
  *body = nlohmann::json::object();
  (*body)["network"] = std::move(net);
  if (play_) {
    nlohmann::json w = nlohmann::json::array();
    for (const auto& chamber : play_->weights) w.push_back(chamber);
    (*body)["play"] = {{"widths_kpa", play_->widths_kpa},
                       {"weights", w},
                       {"intercept_kpa",
                        {play_->intercept_kpa[0], play_->intercept_kpa[1], play_->intercept_kpa[2]}}};
  } else {
    (*body)["offset_kpa"] = {offset_kpa_[0], offset_kpa_[1], offset_kpa_[2]};
    (*body)["delta_kpa"] = delta_kpa_;
  }
  (*body)["no_history"] = "vented";
}

namespace {

// The finite numbers of the array `a` (a member `key` of `parent`).
std::vector<double> NumbersOf(const nlohmann::json& a, const nlohmann::json& parent, const char* key,
                              const std::string& path) {
  if (!a.is_array()) throw ModelFileError(path, parent, key, "must be an array of numbers");
  std::vector<double> out;
  for (const auto& x : a) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw ModelFileError(path, x, nullptr, "must be a finite number");
    }
    out.push_back(x.get<double>());
  }
  return out;
}

std::vector<double> Numbers(const nlohmann::json& j, const char* key, const std::string& path) {
  return NumbersOf(JsonMember(j, key, path), j, key, path);
}

PlayOperators ReadPlay(const nlohmann::json& play, const std::string& path) {
  PlayOperators p;
  p.widths_kpa = Numbers(play, "widths_kpa", path);
  const auto& w = JsonMember(play, "weights", path);
  if (!w.is_array() || w.size() != 3) throw ModelFileError(path, play, "weights", "must be 3 arrays, one per chamber");
  for (std::size_t i = 0; i < 3; ++i) p.weights[i] = NumbersOf(w[i], w, nullptr, path);
  const std::vector<double> c = Numbers(play, "intercept_kpa", path);
  if (c.size() != 3) throw ModelFileError(path, play, "intercept_kpa", "must be an array of 3 numbers");
  p.intercept_kpa = Vec3(c[0], c[1], c[2]);
  if (std::string why; !p.IsValid(&why)) throw ModelFileError(path, play, nullptr, why);
  return p;
}

}  // namespace

std::unique_ptr<HysteresisModel> HysteresisModel::FromBody(const nlohmann::json& body,
                                                           const PressureLimits& limits,
                                                           const std::string& path) {
  BpNetwork net = BpNetwork::FromJson(JsonMember(body, "network", path), path);
  if (body.contains("no_history") && body["no_history"] != "vented") {
    throw FileError(path, 0, 0, "model file: 'no_history' must be \"vented\"");
  }
  if (body.contains("play")) {
    return std::make_unique<HysteresisModel>(std::move(net), ReadPlay(body["play"], path), limits);
  }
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
  return std::make_unique<HysteresisModel>(std::move(net), offset, delta, limits);
}

}  // namespace softik
