// The paper's analytical model (eqs. 11-22, NOTES.md errata): constant-
// curvature inverse kinematics plus the chambers' material law, tip -> pressures,
// and its exact forward counterpart, pressures -> tip, with an analytic Jacobian.
//
//   AnalyticalParameters params;              // k, l0, d, cap, areas A and A'
//   AnalyticalInverseModel inv(params, limits);
//   Prediction p = inv.Predict(Vec3(0, -20, 205));
//   AnalyticalForwardModel fwd(params);
//   Mat3 j; Vec3 tip = fwd.Tip(Vec3(40, 0, 0), &j);
//
// The paper's model has no rigid tip cap: its arc ends at the marker, and the
// calibration (calibration/elongation_fit.h) then takes the chamber rest length
// l0 from z_mm directly (about 210 mm on the nominal rig). cap_mm > 0 adds a
// straight rigid segment of that length along the tip tangent (the rig's
// 20 mm cap); calibration must then use the same cap_mm (length = z_mm - cap).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "models/inverse_model.h"

namespace softik {

// The constants of eqs. (15)-(22).
struct AnalyticalParameters {
  double k_per_mpa = 2.128;  // eqs. (19)-(21), the paper's fit; k = A / (mu0 A') (eq. 22)
  double l0_mm = 210.0;      // chamber length at 0 kPa (the paper's l0)
  double d_mm = 10.0;        // axis to chamber centre
  double cap_mm = 0.0;       // rigid straight cap from the arc's end to the marker (0: paper)
  // Eq. (22)'s areas, used only to derive mu0; 0 (the default) = not known,
  // mu0 is NaN. They describe one actuator, so they come with its geometry:
  // `softik calibrate` and `softik study paper` take d, A and A' from the
  // rig's configuration (studies/analytical_geometry.h).
  double chamber_area_mm2 = 0.0;    // A, one chamber, mm^2
  double projected_area_mm2 = 0.0;  // A', the body's net cross-section, mm^2
  // The chambers sit at 90 + r, 210 + r and 330 + r deg from +x towards +y
  // (DATA.md's angles when r = 0): a body turned about its axis in the
  // tip's frame, r in [-360, 360]. Written to model files only when not 0.
  double rotation_deg = 0.0;

  // k, l0, d > 0 and finite, cap >= 0, areas >= 0 (both or neither > 0).
  bool IsValid(std::string* error) const;
  // Eq. (22) solved for mu0 = A / (k A'), MPa; NaN when the areas are unknown.
  double mu0_mpa() const;
  // Reads the members written by ToJson; throws an input Error naming `path`
  // when one is missing, not a number or invalid.
  static AnalyticalParameters FromJson(const nlohmann::json& j, const std::string& path);
  void ToJson(nlohmann::json* j) const;
};

// Eqs. (19)-(21) for one chamber: the pressure (kPa) that holds it at
// `length_mm` (> 0; NaN otherwise).
double AnalyticalPressureKpa(const AnalyticalParameters& params, double length_mm);
// Their exact inverse: the chamber length (mm) at `pressure_kpa`, by Newton's
// method; fills d length / d pressure (mm/kPa) when non-null.
double AnalyticalLengthMm(const AnalyticalParameters& params, double pressure_kpa,
                          double* dlength_dpressure_mm_per_kpa = nullptr);

// Rz(rotation_deg): from the body's frame (chambers at DATA.md's angles) to
// the tip's.
Mat3 AnalyticalRotation(const AnalyticalParameters& params);

// The whole inverse model: chamber lengths by eqs. (11)-(17), pressures by
// eqs. (19)-(21), kPa, unclipped. Sets *in_domain false (and leaves NaN for
// chambers with no length) when the target is outside the model's domain
// (theta >= pi or a chamber length <= 0).
Vec3 AnalyticalPressuresKpa(const AnalyticalParameters& params, const Vec3& tip_mm,
                            bool* in_domain = nullptr);
// The exact forward model: pressures (kPa) -> marker (mm); fills d tip / d p
// (mm/kPa) when non-null.
Vec3 AnalyticalTipMm(const AnalyticalParameters& params, const Vec3& pressures_kpa,
                     Mat3* jacobian_mm_per_kpa = nullptr);

// Kind "analytical". Targets outside the domain are unreachable (the vented,
// safe pressures, or the limit for chambers that would need to shorten beyond
// zero); targets that need pressures outside the limits are clamped by the
// limits policy.
class AnalyticalInverseModel : public InverseModel {
 public:
  // Throws an input Error if !params.IsValid().
  AnalyticalInverseModel(const AnalyticalParameters& params, const PressureLimits& limits);

  std::string_view kind() const override { return "analytical"; }
  std::string name() const override;
  const AnalyticalParameters& parameters() const { return params_; }
  // Body: {"parameters": {...}}.
  void SaveBody(nlohmann::json* body) const override;
  // Reads what SaveBody wrote; throws an input Error naming `path`.
  static std::unique_ptr<AnalyticalInverseModel> FromBody(const nlohmann::json& body,
                                                          const PressureLimits& limits,
                                                          const std::string& path);

 protected:
  Raw PredictRaw(const Vec3& tip_mm) const override;

 private:
  AnalyticalParameters params_;
};

// Kind "analytical" as a forward model (for the inversion model).
class AnalyticalForwardModel : public ForwardModel {
 public:
  // Throws an input Error if !params.IsValid().
  explicit AnalyticalForwardModel(const AnalyticalParameters& params);

  std::string_view kind() const override { return "analytical"; }
  Vec3 Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa = nullptr) const override;
  const AnalyticalParameters& parameters() const { return params_; }
  // Body: {"parameters": {...}}, the same as the inverse model's.
  void SaveBody(nlohmann::json* body) const override;
  static std::unique_ptr<AnalyticalForwardModel> FromBody(const nlohmann::json& body,
                                                          const std::string& path);

 private:
  AnalyticalParameters params_;
};

}  // namespace softik
