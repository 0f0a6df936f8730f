// Rotations for the rod model (hw/rod.cc): the skew matrix, the exponential
// of SO(3) and its right Jacobian. Private to hw/ and not installed.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace softik::so3 {

// The skew matrix of v: Hat(v) w = v x w.
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Rodrigues' formula: exp of the skew matrix of phi.
inline Eigen::Matrix3d Exp(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d k = Hat(phi);
  double a, b;  // sin(t)/t, (1 - cos t)/t^2
  if (t2 < 1e-12) {
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  return Eigen::Matrix3d::Identity() + a * k + b * k * k;
}

// Right Jacobian of SO(3): Exp(phi + delta) ~ Exp(phi) Exp(Jr(phi) delta).
inline Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d k = Hat(phi);
  double b, c;  // (1 - cos t)/t^2, (t - sin t)/t^3
  if (t2 < 1e-12) {
    b = 0.5 - t2 / 24.0;
    c = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    b = (1.0 - std::cos(t)) / t2;
    c = (t - std::sin(t)) / (t2 * t);
  }
  return Eigen::Matrix3d::Identity() - b * k + c * k * k;
}

}  // namespace softik::so3
