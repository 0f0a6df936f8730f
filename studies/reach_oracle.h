// The model a trajectory's reachability is checked on (studies/reach.h,
// studies/figure8.h): the simulated rig's own noise-free, history-free
// equilibrium when the rig is the simulated one, the surrogate's history-free
// tip when it is a study's offline surrogate (studies/surrogate_rig.h), else the calibrated
// analytical forward model when its parameters are given, else none.
//
//   const ReachOracle oracle = MakeReachOracle(rig.get(), &calibrated);
//   if (!oracle) throw InputError("... needs the rig's model");
//   Figure8 f = MakeFigure8(options, oracle.tip, limits);  // "checked on " + oracle.name
#pragma once

#include <string>

#include "hw/rig.h"
#include "studies/reach.h"

namespace softik {

struct AnalyticalParameters;

enum class ReachOracleSource { kNone, kSimulatedRig, kSurrogate, kAnalytical };

struct ReachOracle {
  ReachOracleSource source = ReachOracleSource::kNone;
  TipFunction tip;   // pressures (kPa) -> tip (mm); empty for kNone
  std::string name;  // for reports: "the simulated rig's noise-free, history-free equilibrium", ...
  explicit operator bool() const { return source != ReachOracleSource::kNone; }
};

// `rig` and `analytical` may each be null. The simulated rig's oracle keeps
// the pointer (the rig must outlive the oracle; its calls leave the rig's
// state alone); the analytical parameters are copied.
ReachOracle MakeReachOracle(Rig* rig, const AnalyticalParameters* analytical);

}  // namespace softik
