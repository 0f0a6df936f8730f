#include "studies/analytical_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/csv.h"

namespace softik {

double ChamberRotationDeg(const RigConfig& config, double* spread_deg) {
  const auto& a = config.geometry.chamber_angles_deg;
  const auto wrap = [](double deg) { return std::remainder(deg, 360.0); };  // [-180, 180]
  const double offsets[3] = {wrap(a[0] - 90.0), wrap(a[1] - 210.0), wrap(a[2] - 330.0)};
  double sx = 0.0, sy = 0.0;  // their mean direction on the circle
  for (double o : offsets) {
    sx += std::cos(o * std::numbers::pi / 180.0);
    sy += std::sin(o * std::numbers::pi / 180.0);
  }
  const double rotation = std::atan2(sy, sx) * 180.0 / std::numbers::pi;
  double spread = 0.0;
  for (double o : offsets) spread = std::max(spread, std::abs(wrap(o - rotation)));
  if (spread_deg != nullptr) *spread_deg = spread;
  return std::abs(rotation) > 1e-9 ? rotation : 0.0;
}

AnalyticalParameters GeometryFromRigConfig(const RigConfig& config, double cap_mm) {
  AnalyticalParameters p;
  p.rotation_deg = ChamberRotationDeg(config);
  p.d_mm = config.geometry.chamber_offset_mm;
  p.chamber_area_mm2 = config.geometry.chamber_area_mm2();
  p.projected_area_mm2 = config.geometry.body_area_mm2();
  p.cap_mm = cap_mm;
  p.l0_mm = config.geometry.length_at_rest_mm() - cap_mm;
  return p;
}

AnalyticalGeometry ResolveAnalyticalGeometry(const std::string& rig_spec, const std::string& config_path,
                                             double cap_mm, bool fit_d) {
  AnalyticalGeometry g;
  if (rig_spec == "sim") {
    const RigConfig config = config_path.empty() ? RigConfig{} : LoadRigConfig(config_path);
    g.parameters = GeometryFromRigConfig(config, cap_mm);
    g.fit_d = fit_d;
    g.source = (config_path.empty() ? std::string("the simulated rig's default configuration")
                                    : "the simulated rig's configuration " + config_path) +
               (fit_d ? " (areas; d fitted to the grid data, --fit-d)" : "");
    // The kinematics (models/cc_kinematics.h) place the chambers 120 deg
    // apart at DATA.md's angles turned by rotation_deg; a configuration whose
    // chambers are not 120 deg apart is modelled with the nearest such
    // placement, and the report says so.
    double spread_deg = 0.0;
    const double rotation = ChamberRotationDeg(config, &spread_deg);
    if (spread_deg > 1e-6) {
      const auto& a = config.geometry.chamber_angles_deg;
      g.source += "; NOTE: its chamber angles (" + FormatDouble(a[0]) + ", " + FormatDouble(a[1]) + ", " +
                  FormatDouble(a[2]) + ") deg are not 120 deg apart, as the analytical model assumes; it "
                  "places them at DATA.md's (90, 210, 330) deg turned by " + FormatDouble(rotation) + " deg";
    }
    return g;
  }
  g.parameters.cap_mm = cap_mm;
  g.parameters.chamber_area_mm2 = 0.0;
  g.parameters.projected_area_mm2 = 0.0;
  g.fit_d = true;
  g.source = "the grid data (d fitted; the rig `" + rig_spec +
             "` states no chamber areas, so mu0 is not derived)";
  return g;
}

}  // namespace softik
