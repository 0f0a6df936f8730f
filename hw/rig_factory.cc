#include "hw/rig_factory.h"

#include "core/error.h"
#include "hw/exec_rig.h"
#include "hw/rig_config.h"
#include "hw/serial_rig.h"
#include "hw/sim_rig.h"

namespace softik {
namespace {

// --rig sim: the simulated rig, its parameters from --rig-config if given.
std::unique_ptr<Rig> MakeSimRig(const RigOptions& options) {
  SimRigOptions sim;
  sim.seed = options.seed;
  sim.ideal = options.ideal;
  sim.limits = options.limits;
  RigConfig config;
  if (!options.config_path.empty()) {
    config = LoadRigConfig(options.config_path);
    sim.config_label = options.config_path;
  }
  return std::make_unique<SimRig>(config, sim);
}

}  // namespace

std::unique_ptr<Rig> MakeRig(const RigOptions& options) {
  std::string error;
  if (!options.limits.IsValid(&error)) throw InputError("--limits: " + error);
  const bool serial = options.spec.rfind("serial:", 0) == 0;
  const bool exec = options.spec.rfind("exec:", 0) == 0;
  // Options a rig cannot honour are refused rather than ignored.
  if (!options.cameras_path.empty() && !serial) {
    throw InputError("--cameras: only the real rig (--rig serial:DEVICE) tracks the tip with cameras");
  }
  if (serial && !options.config_path.empty()) {
    throw InputError("--rig-config: the real rig's parameters are its own; --rig-config applies to "
                     "--rig sim and --rig exec:COMMAND");
  }
  if (serial && options.ideal) {
    throw InputError("--ideal: applies to simulated rigs (--rig sim, --rig exec:COMMAND), not to the real rig");
  }
  if (options.spec == "sim") return MakeSimRig(options);
  // The real rig and any simulator speaking the rig protocol (hw/PROTOCOL.md).
  if (serial) return OpenSerialRig(options.spec.substr(7), options);
  if (exec) return StartExecRig(options.spec.substr(5), options);
  throw InputError("--rig: unknown rig '" + options.spec +
                   "' (expected sim, serial:DEVICE or exec:COMMAND)");
}

}  // namespace softik
