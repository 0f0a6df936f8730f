// The Rig interface: what the study code sees of an actuator on a bench, the
// simulated one (hw/sim_rig.h) and the real one alike. SetPressures refuses
// any pressure outside the rig's limits before it reaches the implementation,
// so no path through the host code can command more than the limit.
//
//   std::unique_ptr<Rig> rig = MakeRig(options);
//   rig->SetPressures(Vec3(40, 0, 0));
//   Vec3 tip = rig->MeasureTip();
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "core/types.h"

namespace softik {

// What the command line says of the rig (CLI.md: --rig, --rig-config,
// --cameras, --seed, --ideal, --limits); hw/rig_factory.h makes it.
struct RigOptions {
  std::string spec = "sim";  // --rig
  std::string config_path;   // --rig-config: overrides the rig's parameters
  std::string cameras_path;  // --cameras: cameras.yml of the real rig
  std::uint64_t seed = 1;    // --seed: noise and ripple of the simulated rig
  bool ideal = false;        // --ideal: no noise, ripple or hysteresis (simulated rig)
  PressureLimits limits;     // --limits
};

class Rig {
 public:
  Rig() = default;
  virtual ~Rig() = default;
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  // The pressure limits the rig enforces, kPa.
  virtual const PressureLimits& limits() const = 0;
  // Distance from base to marker at rest, mm (Table 1's "% of length").
  virtual double length_at_rest_mm() const = 0;
  // One line for provenance comments, e.g. "sim seed=7 build_seed=1".
  virtual std::string Describe() const = 0;

  // Commands the three chamber pressures (kPa) and waits until they have
  // settled. Throws an input Error, sending nothing, if any component is
  // outside limits() or not finite.
  void SetPressures(const Vec3& p_kpa);
  // The pressures the sensors read now, kPa.
  virtual Vec3 ReadPressures() = 0;
  // One measurement of the tip marker in DATA.md's frame, mm. Throws a
  // runtime Error if the marker cannot be measured.
  virtual Vec3 MeasureTip() = 0;
  // The tip MeasureTip would return without measurement noise (camera
  // noise, pressure ripple), in the rig's current state including its
  // hysteresis, mm. Only a simulated rig knows it: std::nullopt (the
  // default) on a physical rig. Does not disturb the rig's state or its
  // random streams.
  virtual std::optional<Vec3> TrueTip() const { return std::nullopt; }
  // Vents every chamber (0 kPa gauge, or the lower limit if that is above 0).
  virtual void Vent() = 0;
  // Does to the rig's state (hysteresis, noise streams, clock) exactly what
  // SetPressures(p_kpa), MeasureTip() and ReadPressures() would, without
  // the measurements being kept, and returns true; a resumed collection
  // (hw/collect.h) replays the rows measured before the stop so that it
  // continues as an uninterrupted run would. A physical rig cannot: false
  // (the default), and nothing is commanded.
  virtual bool Replay(const Vec3& p_kpa) {
    (void)p_kpa;
    return false;
  }
  // Time since the rig was made, s: wall-clock time by default; the simulated
  // rig reports its own simulated clock, so its files are reproducible.
  virtual double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 protected:
  // Called by SetPressures with pressures already checked against limits().
  virtual void DoSetPressures(const Vec3& p_kpa) = 0;

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace softik
