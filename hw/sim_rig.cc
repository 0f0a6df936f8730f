#include "hw/sim_rig.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"

namespace softik {
namespace {

// Ripple fades out over the last few kPa above vented: an exhausted chamber
// does not pulse.
constexpr double kRippleFadeKpa = 10.0;

const RigConfig& Checked(const RigConfig& config, const SimRigOptions& options) {
  std::string error;
  if (!config.IsValid(&error)) throw InputError("rig configuration: " + error);
  if (!options.IsValid(&error)) throw InputError("simulated rig: " + error);
  // Limits the valves cannot realise are refused before anything is commanded.
  if (options.limits.min_kpa < config.pressure.min_kpa ||
      options.limits.max_kpa > config.pressure.max_kpa) {
    throw InputError("--limits: " + options.limits.ToString() +
                     " kPa reach beyond the simulated rig's physical range " +
                     PressureLimits{config.pressure.min_kpa, config.pressure.max_kpa}.ToString() +
                     " kPa (pressure.min_kpa and max_kpa of its configuration)");
  }
  return config;
}

PlayHysteresis MakeHysteresis(const RigConfig& config, bool ideal, double initial_kpa) {
  if (ideal) return PlayHysteresis({}, {}, initial_kpa);
  return PlayHysteresis(config.pressure.play_widths_kpa, config.pressure.play_weights, initial_kpa);
}

}  // namespace

bool SimRigOptions::IsValid(std::string* error) const {
  std::string e;
  if (!limits.IsValid(&e)) {
    if (error != nullptr) *error = "limits: " + e;
    return false;
  }
  return true;
}

SimRig::SimRig(const RigConfig& config, const SimRigOptions& options)
    : config_(Checked(config, options)),
      options_(options),
      build_(MakeBuild(config)),
      rod_(config_, build_),
      oracle_(config_, build_),
      hysteresis_{MakeHysteresis(config_, options.ideal, options.limits.safe_kpa()),
                  MakeHysteresis(config_, options.ideal, options.limits.safe_kpa()),
                  MakeHysteresis(config_, options.ideal, options.limits.safe_kpa())},
      rng_(options.seed),
      config_sha_(Sha256Hex(RigConfigToJson(config_)).substr(0, 12)) {
  commanded_kpa_ = Vec3::Constant(options_.limits.safe_kpa());
  realised_kpa_ = commanded_kpa_;
  Settle();
  rest_length_mm_ = settled_.marker_mm.norm();
}

std::string SimRig::Describe() const {
  return "sim seed=" + std::to_string(options_.seed) +
         " build_seed=" + std::to_string(config_.build.seed) +
         " ideal=" + (options_.ideal ? "1" : "0") + " config=" + options_.config_label +
         " config_sha256=" + config_sha_;
}

void SimRig::Settle() {
  settled_ = rod_.Solve(realised_kpa_);
  instant_kpa_ = realised_kpa_;
  time_s_ += config_.timing.settle_s;
}

void SimRig::DoSetPressures(const Vec3& p_kpa) {
  commanded_kpa_ = p_kpa;
  for (int i = 0; i < 3; ++i) realised_kpa_[i] = hysteresis_[i].Apply(p_kpa[i]);
  // The play operators keep the output within the commands seen, hence
  // within the limits; the clamp only guards rounding.
  realised_kpa_ = options_.limits.Clamp(realised_kpa_);
  Settle();
}

void SimRig::Vent() {
  const double safe = options_.limits.safe_kpa();
  for (auto& h : hysteresis_) h.Reset(safe);
  commanded_kpa_ = realised_kpa_ = Vec3::Constant(safe);
  Settle();
}

Vec3 SimRig::MeasureTip() {
  time_s_ += config_.timing.measure_s;
  if (options_.ideal) return settled_.marker_mm;
  // PWM ripple: a sinusoid of random phase at the instant of the measurement.
  const double vent = options_.limits.safe_kpa();
  for (int i = 0; i < 3; ++i) {
    const double fade = std::clamp(std::abs(realised_kpa_[i] - vent) / kRippleFadeKpa, 0.0, 1.0);
    const double phase = 2.0 * std::numbers::pi * rng_.Uniform();
    instant_kpa_[i] = realised_kpa_[i] + config_.pressure.ripple_kpa * fade * std::sin(phase);
  }
  Vec3 tip = (config_.pressure.ripple_kpa > 0.0) ? rod_.MarkerNear(instant_kpa_)
                                                 : settled_.marker_mm;
  for (int k = 0; k < 3; ++k) tip[k] += config_.camera.noise_mm * rng_.Normal();
  return tip;
}

Vec3 SimRig::ReadPressures() {
  if (options_.ideal) return realised_kpa_;
  Vec3 p = instant_kpa_;
  for (int i = 0; i < 3; ++i) p[i] += config_.pressure.sensor_noise_kpa * rng_.Normal();
  return p;
}

bool SimRig::Replay(const Vec3& p_kpa) {
  SetPressures(p_kpa);
  MeasureTip();
  ReadPressures();
  return true;
}

Vec3 SimRig::EquilibriumTip(const Vec3& p_kpa) {
  if (!options_.limits.Contains(p_kpa)) {
    throw InputError("simulated rig: pressures (" + FormatDouble(p_kpa[0]) + ", " +
                     FormatDouble(p_kpa[1]) + ", " + FormatDouble(p_kpa[2]) +
                     ") kPa are outside the limits " + options_.limits.ToString());
  }
  return oracle_.Solve(p_kpa).marker_mm;
}

}  // namespace softik
