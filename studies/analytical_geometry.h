// Where the analytical model's fixed constants come from, one source for
// `softik calibrate` and `softik study paper`: a simulated rig's
// configuration (RigConfig: the defaults or --rig-config) gives the chamber
// offset d, eq. (22)'s areas A and A', the rest length and the chambers'
// rotation; for any other rig (exec:, serial:) nothing softik knows
// describes the actuator, so d and the rotation are fitted to the grid data (calibration/offset_fit.h) and the areas are
// unknown (mu0 is not derived).
//
//   AnalyticalGeometry g = ResolveAnalyticalGeometry("sim", "rig.json", 0.0);
//   CalibrationOptions co;  co.geometry = g.parameters;
#pragma once

#include <string>

#include "hw/rig_config.h"
#include "models/analytical_model.h"

namespace softik {

struct AnalyticalGeometry {
  // d, cap, A, A' and l0 (the calibration's start value when it fits l0);
  // with fit_d, d_mm is a placeholder until FitChamberOffset replaces it.
  AnalyticalParameters parameters;
  bool fit_d = false;
  std::string source;  // for reports: where d and the areas come from
};

// The analytical model's rotation_deg for the configuration's chamber angles:
// the mean of their offsets from DATA.md's 90, 210, 330 deg, on the circle
// (0 for the default rig). `spread_deg` gets the largest departure of an
// offset from that mean: 0 when the chambers are 120 deg apart, as the
// model assumes.
double ChamberRotationDeg(const RigConfig& config, double* spread_deg = nullptr);

// d, A = pi r^2, A' (body disc minus three chambers), l0 = the rest length
// minus cap_mm and the rotation (ChamberRotationDeg), from the simulated
// rig's geometry; cap_mm as given.
AnalyticalParameters GeometryFromRigConfig(const RigConfig& config, double cap_mm);

// rig_spec "sim": GeometryFromRigConfig of the configuration at config_path
// (the defaults when empty; LoadRigConfig's errors pass on), with fit_d as
// asked (`study paper --fit-d`). Any other rig: fit_d, areas 0 (unknown),
// cap_mm as given; config_path, which such a rig reads itself, is not parsed.
AnalyticalGeometry ResolveAnalyticalGeometry(const std::string& rig_spec, const std::string& config_path,
                                             double cap_mm, bool fit_d = false);

}  // namespace softik
