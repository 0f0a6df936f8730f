// The elongation fit: recovers k and l0 from data made by the paper's law
// itself (to 0.1 %), within 2 % under noise and outliers, standard errors,
// eq. (22), the residual's derivatives (ceres::GradientChecker), Fig. 9's
// curve, and its refusals of bad input.
#include "calibration/elongation_fit.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibration/elongation_residual.h"
#include "core/error.h"

namespace softik {
namespace {

constexpr double kPaperK = 2.128;

struct ElongRun {
  std::vector<double> p, l;
};

// 0..200 kPa in steps of 20, `reps` repetitions, lengths by the exact
// inverse of eqs. (19)-(21), plus Gaussian noise on the length.
ElongRun MakeRun(double k, double l0, int reps, double noise_mm, std::uint64_t seed) {
  AnalyticalParameters law;
  law.k_per_mpa = k;
  law.l0_mm = l0;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  ElongRun run;
  for (int r = 0; r < reps; ++r) {
    for (double p = 0; p <= 200.0 + 1e-9; p += 20.0) {
      run.p.push_back(p);
      run.l.push_back(AnalyticalLengthMm(law, p) + (noise_mm > 0 ? noise(rng) : 0.0));
    }
  }
  return run;
}

TEST(ElongationFit, RecoversThePapersLawExactly) {
  for (double l0 : {210.0, 190.0}) {
    for (auto loss : {CalibrationOptions::Loss::kNone, CalibrationOptions::Loss::kHuber,
                      CalibrationOptions::Loss::kCauchy}) {
      const ElongRun run = MakeRun(kPaperK, l0, 5, 0.0, 1);
      CalibrationOptions o;
      o.loss = loss;
      o.geometry.k_per_mpa = 1.0;  // a poor start on purpose
      o.geometry.l0_mm = 150.0;
      const CalibrationResult r = CalibrateElongation(run.p, run.l, o);
      EXPECT_NEAR(r.parameters.k_per_mpa, kPaperK, 1e-3 * kPaperK) << ToString(loss);
      EXPECT_NEAR(r.parameters.l0_mm, l0, 1e-3 * l0) << ToString(loss);
      EXPECT_LT(r.rms_residual_kpa, 1e-6);
      EXPECT_LT(r.k_stderr_per_mpa, 1e-6);
      EXPECT_EQ(r.n, 55);
      EXPECT_EQ(r.residuals_kpa.size(), 55u);
    }
  }
}

TEST(ElongationFit, StaysWithinTwoPercentUnderNoise) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ElongRun run = MakeRun(kPaperK, 210.0, 5, 0.3, seed);  // the camera's 0.3 mm
    const CalibrationResult r = CalibrateElongation(run.p, run.l, CalibrationOptions{});
    EXPECT_NEAR(r.parameters.k_per_mpa, kPaperK, 0.02 * kPaperK) << seed;
    EXPECT_NEAR(r.parameters.l0_mm, 210.0, 0.02 * 210.0) << seed;
    // The standard errors are meaningful: positive and covering the truth.
    EXPECT_GT(r.k_stderr_per_mpa, 0.0);
    EXPECT_GT(r.l0_stderr_mm, 0.0);
    EXPECT_LT(std::abs(r.parameters.k_per_mpa - kPaperK), 5 * r.k_stderr_per_mpa) << seed;
    EXPECT_LT(std::abs(r.parameters.l0_mm - 210.0), 5 * r.l0_stderr_mm) << seed;
    EXPECT_GT(r.rms_residual_kpa, 0.1);
  }
}

TEST(ElongationFit, RobustLossResistsOutliers) {
  ElongRun run = MakeRun(kPaperK, 210.0, 5, 0.3, 3);
  run.l[7] += 15.0;   // gross tracking errors
  run.l[30] -= 12.0;
  CalibrationOptions robust;
  robust.loss = CalibrationOptions::Loss::kCauchy;
  robust.loss_scale_kpa = 3.0;
  CalibrationOptions plain;
  plain.loss = CalibrationOptions::Loss::kNone;
  const double k_robust = CalibrateElongation(run.p, run.l, robust).parameters.k_per_mpa;
  const double k_plain = CalibrateElongation(run.p, run.l, plain).parameters.k_per_mpa;
  EXPECT_NEAR(k_robust, kPaperK, 0.02 * kPaperK);
  EXPECT_LT(std::abs(k_robust - kPaperK), std::abs(k_plain - kPaperK));
}

TEST(ElongationFit, FixedL0AndMu0ByEq22) {
  const ElongRun run = MakeRun(kPaperK, 210.0, 1, 0.0, 1);
  CalibrationOptions o;
  o.fit_l0 = false;
  o.geometry.l0_mm = 210.0;
  o.geometry.chamber_area_mm2 = 2.547;
  o.geometry.projected_area_mm2 = 1.0;
  const CalibrationResult r = CalibrateElongation(run.p, run.l, o);
  EXPECT_EQ(r.parameters.l0_mm, 210.0);
  EXPECT_EQ(r.l0_stderr_mm, 0.0);
  EXPECT_NEAR(r.parameters.k_per_mpa, kPaperK, 1e-9);
  EXPECT_NEAR(r.mu0_mpa, 1.197, 1e-3);  // NOTES.md erratum 6
  EXPECT_NE(r.BriefReport().find("mu0"), std::string::npos);
}

TEST(ElongationFit, TakesLengthsFromZMinusTheCap) {
  const ElongRun run = MakeRun(kPaperK, 190.0, 2, 0.0, 1);
  SampleFile file;
  for (std::size_t i = 0; i < run.p.size(); ++i) {
    SampleRow row;
    row.pressures_kpa = Vec3::Constant(run.p[i]);
    row.tip_mm = Vec3(0.01, -0.02, run.l[i] + 20.0);
    file.rows.push_back(row);
  }
  CalibrationOptions o;
  o.geometry.cap_mm = 20.0;
  const CalibrationResult r = CalibrateElongation(file, o);
  EXPECT_NEAR(r.parameters.l0_mm, 190.0, 1e-6);
  EXPECT_EQ(r.parameters.cap_mm, 20.0);
  o.geometry.cap_mm = 0.0;  // the paper's model: the whole 210 mm bends
  EXPECT_NEAR(CalibrateElongation(file, o).parameters.l0_mm, 210.0, 1.0);
}

TEST(ElongationFit, ResidualPassesCeresGradientChecker) {
  ceres::AutoDiffCostFunction<ElongationResidual, 1, 1, 1> cost(
      new ElongationResidual{120.0, 221.0});
  ceres::NumericDiffOptions nd;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, nd);
  for (double k : {0.5, 2.128, 7.0}) {
    for (double l0 : {180.0, 210.0}) {
      const double* params[] = {&k, &l0};
      // No ProbeResults: its Eigen matrices are allocated inside Ceres, and an
      // AddressSanitizer build of this file would free them with Eigen's
      // handmade aligned free.
      EXPECT_TRUE(checker.Probe(params, 1e-7, nullptr)) << k << " " << l0;
    }
  }
  // And by hand: d r / d k = -r_p / k, with r_p the predicted pressure.
  const double k = 2.0, l0 = 200.0;
  double res = 0;
  ElongationResidual{100.0, 215.0}(&k, &l0, &res);
  const double lambda = 215.0 / 200.0;
  EXPECT_NEAR(res, 1000.0 * (lambda - std::pow(lambda, -3)) / 2.0 - 100.0, 1e-9);
}

TEST(ElongationFit, Fig9CurveFollowsTheFit) {
  const ElongRun run = MakeRun(kPaperK, 210.0, 1, 0.2, 4);
  const CalibrationResult r = CalibrateElongation(run.p, run.l, CalibrationOptions{});
  const ElongationCurve c = MakeElongationCurve(r, 11);
  ASSERT_EQ(c.curve_pressure_kpa.size(), 11u);
  EXPECT_EQ(c.data_length_mm, run.l);
  EXPECT_DOUBLE_EQ(c.curve_pressure_kpa.front(), 0.0);
  EXPECT_DOUBLE_EQ(c.curve_pressure_kpa.back(), 200.0);
  for (std::size_t i = 1; i < c.curve_length_mm.size(); ++i) {
    EXPECT_GT(c.curve_length_mm[i], c.curve_length_mm[i - 1]);
  }
  // Each curve point holds the law: pressure from its length is its pressure.
  for (std::size_t i = 0; i < c.curve_length_mm.size(); ++i) {
    EXPECT_NEAR(AnalyticalPressureKpa(r.parameters, c.curve_length_mm[i]),
                c.curve_pressure_kpa[i], 1e-9);
  }
  EXPECT_THROW(MakeElongationCurve(r, 1), Error);
}

TEST(ElongationFit, RefusesBadInput) {
  CalibrationOptions o;
  EXPECT_THROW(CalibrateElongation({0, 20}, {210, 212}, o), Error);  // too few rows
  EXPECT_THROW(CalibrateElongation({0, 20, 40}, {210, 212}, o), Error);
  EXPECT_THROW(CalibrateElongation({0, 20, 40}, {210, -1, 215}, o), Error);
  EXPECT_THROW(CalibrateElongation({50, 50, 50}, {210, 211, 212}, o), Error);
  EXPECT_THROW(CalibrateElongation({0, 20, NAN}, {210, 211, 212}, o), Error);
  o.loss_scale_kpa = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(CalibrateElongation({0, 20, 40}, {210, 212, 214}, o), Error);
  o = {};
  o.k_min_per_mpa = 5;
  o.k_max_per_mpa = 1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(ParseLoss("cauchy"), CalibrationOptions::Loss::kCauchy);
  EXPECT_THROW(ParseLoss("l1"), Error);
  try {
    CalibrateElongation({0, 20, 40}, {210, 212}, CalibrationOptions{});
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
}

TEST(ElongationFit, DataThatCannotIdentifyTheParametersIsAnInputError) {
  const auto kind_of = [](const std::vector<double>& p, const std::vector<double>& l,
                          const CalibrationOptions& o) {
    try {
      CalibrateElongation(p, l, o);
    } catch (const Error& e) {
      return e.kind();
    }
    ADD_FAILURE() << "expected an Error";
    return ErrorKind::kRuntime;
  };
  CalibrationOptions o;
  EXPECT_EQ(kind_of({0, 20, 40, 60}, {215, 215, 215, 215}, o), ErrorKind::kInput);  // lengths equal
  EXPECT_EQ(kind_of({50, 50, 50}, {210, 211, 212}, o), ErrorKind::kInput);           // pressures equal
  // l0 fixed, every length at l0: no stretch, so k is not identified.
  o.fit_l0 = false;
  EXPECT_EQ(kind_of({0, 20, 40}, {o.geometry.l0_mm, o.geometry.l0_mm, o.geometry.l0_mm}, o),
            ErrorKind::kInput);
}

}  // namespace
}  // namespace softik
