#include "studies/analytical_geometry.h"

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
