#include "core/types.h"

#include <charconv>
#include <cmath>

#include "core/error.h"

namespace softik {

bool PressureLimits::IsValid(std::string* error) const {
  if (!std::isfinite(min_kpa) || !std::isfinite(max_kpa)) {
    if (error) *error = "pressure limits must be finite";
    return false;
  }
  if (!(min_kpa < max_kpa)) {
    if (error) *error = "pressure limits need MIN < MAX";
    return false;
  }
  return true;
}

bool PressureLimits::IsPhysical(std::string* error) const {
  if (!IsValid(error)) return false;
  if (min_kpa < kLowestLimitKpa || max_kpa > kHighestLimitKpa) {
    if (error) {
      *error = "pressure limits " + ToString() + " kPa reach beyond the physical range " +
               PressureLimits{kLowestLimitKpa, kHighestLimitKpa}.ToString() +
               " kPa (gauge: vacuum to 10 bar)";
    }
    return false;
  }
  return true;
}

bool PressureLimits::Contains(const Vec3& p) const {
  for (int i = 0; i < 3; ++i) {
    if (!(p[i] >= min_kpa && p[i] <= max_kpa)) return false;
  }
  return true;
}

double PressureLimits::safe_kpa() const {
  if (min_kpa > 0.0) return min_kpa;
  if (max_kpa < 0.0) return max_kpa;
  return 0.0;
}

Vec3 PressureLimits::Clamp(const Vec3& p) const {
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    out[i] = std::isnan(p[i]) ? safe_kpa() : std::min(max_kpa, std::max(min_kpa, p[i]));
  }
  return out;
}

std::string PressureLimits::ToString() const {
  char buf[64];
  auto r1 = std::to_chars(buf, buf + 30, min_kpa);
  *r1.ptr = ':';
  auto r2 = std::to_chars(r1.ptr + 1, buf + 63, max_kpa);
  return std::string(buf, r2.ptr);
}

static bool ParseDouble(std::string_view s, double* out) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(*out);
}

PressureLimits ParseLimits(std::string_view text, std::string_view what) {
  const auto colon = text.find(':');
  PressureLimits limits;
  if (colon == std::string_view::npos || !ParseDouble(text.substr(0, colon), &limits.min_kpa) ||
      !ParseDouble(text.substr(colon + 1), &limits.max_kpa)) {
    throw InputError(std::string(what) + ": expected MIN:MAX in kPa, got '" + std::string(text) +
                     "'");
  }
  std::string why;
  if (!limits.IsPhysical(&why)) throw InputError(std::string(what) + ": " + why);
  return limits;
}

std::string_view ToString(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::kOk: return "ok";
    case PredictionStatus::kClamped: return "clamped";
    case PredictionStatus::kUnreachable: return "unreachable";
  }
  return "unreachable";
}

bool ParseStatus(std::string_view text, PredictionStatus* status) {
  for (auto s : {PredictionStatus::kOk, PredictionStatus::kClamped, PredictionStatus::kUnreachable}) {
    if (text == ToString(s)) {
      *status = s;
      return true;
    }
  }
  return false;
}

Prediction ApplyLimits(const PressureLimits& limits, const Vec3& raw, bool reachable,
                       double tolerance_kpa) {
  Prediction out;
  out.pressures_kpa = limits.Clamp(raw);
  if (!reachable || !raw.allFinite()) {
    out.status = PredictionStatus::kUnreachable;
    return out;
  }
  for (int i = 0; i < 3; ++i) {
    if (raw[i] < limits.min_kpa - tolerance_kpa || raw[i] > limits.max_kpa + tolerance_kpa) {
      out.status = PredictionStatus::kClamped;
    }
  }
  return out;
}

}  // namespace softik
