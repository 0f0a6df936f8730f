// Chooses a rig from the command line's --rig spec (CLI.md): "sim" (the
// default, the simulated rig), "serial:/dev/ttyACM0" with --cameras FILE (the
// real rig), "exec:COMMAND" (any simulator speaking the rig protocol).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/types.h"
#include "hw/rig.h"

namespace softik {

struct RigOptions {
  std::string spec = "sim";  // --rig
  std::string config_path;   // --rig-config: overrides the rig's parameters
  std::string cameras_path;  // --cameras: cameras.yml of the real rig
  std::uint64_t seed = 1;    // --seed: noise and ripple of the simulated rig
  bool ideal = false;        // --ideal: no noise, ripple or hysteresis (simulated rig)
  PressureLimits limits;     // --limits
};

// Throws an input Error for an unknown spec or bad configuration.
std::unique_ptr<Rig> MakeRig(const RigOptions& options);

}  // namespace softik
