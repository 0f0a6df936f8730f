// Units, vectors and the pressure-limits policy shared by every part of softik.
// Pressures are gauge kPa, positions mm, time s (DATA.md). The limits policy
// (ApplyLimits) is the one place that decides what pressure may leave a model.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

namespace softik {

using Vec3 = Eigen::Vector3d;  // a tip (x, y, z mm) or three chamber pressures (kPa)
using Mat3 = Eigen::Matrix3d;

// The widest pressure limits softik accepts from a user or a file (--limits,
// a model file's limits): a gauge pressure cannot be below vacuum
// (-101.325 kPa), and 1000 kPa (10 bar, five times the paper's rig) is beyond
// the supply of any pneumatic soft actuator softik models. A rig may bound
// them further (the simulated rig's configuration: hw/README.md).
inline constexpr double kLowestLimitKpa = -101.325;
inline constexpr double kHighestLimitKpa = 1000.0;

// Pressure limits [min_kpa, max_kpa]; the paper's rig: 0 to 200 kPa.
struct PressureLimits {
  double min_kpa = 0.0;
  double max_kpa = 200.0;

  // True when min < max and both are finite; otherwise names the violation.
  bool IsValid(std::string* error) const;
  // IsValid and within [kLowestLimitKpa, kHighestLimitKpa].
  bool IsPhysical(std::string* error) const;
  double span_kpa() const { return max_kpa - min_kpa; }
  // True when every component is within [min_kpa, max_kpa] (NaN is not).
  bool Contains(const Vec3& p_kpa) const;
  // Componentwise clip to the limits; NaN becomes the safe pressure.
  Vec3 Clamp(const Vec3& p_kpa) const;
  // The pressure to fall back on when a model has no answer: 0 kPa (vented)
  // when the limits allow it, else the limit nearest to it.
  double safe_kpa() const;
  // "0:200"
  std::string ToString() const;
};

// Parses "MIN:MAX" in kPa; throws an input Error naming `what` when malformed,
// invalid or not physical (IsPhysical).
PressureLimits ParseLimits(std::string_view text, std::string_view what = "--limits");

enum class PredictionStatus { kOk, kClamped, kUnreachable };
std::string_view ToString(PredictionStatus status);
// Parses "ok", "clamped", "unreachable"; returns false otherwise.
bool ParseStatus(std::string_view text, PredictionStatus* status);

// Pressures a model hands out, always within the limits it was made with.
struct Prediction {
  Vec3 pressures_kpa = Vec3::Zero();
  PredictionStatus status = PredictionStatus::kOk;
};

// The limits policy. `raw_kpa` is what a model computed; `reachable` is the
// model's own verdict (false: no pressures within the limits reach the target
// within its tolerance). The result is clipped to the limits; status is
// unreachable if !reachable or raw is not finite, else clamped if any
// component was more than `tolerance_kpa` outside, else ok.
Prediction ApplyLimits(const PressureLimits& limits, const Vec3& raw_kpa, bool reachable,
                       double tolerance_kpa = 1e-9);

}  // namespace softik
