#include "studies/analytical_geometry.h"

#include "core/csv.h"

namespace softik {

AnalyticalParameters GeometryFromRigConfig(const RigConfig& config, double cap_mm) {
  AnalyticalParameters p;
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
    // The kinematics (models/cc_kinematics.h) place the chambers at DATA.md's
    // angles; a configuration that moves them is modelled with those angles,
    // and the report says so.
    const RigGeometry nominal;
    if (config.geometry.chamber_angles_deg != nominal.chamber_angles_deg) {
      const auto& a = config.geometry.chamber_angles_deg;
      g.source += "; NOTE: its chamber angles (" + FormatDouble(a[0]) + ", " + FormatDouble(a[1]) + ", " +
                  FormatDouble(a[2]) + ") deg differ from DATA.md's (90, 210, 330) deg, which the analytical "
                  "model assumes";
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
