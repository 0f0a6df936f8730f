// A smoothing tensor-product cubic B-spline forward model, pressures (kPa)
// -> tip (mm), with its analytic Jacobian: the forward model of
// `softik train --model inversion --forward spline`, inverted by
// InversionModel. Uniform knots over a box of pressures, `intervals` spans
// per chamber, so (intervals + 3)^3 coefficients per tip axis; at any
// pressure 4 x 4 x 4 of them are non-zero. The fit (smoothing by
// cross-validation) is solvers/spline_fit.h; this is the evaluation and the
// model file body.
//
//   SplineForwardModel f(box, coefficients);   // or FitSplineForward(...)
//   Mat3 j;
//   Vec3 tip = f.Tip(Vec3(80, 40, 0), &j);     // mm, and mm/kPa
#pragma once

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "models/inverse_model.h"

namespace softik {

// The knot box: per chamber, uniform knots from min_kpa to max_kpa in
// `intervals` spans (the cubic B-spline basis adds 3 functions per axis).
struct SplineBox {
  Vec3 min_kpa = Vec3::Zero();
  Vec3 max_kpa = Vec3::Constant(200.0);
  int intervals = 5;

  static constexpr int kMaxIntervals = 16;
  int basis_per_axis() const { return intervals + 3; }
  int coefficients() const { return basis_per_axis() * basis_per_axis() * basis_per_axis(); }
  // Finite bounds with min < max and intervals in [1, kMaxIntervals].
  bool IsValid(std::string* error) const;
};

// The 4 non-zero uniform cubic B-spline basis values at `x` on one axis and
// their derivatives d/dx, with the index of the first. `x` outside
// [lo, hi] is clamped to it (the spline is constant beyond its box).
struct SplineAxisBasis {
  int first = 0;
  std::array<double, 4> value{};
  std::array<double, 4> derivative{};  // per kPa
};
SplineAxisBasis EvaluateSplineAxis(double x, double lo, double hi, int intervals);

class SplineForwardModel final : public ForwardModel {
 public:
  // coefficients[axis] (x, y, z) holds box.coefficients() values, index
  // (i1 * n + i2) * n + i3 for basis i1, i2, i3 of chambers 1, 2, 3 (n =
  // basis_per_axis). Throws an input Error for a bad box or wrong sizes.
  SplineForwardModel(const SplineBox& box, std::array<std::vector<double>, 3> coefficients);

  std::string_view kind() const override { return "spline"; }
  Vec3 Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa = nullptr) const override;
  const SplineBox& box() const { return box_; }
  const std::array<std::vector<double>, 3>& coefficients() const { return coefficients_; }

  // Body: {"box_min_kpa": [3], "box_max_kpa": [3], "intervals": n,
  // "coefficients": [[x...], [y...], [z...]]}.
  void SaveBody(nlohmann::json* body) const override;
  // Reads what SaveBody wrote; an input Error naming `path` and the JSON
  // pointer for a malformed body or coefficients beyond kMaxSplineCoefficientMm.
  static std::unique_ptr<SplineForwardModel> FromBody(const nlohmann::json& body, const std::string& path);

 private:
  SplineBox box_;
  std::array<std::vector<double>, 3> coefficients_;
};

// No tip coordinate of a physical actuator is beyond this, mm: a model file
// with larger coefficients is refused.
inline constexpr double kMaxSplineCoefficientMm = 1e5;

}  // namespace softik
