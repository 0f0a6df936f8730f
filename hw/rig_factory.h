// Chooses a rig from the command line's --rig spec (CLI.md): "sim" (the
// default, the simulated rig), "serial:/dev/ttyACM0" with --cameras FILE (the
// real rig), "exec:COMMAND" (any simulator speaking the rig protocol).
#pragma once

#include <memory>

#include "core/types.h"
#include "hw/rig.h"

namespace softik {

// RigOptions (hw/rig.h) -> the rig. Throws an input Error for an unknown
// spec or bad configuration.
std::unique_ptr<Rig> MakeRig(const RigOptions& options);

}  // namespace softik
