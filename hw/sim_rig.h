// The simulated rig: the paper's actuator as a Kirchhoff rod (hw/rod.h) behind
// the Rig interface, with the effects a real bench has: fabrication asymmetry
// (from the configuration's build seed), play-operator pressure hysteresis,
// PWM ripple, sensor and camera noise (from the --seed noise seed).
//
//   SimRig rig(RigConfig{}, SimRigOptions{.seed = 7});
//   rig.SetPressures(Vec3(200, 0, 0));      // hysteresis, then equilibrium
//   Vec3 tip = rig.MeasureTip();            // ripple + camera noise, mm
//   Vec3 truth = *rig.TrueTip();            // the same state, noise-free
//   Vec3 oracle = rig.EquilibriumTip(Vec3(200, 0, 0));  // noise-free, no history
//
// Not thread-safe; make one SimRig (or RodModel) per thread.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "core/types.h"
#include "hw/hysteresis.h"
#include "hw/rig.h"
#include "hw/rig_config.h"
#include "hw/rod.h"
#include "hw/sim_random.h"

namespace softik {

struct SimRigOptions {
  std::uint64_t seed = 1;   // noise, ripple phases (not the build: RigConfig::build.seed)
  bool ideal = false;       // no hysteresis, ripple or noise (the build stays asymmetric)
  PressureLimits limits;    // refused beyond these
  std::string config_label = "default";  // for Describe(): "default" or the --rig-config path

  bool IsValid(std::string* error) const;
};

class SimRig final : public Rig {
 public:
  // Throws an input Error if the configuration or options are invalid, or the
  // limits reach beyond the configuration's pressure.min_kpa:max_kpa.
  SimRig(const RigConfig& config, const SimRigOptions& options);

  const PressureLimits& limits() const override { return options_.limits; }
  // Noise-free distance from base to marker, hanging vented (about 211 mm by
  // default: 210 mm nominal plus the body's own weight).
  double length_at_rest_mm() const override { return rest_length_mm_; }
  // "sim seed=7 build_seed=1 ideal=0 config=default config_sha256=0123456789ab"
  std::string Describe() const override;
  // Realised pressures at the last measurement (with ripple) plus sensor
  // noise, kPa; the realised pressures exactly when ideal.
  Vec3 ReadPressures() override;
  // SetPressures, MeasureTip and ReadPressures with the results dropped:
  // the rig's state after replaying a collection's rows is the state after
  // measuring them.
  bool Replay(const Vec3& p_kpa) override;
  // Equilibrium marker under the realised pressure plus a fresh PWM ripple
  // sample (one Newton step from the settled equilibrium, RodModel::MarkerNear),
  // plus camera noise, mm. Advances the clock by timing.measure_s.
  Vec3 MeasureTip() override;
  // The settled equilibrium marker under the realised pressures (the
  // hysteresis applied, no ripple, no camera noise), mm: what MeasureTip
  // returns exactly when ideal.
  std::optional<Vec3> TrueTip() const override { return settled_.marker_mm; }
  // Opens the exhausts: every chamber at the limits' safe pressure, the play
  // operators reset there.
  void Vent() override;
  // Simulated time, s: timing.settle_s per SetPressures or Vent, measure_s
  // per MeasureTip.
  double ElapsedSeconds() const override { return time_s_; }

  // The noise-free, history-free equilibrium marker for realised pressures
  // `p_kpa` (within limits()), mm: the rig's oracle, e.g. for checking that
  // targets are reachable. Does not disturb the rig's state. Throws an input
  // Error outside the limits, a runtime Error if no equilibrium is found.
  Vec3 EquilibriumTip(const Vec3& p_kpa);

  const RigConfig& config() const { return config_; }
  const BuiltActuator& build() const { return build_; }
  const SimRigOptions& options() const { return options_; }
  // Last commanded pressures and what the hysteresis made of them (before
  // ripple), kPa.
  const Vec3& commanded_kpa() const { return commanded_kpa_; }
  const Vec3& realised_kpa() const { return realised_kpa_; }
  // The settled equilibrium under realised_kpa() (no ripple).
  const RodSolution& settled() const { return settled_; }

 protected:
  void DoSetPressures(const Vec3& p_kpa) override;

 private:
  void Settle();

  RigConfig config_;
  SimRigOptions options_;
  BuiltActuator build_;
  RodModel rod_;     // the rig's own equilibrium, warm-started along its history
  RodModel oracle_;  // EquilibriumTip's, so oracle calls leave the rig alone
  std::array<PlayHysteresis, 3> hysteresis_;
  SimRandom rng_;
  Vec3 commanded_kpa_ = Vec3::Zero();
  Vec3 realised_kpa_ = Vec3::Zero();
  Vec3 instant_kpa_ = Vec3::Zero();  // realised plus the last ripple sample
  RodSolution settled_;
  double time_s_ = 0.0;
  double rest_length_mm_ = 0.0;
  std::string config_sha_;
};

}  // namespace softik
