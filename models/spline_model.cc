#include "models/spline_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/model_file.h"

namespace softik {

bool SplineBox::IsValid(std::string* error) const {
  if (!min_kpa.allFinite() || !max_kpa.allFinite() || (max_kpa - min_kpa).minCoeff() <= 0.0) {
    *error = "spline box: finite bounds with min < max on every chamber";
    return false;
  }
  if (intervals < 1 || intervals > kMaxIntervals) {
    *error = "spline box: intervals must be in [1, " + std::to_string(kMaxIntervals) + "]";
    return false;
  }
  return true;
}

SplineAxisBasis EvaluateSplineAxis(double x, double lo, double hi, int intervals) {
  SplineAxisBasis b;
  const double h = (hi - lo) / intervals;
  const bool inside = x >= lo && x <= hi;
  const double u = (std::clamp(x, lo, hi) - lo) / h;
  const int span = std::clamp(static_cast<int>(std::floor(u)), 0, intervals - 1);
  const double t = u - span, s = 1.0 - t;
  b.first = span;
  b.value = {s * s * s / 6.0, (3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0,
             (-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0, t * t * t / 6.0};
  if (inside) {
    b.derivative = {-0.5 * s * s / h, (1.5 * t * t - 2.0 * t) / h, (-1.5 * t * t + t + 0.5) / h,
                    0.5 * t * t / h};
  }
  return b;
}

SplineForwardModel::SplineForwardModel(const SplineBox& box, std::array<std::vector<double>, 3> coefficients)
    : box_(box), coefficients_(std::move(coefficients)) {
  std::string why;
  if (!box_.IsValid(&why)) throw InputError(why);
  for (const auto& c : coefficients_) {
    if (c.size() != static_cast<std::size_t>(box_.coefficients())) {
      throw InputError("spline: " + std::to_string(box_.coefficients()) + " coefficients per axis expected, got " +
                       std::to_string(c.size()));
    }
  }
}

Vec3 SplineForwardModel::Tip(const Vec3& p_kpa, Mat3* jacobian_mm_per_kpa) const {
  const int n = box_.basis_per_axis();
  SplineAxisBasis b[3];
  for (int k = 0; k < 3; ++k) b[k] = EvaluateSplineAxis(p_kpa[k], box_.min_kpa[k], box_.max_kpa[k], box_.intervals);
  Vec3 tip = Vec3::Zero();
  Mat3 jac = Mat3::Zero();
  for (int a = 0; a < 4; ++a) {
    for (int c = 0; c < 4; ++c) {
      const int row = ((b[0].first + a) * n + (b[1].first + c)) * n + b[2].first;
      for (int e = 0; e < 4; ++e) {
        const double w = b[0].value[a] * b[1].value[c] * b[2].value[e];
        const double d1 = b[0].derivative[a] * b[1].value[c] * b[2].value[e];
        const double d2 = b[0].value[a] * b[1].derivative[c] * b[2].value[e];
        const double d3 = b[0].value[a] * b[1].value[c] * b[2].derivative[e];
        for (int axis = 0; axis < 3; ++axis) {
          const double coef = coefficients_[axis][static_cast<std::size_t>(row + e)];
          tip[axis] += w * coef;
          jac(axis, 0) += d1 * coef;
          jac(axis, 1) += d2 * coef;
          jac(axis, 2) += d3 * coef;
        }
      }
    }
  }
  if (jacobian_mm_per_kpa != nullptr) *jacobian_mm_per_kpa = jac;
  return tip;
}

void SplineForwardModel::SaveBody(nlohmann::json* body) const {
  (*body)["box_min_kpa"] = {box_.min_kpa[0], box_.min_kpa[1], box_.min_kpa[2]};
  (*body)["box_max_kpa"] = {box_.max_kpa[0], box_.max_kpa[1], box_.max_kpa[2]};
  (*body)["intervals"] = box_.intervals;
  nlohmann::json c = nlohmann::json::array();
  for (const auto& axis : coefficients_) c.push_back(axis);
  (*body)["coefficients"] = c;
}

namespace {

Vec3 ReadBound(const nlohmann::json& body, const char* key, const std::string& path) {
  const auto& a = JsonMember(body, key, path);
  if (!a.is_array() || a.size() != 3) throw ModelFileError(path, body, key, "must be an array of 3 numbers");
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const auto& x = a[static_cast<std::size_t>(k)];
    if (!x.is_number() || !(x.get<double>() >= kLowestLimitKpa && x.get<double>() <= kHighestLimitKpa)) {
      throw ModelFileError(path, x, nullptr, "must be a pressure in [-101.325, 1000] kPa");
    }
    v[k] = x.get<double>();
  }
  return v;
}

}  // namespace

std::unique_ptr<SplineForwardModel> SplineForwardModel::FromBody(const nlohmann::json& body,
                                                                 const std::string& path) {
  SplineBox box;
  box.min_kpa = ReadBound(body, "box_min_kpa", path);
  box.max_kpa = ReadBound(body, "box_max_kpa", path);
  const auto& iv = JsonMember(body, "intervals", path);
  if (!iv.is_number_integer() || iv.get<long>() < 1 || iv.get<long>() > SplineBox::kMaxIntervals) {
    throw ModelFileError(path, body, "intervals",
                         "must be an integer in [1, " + std::to_string(SplineBox::kMaxIntervals) + "]");
  }
  box.intervals = iv.get<int>();
  if (std::string why; !box.IsValid(&why)) throw ModelFileError(path, body, "box_max_kpa", why);
  const auto& c = JsonMember(body, "coefficients", path);
  const std::size_t n = static_cast<std::size_t>(box.coefficients());
  if (!c.is_array() || c.size() != 3) {
    throw ModelFileError(path, body, "coefficients", "must be 3 arrays (x, y, z) of " + std::to_string(n) + " numbers");
  }
  std::array<std::vector<double>, 3> coefficients;
  for (std::size_t axis = 0; axis < 3; ++axis) {
    const auto& a = c[axis];
    if (!a.is_array() || a.size() != n) {
      throw ModelFileError(path, a, nullptr, "must be an array of " + std::to_string(n) + " numbers");
    }
    coefficients[axis].reserve(n);
    for (const auto& x : a) {
      if (!x.is_number() || !std::isfinite(x.get<double>()) || std::abs(x.get<double>()) > kMaxSplineCoefficientMm) {
        throw ModelFileError(path, x, nullptr, "must be a finite number of magnitude at most 1e5 mm");
      }
      coefficients[axis].push_back(x.get<double>());
    }
  }
  return std::make_unique<SplineForwardModel>(box, std::move(coefficients));
}

}  // namespace softik
