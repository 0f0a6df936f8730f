// The residual of one elongation row for the calibration's Ceres problem (and
// for tests that check its derivatives): eqs. (19)-(21) with k and l0 as
// parameters. Templated for ceres::Jet; header-only and free of Ceres.
//
//   ceres::AutoDiffCostFunction<ElongationResidual, 1, 1, 1>(new ElongationResidual{p, l});
#pragma once

#include "models/cc_kinematics.h"

namespace softik {

struct ElongationResidual {
  double pressure_kpa;  // commanded
  double length_mm;     // measured chamber length (z_mm - cap_mm), > 0

  // residual (kPa) = 1000 (lambda - lambda^-3) / k - pressure_kpa with
  // lambda = length_mm / l0_mm, k in MPa^-1.
  template <typename T>
  bool operator()(const T* k_per_mpa, const T* l0_mm, T* residual_kpa) const {
    const T lambda = T(length_mm) / l0_mm[0];
    residual_kpa[0] =
        T(1000.0) * cc::PressureMpaFromStretch(lambda, k_per_mpa[0]) - T(pressure_kpa);
    return true;
  }
};

}  // namespace softik
