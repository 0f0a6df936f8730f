#include "studies/reach_oracle.h"

#include "hw/sim_rig.h"
#include "models/analytical_model.h"
#include "studies/surrogate_rig.h"

namespace softik {

ReachOracle MakeReachOracle(Rig* rig, const AnalyticalParameters* analytical) {
  ReachOracle oracle;
  if (auto* sim = dynamic_cast<SimRig*>(rig); sim != nullptr) {
    oracle.source = ReachOracleSource::kSimulatedRig;
    oracle.tip = [sim](const Vec3& p) { return sim->EquilibriumTip(p); };
    oracle.name = "the simulated rig's noise-free, history-free equilibrium";
  } else if (auto* surrogate = dynamic_cast<SurrogateRig*>(rig); surrogate != nullptr) {
    oracle.source = ReachOracleSource::kSurrogate;
    oracle.tip = [surrogate](const Vec3& p) { return surrogate->SteadyTip(p); };
    oracle.name = "the offline surrogate's history-free tip, fitted to the recorded samples";
  } else if (analytical != nullptr) {
    const AnalyticalParameters params = *analytical;
    oracle.source = ReachOracleSource::kAnalytical;
    oracle.tip = [params](const Vec3& p) { return AnalyticalTipMm(params, p); };
    oracle.name = "the calibrated analytical forward model";
  }
  return oracle;
}

}  // namespace softik
