#include "models/analytical_model.h"

#include <cmath>
#include <numbers>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "models/cc_kinematics.h"
#include "models/model_file.h"

namespace softik {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kKpaPerMpa = 1000.0;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

bool AnalyticalParameters::IsValid(std::string* error) const {
  auto fail = [error](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!PositiveFinite(k_per_mpa)) return fail("analytical model: k_per_mpa must be finite and > 0");
  if (!PositiveFinite(l0_mm)) return fail("analytical model: l0_mm must be finite and > 0");
  if (!PositiveFinite(d_mm)) return fail("analytical model: d_mm must be finite and > 0");
  if (!std::isfinite(cap_mm) || cap_mm < 0.0) {
    return fail("analytical model: cap_mm must be finite and >= 0");
  }
  if (!std::isfinite(chamber_area_mm2) || chamber_area_mm2 < 0.0 ||
      !std::isfinite(projected_area_mm2) || projected_area_mm2 < 0.0) {
    return fail("analytical model: areas must be finite and >= 0");
  }
  if ((chamber_area_mm2 > 0.0) != (projected_area_mm2 > 0.0)) {
    return fail("analytical model: give both areas A and A' (eq. 22) or neither");
  }
  if (!std::isfinite(rotation_deg) || std::abs(rotation_deg) > 360.0) {
    return fail("analytical model: rotation_deg must be finite, in [-360, 360]");
  }
  return true;
}

double AnalyticalParameters::mu0_mpa() const {
  if (!(chamber_area_mm2 > 0.0) || !(projected_area_mm2 > 0.0)) return kNaN;
  return chamber_area_mm2 / (k_per_mpa * projected_area_mm2);  // eq. (22)
}

void AnalyticalParameters::ToJson(nlohmann::json* j) const {
  (*j)["k_per_mpa"] = k_per_mpa;
  (*j)["l0_mm"] = l0_mm;
  (*j)["d_mm"] = d_mm;
  (*j)["cap_mm"] = cap_mm;
  (*j)["chamber_area_mm2"] = chamber_area_mm2;
  (*j)["projected_area_mm2"] = projected_area_mm2;
  if (rotation_deg != 0.0) (*j)["rotation_deg"] = rotation_deg;
}

AnalyticalParameters AnalyticalParameters::FromJson(const nlohmann::json& j,
                                                    const std::string& path) {
  AnalyticalParameters p;
  p.k_per_mpa = JsonNumber(j, "k_per_mpa", path);
  p.l0_mm = JsonNumber(j, "l0_mm", path);
  p.d_mm = JsonNumber(j, "d_mm", path);
  p.cap_mm = JsonNumber(j, "cap_mm", path);
  p.chamber_area_mm2 = JsonNumber(j, "chamber_area_mm2", path);
  p.projected_area_mm2 = JsonNumber(j, "projected_area_mm2", path);
  if (j.contains("rotation_deg")) p.rotation_deg = JsonNumber(j, "rotation_deg", path);
  std::string why;
  if (!p.IsValid(&why)) throw ModelFileError(path, j, nullptr, why);
  // Beyond these no actuator is described (calibrate fits k and l0 within
  // the same bounds, CalibrationOptions), and eqs. (19)-(21) overflow.
  struct Bound {
    const char* key;
    double value, lo, hi;
  };
  for (const Bound& b : {Bound{"k_per_mpa", p.k_per_mpa, 1e-3, 1e3},
                         Bound{"l0_mm", p.l0_mm, 1.0, 1e4},
                         Bound{"d_mm", p.d_mm, 0.0, 1e3},
                         Bound{"cap_mm", p.cap_mm, 0.0, 1e4},
                         Bound{"chamber_area_mm2", p.chamber_area_mm2, 0.0, 1e6},
                         Bound{"projected_area_mm2", p.projected_area_mm2, 0.0, 1e6}}) {
    if (b.value < b.lo || b.value > b.hi) {
      throw ModelFileError(path, j, b.key,
                           FormatDouble(b.value) + " is not physical (expected " +
                               FormatDouble(b.lo) + " to " + FormatDouble(b.hi) + ")");
    }
  }
  return p;
}

double AnalyticalPressureKpa(const AnalyticalParameters& params, double length_mm) {
  if (!(length_mm > 0.0)) return kNaN;
  return kKpaPerMpa * cc::PressureMpaFromStretch(length_mm / params.l0_mm, params.k_per_mpa);
}

double AnalyticalLengthMm(const AnalyticalParameters& params, double pressure_kpa,
                          double* dlength_dpressure_mm_per_kpa) {
  const double lambda =
      cc::StretchFromPressureMpa(pressure_kpa / kKpaPerMpa, params.k_per_mpa);
  if (dlength_dpressure_mm_per_kpa != nullptr) {
    // d lambda / d(kP) = 1 / (1 + 3 lambda^-4) by the implicit function theorem.
    const double inv2 = 1.0 / (lambda * lambda);
    *dlength_dpressure_mm_per_kpa =
        params.l0_mm * params.k_per_mpa / kKpaPerMpa / (1.0 + 3.0 * inv2 * inv2);
  }
  return params.l0_mm * lambda;
}

Mat3 AnalyticalRotation(const AnalyticalParameters& params) {
  if (params.rotation_deg == 0.0) return Mat3::Identity();
  const double r = params.rotation_deg * std::numbers::pi / 180.0;
  Mat3 m;
  m << std::cos(r), -std::sin(r), 0.0, std::sin(r), std::cos(r), 0.0, 0.0, 0.0, 1.0;
  return m;
}

Vec3 AnalyticalPressuresKpa(const AnalyticalParameters& params, const Vec3& tip_mm,
                            bool* in_domain) {
  // In the body's frame, where the chambers sit at DATA.md's angles.
  const Vec3 local = params.rotation_deg == 0.0
                         ? tip_mm
                         : Vec3(AnalyticalRotation(params).transpose() * tip_mm);
  const double tip[3] = {local.x(), local.y(), local.z()};
  double l[3];
  const bool ok = cc::LengthsFromTip(tip, params.d_mm, params.cap_mm, l);
  if (in_domain != nullptr) *in_domain = ok;
  Vec3 p;
  for (int i = 0; i < 3; ++i) p[i] = AnalyticalPressureKpa(params, l[i]);  // NaN if l_i <= 0
  return p;
}

Vec3 AnalyticalTipMm(const AnalyticalParameters& params, const Vec3& pressures_kpa,
                     Mat3* jacobian_mm_per_kpa) {
  double l[3], dl_dp[3], tip[3];
  for (int i = 0; i < 3; ++i) l[i] = AnalyticalLengthMm(params, pressures_kpa[i], &dl_dp[i]);
  cc::TipFromLengths(l, params.d_mm, params.cap_mm, tip);
  if (jacobian_mm_per_kpa != nullptr) {
    // Tip as a function of (lm, u, v), each linear in l (see TipFromLengths).
    const double c = params.cap_mm;
    const double lm = (l[0] + l[1] + l[2]) / 3.0;
    const double g = -2.0 / (3.0 * params.d_mm);
    double u = 0.0, v = 0.0;
    for (int i = 0; i < 3; ++i) {
      u += g * cc::kChamberCos[i] * l[i];
      v += g * cc::kChamberSin[i] * l[i];
    }
    const double s = u * u + v * v;
    const double sinc = cc::SinOverTheta(s), sinc_s = cc::SinOverThetaDs(s);
    const double vers = cc::VersOverThetaSq(s), vers_s = cc::VersOverThetaSqDs(s);
    const double a = lm * vers + c * sinc;
    const double a_s = lm * vers_s + c * sinc_s;
    const double z_s = lm * sinc_s - c * (vers + s * vers_s);
    Mat3 d_tip_d_luv;  // columns: d/d lm, d/d u, d/d v
    d_tip_d_luv << vers * u, a + 2.0 * u * u * a_s, 2.0 * u * v * a_s,  //
        vers * v, 2.0 * u * v * a_s, a + 2.0 * v * v * a_s,            //
        sinc, 2.0 * u * z_s, 2.0 * v * z_s;
    Mat3 d_luv_d_l;
    for (int i = 0; i < 3; ++i) {
      d_luv_d_l(0, i) = 1.0 / 3.0;
      d_luv_d_l(1, i) = g * cc::kChamberCos[i];
      d_luv_d_l(2, i) = g * cc::kChamberSin[i];
    }
    *jacobian_mm_per_kpa = d_tip_d_luv * d_luv_d_l * Vec3(dl_dp[0], dl_dp[1], dl_dp[2]).asDiagonal();
    if (params.rotation_deg != 0.0) *jacobian_mm_per_kpa = AnalyticalRotation(params) * *jacobian_mm_per_kpa;
  }
  const Vec3 local(tip[0], tip[1], tip[2]);
  return params.rotation_deg == 0.0 ? local : Vec3(AnalyticalRotation(params) * local);
}

namespace {

std::string DescribeParameters(const char* what, const AnalyticalParameters& p) {
  char buf[200];
  if (p.rotation_deg == 0.0) {
    std::snprintf(buf, sizeof buf, "%s (k=%.4g MPa^-1, l0=%.4g mm, d=%.4g mm, cap=%.4g mm)", what,
                  p.k_per_mpa, p.l0_mm, p.d_mm, p.cap_mm);
  } else {
    std::snprintf(buf, sizeof buf, "%s (k=%.4g MPa^-1, l0=%.4g mm, d=%.4g mm, cap=%.4g mm, rotation=%.4g deg)",
                  what, p.k_per_mpa, p.l0_mm, p.d_mm, p.cap_mm, p.rotation_deg);
  }
  return buf;
}

AnalyticalParameters CheckedParameters(const AnalyticalParameters& params) {
  std::string why;
  if (!params.IsValid(&why)) throw InputError(why);
  return params;
}

}  // namespace

AnalyticalInverseModel::AnalyticalInverseModel(const AnalyticalParameters& params,
                                               const PressureLimits& limits)
    : InverseModel(limits), params_(CheckedParameters(params)) {}

std::string AnalyticalInverseModel::name() const {
  return DescribeParameters("analytical", params_);
}

void AnalyticalInverseModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json p;
  params_.ToJson(&p);
  (*body)["parameters"] = p;
}

std::unique_ptr<AnalyticalInverseModel> AnalyticalInverseModel::FromBody(
    const nlohmann::json& body, const PressureLimits& limits, const std::string& path) {
  return std::make_unique<AnalyticalInverseModel>(
      AnalyticalParameters::FromJson(JsonMember(body, "parameters", path), path), limits);
}

InverseModel::Raw AnalyticalInverseModel::PredictRaw(const Vec3& tip_mm) const {
  Raw raw;
  bool in_domain = false;
  raw.pressures_kpa = AnalyticalPressuresKpa(params_, tip_mm, &in_domain);
  raw.reachable = in_domain && raw.pressures_kpa.allFinite();
  if (!raw.reachable) {
    // Outside the domain. Below the bending limit (theta < pi) a chamber that
    // would have to shorten to nothing gets the lower limit; beyond it every
    // chamber gets the safe (vented) pressure.
    const bool bendable = tip_mm.z() + params_.cap_mm > 0.0;
    for (int i = 0; i < 3; ++i) {
      if (!bendable) {
        raw.pressures_kpa[i] = limits().safe_kpa();
      } else if (!std::isfinite(raw.pressures_kpa[i])) {
        raw.pressures_kpa[i] = limits().min_kpa;
      }
    }
  }
  return raw;
}

AnalyticalForwardModel::AnalyticalForwardModel(const AnalyticalParameters& params)
    : params_(CheckedParameters(params)) {}

Vec3 AnalyticalForwardModel::Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa) const {
  return AnalyticalTipMm(params_, p_kpa, jacobian_mm_per_kpa);
}

void AnalyticalForwardModel::SaveBody(nlohmann::json* body) const {
  nlohmann::json p;
  params_.ToJson(&p);
  (*body)["parameters"] = p;
}

std::unique_ptr<AnalyticalForwardModel> AnalyticalForwardModel::FromBody(
    const nlohmann::json& body, const std::string& path) {
  return std::make_unique<AnalyticalForwardModel>(
      AnalyticalParameters::FromJson(JsonMember(body, "parameters", path), path));
}

}  // namespace softik
