// The one configuration of the simulated rig (hw/sim_rig.h): geometry,
// material, fabrication asymmetry, pressure hysteresis, noise and solver
// settings, each with its documented default (hw/README.md). A JSON file
// (`--rig-config FILE`) overrides any subset of the defaults:
//
//   RigConfig config = LoadRigConfig("rig.json");   // or RigConfig{} for defaults
//   double d = config.geometry.chamber_offset_mm;
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace softik {

// Nominal geometry (DATA.md frame: base at the origin, +z along the axis,
// chamber i at angle chamber_angles_deg[i] from +x towards +y).
struct RigGeometry {
  double body_length_mm = 190.0;   // soft body, base plate to tip cap
  double cap_length_mm = 20.0;     // rigid tip cap; the marker sits at its end
  double body_radius_mm = 15.5;    // outer radius of the silicone body
  double chamber_offset_mm = 10.0;  // d: chamber centre to axis
  double chamber_radius_mm = 4.5;  // inner radius of each fibre-restrained chamber
  std::array<double, 3> chamber_angles_deg = {90.0, 210.0, 330.0};

  // Pressure-bearing area of one chamber, pi r^2 (the paper's A), mm^2.
  double chamber_area_mm2() const;
  // Net silicone cross-section, body disc minus the three chambers (the
  // paper's A'), mm^2.
  double body_area_mm2() const;
  // Base to marker at rest without gravity, mm (210 by default).
  double length_at_rest_mm() const { return body_length_mm + cap_length_mm; }
};

// Strain-stiffening Yeoh solid, W = sum_k C_k (I1 - 3)^k, applied fibre by
// fibre over the cross-section; gravity acts along +z (the rig hangs).
struct RigMaterial {
  double yeoh_c1_mpa = 0.06;   // initial shear modulus mu0 = 2 C1
  double yeoh_c2_mpa = 0.5;   // > 0: stiffening with stretch
  double yeoh_c3_mpa = 0.0;
  double density_kg_m3 = 1100.0;   // silicone body
  double cap_mass_g = 15.0;        // rigid tip cap with marker
  double gravity_m_s2 = 9.81;      // along +z; 0 turns gravity off
};

// Fabrication asymmetry, drawn once from `seed` (the build, not the noise):
// each chamber's area and the stiffness of the silicone around it off by up to
// +-area_spread_pct / +-stiffness_spread_pct, its angle off by a magnitude in
// [angle_min_deg, angle_max_deg] with a random sign. All zero: a symmetric build.
struct RigBuild {
  std::uint64_t seed = 1;
  double area_spread_pct = 3.0;
  double stiffness_spread_pct = 4.0;
  double angle_min_deg = 1.0;
  double angle_max_deg = 3.0;
};

// What stands between the commanded and the realised pressure: a
// Prandtl-Ishlinskii sum of play operators (rate-independent hysteresis that
// depends on the history of commands), PWM ripple, and the sensors' noise.
struct RigPressure {
  std::vector<double> play_widths_kpa = {1.0, 2.5, 4.0};  // half-widths r_j
  std::vector<double> play_weights = {0.3, 0.4, 0.3};      // sum to 1
  double ripple_kpa = 1.5;         // amplitude of the PWM ripple at a measurement
  double sensor_noise_kpa = 0.3;   // standard deviation of each sensor reading
  // The physical range of the simulated valves (vacuum ejector to supply),
  // kPa gauge: --limits beyond it are refused before anything is commanded.
  double min_kpa = -50.0;
  double max_kpa = 300.0;
};

struct RigCamera {
  double noise_mm = 0.3;  // standard deviation of each coordinate of a measured tip
};

struct RigTiming {
  double settle_s = 2.0;   // simulated time a SetPressures waits to settle
  double measure_s = 0.1;  // simulated time one tip measurement takes
};

struct RigSolver {
  int elements = 20;                 // rod elements (joints) along the soft body
  int max_iterations = 40;           // Newton iterations per solve
  double moment_tol_nmm = 1e-6;      // converged when every residual is below these
  double force_tol_n = 1e-7;
};

struct RigConfig {
  RigGeometry geometry;
  RigMaterial material;
  RigBuild build;
  RigPressure pressure;
  RigCamera camera;
  RigTiming timing;
  RigSolver solver;

  // True when every parameter is physically meaningful; otherwise names the
  // first violated constraint.
  bool IsValid(std::string* error) const;
  // The same configuration with a symmetric build (no asymmetry).
  RigConfig Symmetric() const;
};

// Defaults overridden by the JSON object in `text` (any subset of the keys of
// RigConfig, grouped as in the struct: {"geometry": {"body_length_mm": 190}}).
// Throws an input Error "path:line:col: ..." on malformed JSON, an unknown
// key, a value of the wrong type, or an invalid result.
RigConfig ParseRigConfig(const std::string& path, std::string_view text);
// Reads `path` and parses it as above; throws an input Error if unreadable.
RigConfig LoadRigConfig(const std::string& path);
// The whole configuration as a JSON object (every key), for documentation
// and provenance.
std::string RigConfigToJson(const RigConfig& config);

}  // namespace softik
