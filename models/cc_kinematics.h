// Constant-curvature kinematics of the three-chamber actuator and the material
// law of its chambers (paper eqs. 11-21 with NOTES.md's errata), written once,
// templated on the scalar type (double, ceres::Jet); header-only, no Ceres.
//
//   double l[3];
//   bool ok = cc::LengthsFromTip(tip_mm, d_mm, cap_mm, l);   // eqs. (11)-(17)
//   cc::TipFromLengths(l, d_mm, cap_mm, tip_mm);             // exact forward
//   T p_mpa = cc::PressureMpaFromStretch(l[0] / l0, k);      // eqs. (19)-(21)
//
// The arc is described by the bending vector (u, v) = theta (cos phi, sin phi)
// and the central arc length l; every function is smooth at theta = 0 (series
// below a threshold), so Jets carry finite derivatives along the axis (x = y = 0).
// `cap_mm` is an optional rigid straight segment along the tip tangent between
// the arc's end and the marker (0: the paper's model, the arc ends at the marker).
#pragma once

#include <cmath>

namespace softik::cc {

// Chamber i at angle a_i = 90, 210, 330 deg from +x towards +y (DATA.md).
inline constexpr double kChamberCos[3] = {0.0, -0.86602540378443864676, 0.86602540378443864676};
inline constexpr double kChamberSin[3] = {1.0, -0.5, -0.5};

// Below this theta^2 the trigonometric helpers use their Taylor series.
inline constexpr double kSeriesBelowThetaSq = 0.25;

namespace internal {
template <typename T, int N>
inline T Horner(const double (&c)[N], const T& s) {
  T acc = T(c[N - 1]);
  for (int i = N - 2; i >= 0; --i) acc = acc * s + T(c[i]);
  return acc;
}
// sin(t)/t = sum (-1)^n s^n / (2n+1)!, s = t^2.
inline constexpr double kSinc[9] = {1.0,
                                    -1.0 / 6.0,
                                    1.0 / 120.0,
                                    -1.0 / 5040.0,
                                    1.0 / 362880.0,
                                    -1.0 / 39916800.0,
                                    1.0 / 6227020800.0,
                                    -1.0 / 1307674368000.0,
                                    1.0 / 355687428096000.0};
// (1 - cos t)/t^2 = sum (-1)^n s^n / (2n+2)!.
inline constexpr double kVers[9] = {1.0 / 2.0,
                                    -1.0 / 24.0,
                                    1.0 / 720.0,
                                    -1.0 / 40320.0,
                                    1.0 / 3628800.0,
                                    -1.0 / 479001600.0,
                                    1.0 / 87178291200.0,
                                    -1.0 / 20922789888000.0,
                                    1.0 / 6402373705728000.0};
// Their derivatives d/ds.
inline constexpr double kSincDs[8] = {-1.0 / 6.0,
                                      2.0 / 120.0,
                                      -3.0 / 5040.0,
                                      4.0 / 362880.0,
                                      -5.0 / 39916800.0,
                                      6.0 / 6227020800.0,
                                      -7.0 / 1307674368000.0,
                                      8.0 / 355687428096000.0};
inline constexpr double kVersDs[8] = {-1.0 / 24.0,
                                      2.0 / 720.0,
                                      -3.0 / 40320.0,
                                      4.0 / 3628800.0,
                                      -5.0 / 479001600.0,
                                      6.0 / 87178291200.0,
                                      -7.0 / 20922789888000.0,
                                      8.0 / 6402373705728000.0};
// atan(q)/q = sum (-1)^n q^(2n) / (2n+1), used for q^2 < kAtanSeriesBelow.
inline constexpr double kAtanc[6] = {1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0};
inline constexpr double kAtancSeriesBelow = 1e-4;
}  // namespace internal

// sin(theta)/theta as a function of s = theta^2 >= 0.
template <typename T>
inline T SinOverTheta(const T& s) {
  using std::sin;
  using std::sqrt;
  if (s < kSeriesBelowThetaSq) return internal::Horner(internal::kSinc, s);
  const T t = sqrt(s);
  return sin(t) / t;
}

// (1 - cos theta)/theta^2 as a function of s = theta^2 >= 0.
template <typename T>
inline T VersOverThetaSq(const T& s) {
  using std::cos;
  using std::sqrt;
  if (s < kSeriesBelowThetaSq) return internal::Horner(internal::kVers, s);
  const T t = sqrt(s);
  return (T(1.0) - cos(t)) / s;
}

// d/ds of SinOverTheta and VersOverThetaSq (for analytic Jacobians).
inline double SinOverThetaDs(double s) {
  if (s < kSeriesBelowThetaSq) return internal::Horner(internal::kSincDs, s);
  const double t = std::sqrt(s);
  return (t * std::cos(t) - std::sin(t)) / (2.0 * s * t);
}
inline double VersOverThetaSqDs(double s) {
  if (s < kSeriesBelowThetaSq) return internal::Horner(internal::kVersDs, s);
  const double t = std::sqrt(s);
  return (t * std::sin(t) - 2.0 * (1.0 - std::cos(t))) / (2.0 * s * s);
}

// Eqs. (19)-(21): the pressure (MPa) that holds a chamber at stretch
// lambda = l_i / l0 > 0, P = (lambda - lambda^-3) / k, k in MPa^-1 (eq. 22).
template <typename T>
inline T PressureMpaFromStretch(const T& lambda, const T& k_per_mpa) {
  const T inv = T(1.0) / lambda;
  return (lambda - inv * inv * inv) / k_per_mpa;
}

// The inverse of eqs. (19)-(21): the stretch lambda > 0 with
// lambda - lambda^-3 = k P. The left side is increasing and concave in lambda,
// so Newton's method started below the root (1 + kP/4, or (1 - kP)^(-1/3) when
// that is larger and kP < 0) climbs to it monotonically and quadratically.
template <typename T>
inline T StretchFromPressureMpa(const T& p_mpa, const T& k_per_mpa) {
  using std::abs;
  using std::cbrt;
  const T q = k_per_mpa * p_mpa;
  T lambda = T(1.0) + q / T(4.0);
  if (q < 0.0) {
    const T alt = T(1.0) / cbrt(T(1.0) - q);
    if (!(lambda > alt)) lambda = alt;
  }
  for (int it = 0; it < 60; ++it) {
    const T inv = T(1.0) / lambda;
    const T inv3 = inv * inv * inv;
    const T step = (lambda - inv3 - q) / (T(1.0) + T(3.0) * inv3 * inv);
    lambda -= step;
    if (!(abs(step) > 1e-15 * lambda)) {
      // One more step: converges the derivative part of a Jet as well.
      const T inv_b = T(1.0) / lambda;
      const T inv3_b = inv_b * inv_b * inv_b;
      lambda -= (lambda - inv3_b - q) / (T(1.0) + T(3.0) * inv3_b * inv_b);
      break;
    }
  }
  return lambda;
}

// The exact forward kinematics: chamber lengths l_i (mm) -> marker (mm).
// Inverting eqs. (15)-(17): l = mean(l_i), theta (cos phi, sin phi) =
// -(2 / 3d) sum_i l_i (cos a_i, sin a_i), so theta = 2 sqrt(sum l_i^2 -
// l1 l2 - l2 l3 - l1 l3) / (3d) and R = l / theta is eq. (18) with its
// erratum fixed. The arc's end is (l/theta)(1 - cos theta)(cos phi, sin phi),
// z = (l/theta) sin theta; the cap adds cap_mm along the tip tangent.
template <typename T>
inline void TipFromLengths(const T* l_mm, const T& d_mm, const T& cap_mm, T* tip_mm) {
  const T lm = (l_mm[0] + l_mm[1] + l_mm[2]) / T(3.0);
  const T g = T(-2.0) / (T(3.0) * d_mm);
  const T u = g * (kChamberCos[0] * l_mm[0] + kChamberCos[1] * l_mm[1] + kChamberCos[2] * l_mm[2]);
  const T v = g * (kChamberSin[0] * l_mm[0] + kChamberSin[1] * l_mm[1] + kChamberSin[2] * l_mm[2]);
  const T s = u * u + v * v;
  const T sinc = SinOverTheta(s);
  const T vers = VersOverThetaSq(s);
  const T a = lm * vers + cap_mm * sinc;
  tip_mm[0] = a * u;
  tip_mm[1] = a * v;
  tip_mm[2] = lm * sinc + cap_mm * (T(1.0) - s * vers);
}

// The inverse kinematics, eqs. (11)-(17) with NOTES.md's errata: the marker
// (mm) -> chamber lengths l_i (mm). phi = atan2(y, x) (eq. 11); theta =
// 2 atan2(r, z + cap) with r = sqrt(x^2 + y^2), which replaces eqs. (12) and
// (14) (tan(theta/2) = r/z when cap = 0); l = z theta / sin theta (eq. 13),
// in general l = (r^2 + z^2 - cap^2) / (rho sinc(theta/2)) with rho^2 = r^2 +
// (z + cap)^2, which tends to z - cap as theta -> 0; l_i = l - theta d
// cos(a_i - phi) (eqs. 15-17). Returns false, leaving `l_mm` filled as far as
// it could be computed, when the target is outside the model's domain: theta
// >= pi (z + cap <= 0), or a chamber length l_i <= 0.
template <typename T>
inline bool LengthsFromTip(const T* tip_mm, const T& d_mm, const T& cap_mm, T* l_mm) {
  using std::atan2;
  using std::sqrt;
  const T w = tip_mm[2] + cap_mm;
  const T r2 = tip_mm[0] * tip_mm[0] + tip_mm[1] * tip_mm[1];
  if (!(w > 0.0)) {
    for (int i = 0; i < 3; ++i) l_mm[i] = T(0.0);
    return false;
  }
  const T q2 = r2 / (w * w);
  T g;  // theta / r
  if (q2 < internal::kAtancSeriesBelow) {
    g = T(2.0) / w * internal::Horner(internal::kAtanc, q2);
  } else {
    const T r = sqrt(r2);
    g = T(2.0) * atan2(r, w) / r;
  }
  const T u = g * tip_mm[0];  // theta cos phi
  const T v = g * tip_mm[1];  // theta sin phi
  const T s = u * u + v * v;  // theta^2
  const T rho = sqrt(r2 + w * w);
  const T l = (r2 + tip_mm[2] * tip_mm[2] - cap_mm * cap_mm) / (rho * SinOverTheta(s / T(4.0)));
  bool ok = true;
  for (int i = 0; i < 3; ++i) {
    l_mm[i] = l - d_mm * (u * kChamberCos[i] + v * kChamberSin[i]);
    if (!(l_mm[i] > 0.0)) ok = false;
  }
  return ok;
}

}  // namespace softik::cc
