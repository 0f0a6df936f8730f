// The rod physics of the simulated rig: Jacobian, equilibrium, symmetry,
// bending directions, the tuned magnitudes, linear limits and convergence.
#include "hw/rod.h"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "hw/collect.h"

namespace softik {
namespace {

constexpr double kPi = std::numbers::pi;

double TipAngleDeg(const RodSolution& s) { return std::acos(s.tip_frame(2, 2)) * 180.0 / kPi; }

TEST(RodTest, AnalyticJacobianMatchesFiniteDifferences) {
  RigConfig config;
  config.solver.elements = 8;
  RodModel rod(config, MakeBuild(config));
  Eigen::VectorXd q = rod.StraightState();
  for (int i = 0; i < q.size(); ++i) {
    q[i] += (i < 24 ? 0.004 : 0.02) * std::sin(1.7 * i + 0.3);
  }
  const Vec3 p(150, 30, 80);
  Eigen::VectorXd r;
  Eigen::MatrixXd jac;
  ASSERT_TRUE(rod.Evaluate(q, p, &r, &jac));
  for (int i = 0; i < q.size(); ++i) {
    const double h = 1e-6;
    Eigen::VectorXd qp = q, qm = q, rp, rm;
    qp[i] += h;
    qm[i] -= h;
    ASSERT_TRUE(rod.Evaluate(qp, p, &rp, nullptr));
    ASSERT_TRUE(rod.Evaluate(qm, p, &rm, nullptr));
    const Eigen::VectorXd fd = (rp - rm) / (2.0 * h);
    for (int k = 0; k < q.size(); ++k) {
      EXPECT_NEAR(jac(k, i), fd[k], 1e-5 * (1.0 + std::abs(fd[k]))) << "row " << k << " col " << i;
    }
  }
}

TEST(RodTest, EquilibriumResidualsAreSmall) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  for (const Vec3& p : {Vec3(0, 0, 0), Vec3(200, 0, 0), Vec3(200, 200, 200), Vec3(0, 120, 40),
                        Vec3(200, 200, 0)}) {
    const RodSolution& s = rod.Solve(p);
    EXPECT_LT(s.max_moment_residual_nmm, config.solver.moment_tol_nmm) << p.transpose();
    EXPECT_LT(s.max_force_residual_n, config.solver.force_tol_n) << p.transpose();
    // Independent check: the residual recomputed from the returned state.
    Eigen::VectorXd r;
    ASSERT_TRUE(rod.Evaluate(rod.state(), p, &r, nullptr));
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(RodTest, SymmetricBuildDoesNotBendUnderEqualPressures) {
  const RigConfig config = RigConfig().Symmetric();
  RodModel rod(config, MakeBuild(config));
  for (double p = 0; p <= 200; p += 40) {
    const RodSolution& s = rod.Solve(Vec3::Constant(p));
    EXPECT_NEAR(s.marker_mm.x(), 0.0, 1e-9) << p;
    EXPECT_NEAR(s.marker_mm.y(), 0.0, 1e-9) << p;
  }
}

TEST(RodTest, AsymmetricBuildBendsSlightlyUnderEqualPressures) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  const Vec3 tip = rod.Solve(Vec3::Constant(200)).marker_mm;
  const double lateral = std::hypot(tip.x(), tip.y());
  EXPECT_GT(lateral, 0.5);   // a real build is never perfectly straight
  EXPECT_LT(lateral, 20.0);  // but a few percent asymmetry is no chamber
}

TEST(RodTest, EachChamberBendsAwayFromItsAngle) {
  for (const RigConfig& config : {RigConfig().Symmetric(), RigConfig()}) {
    const double tol_deg = config.build.angle_max_deg > 0 ? 8.0 : 1e-6;
    RodModel rod(config, MakeBuild(config));
    for (int i = 0; i < 3; ++i) {
      Vec3 p = Vec3::Zero();
      p[i] = 120.0;
      rod.Reset();
      const Vec3 tip = rod.Solve(p).marker_mm;
      const double a = config.geometry.chamber_angles_deg[i] * kPi / 180.0;
      const double tip_dir = std::atan2(tip.y(), tip.x());
      const double away = std::atan2(-std::sin(a), -std::cos(a));
      double diff = std::abs(std::remainder(tip_dir - away, 2.0 * kPi)) * 180.0 / kPi;
      EXPECT_LT(diff, tol_deg) << "chamber " << i + 1;
    }
  }
  // DATA.md: chamber 1 alone bends the tip towards -y.
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  EXPECT_LT(rod.Solve(Vec3(200, 0, 0)).marker_mm.y(), -50.0);
}

TEST(RodTest, MagnitudesMatchThePaperRig) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  const double rest = rod.Solve(Vec3::Zero()).body_tip_mm.z();
  EXPECT_NEAR(rod.Solve(Vec3::Zero()).marker_mm.norm(), 210.0, 2.0);
  const double stretched = rod.Solve(Vec3::Constant(200)).body_tip_mm.z();
  const double elongation = (stretched - rest) / config.geometry.body_length_mm;
  EXPECT_GT(elongation, 0.10);
  EXPECT_LT(elongation, 0.15);
  for (int i = 0; i < 3; ++i) {
    Vec3 p = Vec3::Zero();
    p[i] = 200.0;
    const double angle = TipAngleDeg(rod.Solve(p));
    EXPECT_GT(angle, 50.0) << "chamber " << i + 1;
    EXPECT_LT(angle, 80.0) << "chamber " << i + 1;
  }
}

// Small loads: the linear beam results with E = 6 C1 (Yeoh at lambda = 1),
// I and A of the body disc minus the chambers.
TEST(RodTest, SmallPressuresMatchLinearBeamTheory) {
  RigConfig config = RigConfig().Symmetric();
  config.material.gravity_m_s2 = 0.0;
  const RigGeometry& g = config.geometry;
  RodModel rod(config, MakeBuild(config));
  const double e = 6.0 * config.material.yeoh_c1_mpa;
  const double r4 = std::pow(g.chamber_radius_mm, 4);
  const double inertia = kPi * std::pow(g.body_radius_mm, 4) / 4.0 -
                         3.0 * (kPi * r4 / 4.0 + g.chamber_area_mm2() * g.chamber_offset_mm *
                                                     g.chamber_offset_mm / 2.0);
  const double p_mpa = 0.5e-3;  // 0.5 kPa
  rod.Solve(Vec3(0.5, 0, 0));
  const double kappa = p_mpa * g.chamber_area_mm2() * g.chamber_offset_mm / (e * inertia);
  for (double k : rod.BendingCurvatures(rod.state())) EXPECT_NEAR(k, kappa, 2e-3 * kappa);
  rod.Solve(Vec3::Constant(0.5));
  const double strain = 3.0 * p_mpa * g.chamber_area_mm2() / (e * g.body_area_mm2());
  const double z = rod.Shape(rod.state()).body_tip_mm.z();
  EXPECT_NEAR(z / g.body_length_mm - 1.0, strain, 2e-3 * strain);
}

// Without gravity every section carries the same load, so the rod bends at
// constant curvature, the analytical model's assumption; gravity breaks it.
TEST(RodTest, ConstantCurvatureOnlyWithoutGravity) {
  RigConfig config;
  config.material.gravity_m_s2 = 0.0;
  RodModel weightless(config, MakeBuild(config));
  weightless.Solve(Vec3(200, 0, 0));
  const auto k0 = weightless.BendingCurvatures(weightless.state());
  for (double k : k0) EXPECT_NEAR(k, k0.front(), 1e-3 * k0.front());
  RodModel hanging(RigConfig(), MakeBuild(RigConfig()));
  hanging.Solve(Vec3(200, 0, 0));
  const auto k1 = hanging.BendingCurvatures(hanging.state());
  EXPECT_GT(k1.back() / k1.front(), 1.5);  // gravity straightens the base more
}

TEST(RodTest, DiscretisationErrorIsBelowCameraNoise) {
  RigConfig coarse, fine;
  fine.solver.elements = 80;
  RodModel a(coarse, MakeBuild(coarse)), b(fine, MakeBuild(fine));
  for (const Vec3& p : {Vec3(200, 0, 0), Vec3(200, 200, 0), Vec3(40, 160, 120)}) {
    EXPECT_LT((a.Solve(p).marker_mm - b.Solve(p).marker_mm).norm(), 0.1) << p.transpose();
  }
}

TEST(RodTest, ConvergesEverywhereInThePressureBox) {
  RigConfig config;
  RodModel warm(config, MakeBuild(config)), cold(config, MakeBuild(config));
  std::vector<double> levels;
  for (double p = 0; p <= 200; p += 40) levels.push_back(p);
  for (const Vec3& p : SerpentineGrid(levels)) {
    const RodSolution& s = warm.Solve(p);
    EXPECT_LT(s.max_moment_residual_nmm, config.solver.moment_tol_nmm);
    EXPECT_LE(s.iterations, 8) << p.transpose();
    cold.Reset();
    EXPECT_NO_THROW(cold.Solve(p)) << p.transpose();
    EXPECT_LT((cold.Solve(p).marker_mm - s.marker_mm).norm(), 1e-4);
  }
  // Corners and edges straight from rest, and long jumps across the box.
  for (const Vec3& p : {Vec3(200, 0, 0), Vec3(0, 200, 200), Vec3(200, 200, 200), Vec3(0, 0, 200),
                        Vec3(200, 0, 200), Vec3(1e-3, 0, 200)}) {
    EXPECT_NO_THROW(warm.Solve(p)) << p.transpose();
  }
}

TEST(RodTest, MarkerNearMatchesAFullSolveForRipple) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config)), full(config, MakeBuild(config));
  const Vec3 p(120, 0, 40);
  rod.Solve(p);
  full.Solve(p);
  const Eigen::VectorXd q = rod.state();
  for (const Vec3& d : {Vec3(1.5, -1.5, 0.7), Vec3(-1.5, 0, 1.5), Vec3(5, 5, -5)}) {
    const Vec3 near = rod.MarkerNear(p + d);
    const Vec3 exact = full.Solve(p + d).marker_mm;
    EXPECT_LT((near - exact).norm(), d.norm() > 5 ? 0.1 : 2e-3) << d.transpose();
    EXPECT_GT((near - rod.Shape(q).marker_mm).norm(), 0.1);  // ripple moves the tip
  }
  EXPECT_EQ(rod.state(), q);  // the warm start stays put
}

TEST(RodTest, BuildIsFixedByItsSeed) {
  RigConfig a, b;
  b.build.seed = 2;
  const BuiltActuator ba = MakeBuild(a), ba2 = MakeBuild(a), bb = MakeBuild(b);
  EXPECT_EQ(ba.area_mm2, ba2.area_mm2);
  EXPECT_NE(ba.area_mm2, bb.area_mm2);
  for (int i = 0; i < 3; ++i) {
    const double off = std::abs(ba.angle_rad[i] * 180.0 / kPi - a.geometry.chamber_angles_deg[i]);
    EXPECT_GE(off, a.build.angle_min_deg - 1e-9);
    EXPECT_LE(off, a.build.angle_max_deg + 1e-9);
    EXPECT_LE(std::abs(ba.area_mm2[i] / a.geometry.chamber_area_mm2() - 1.0), 0.03 + 1e-12);
    EXPECT_LE(std::abs(ba.stiffness_factor[i] - 1.0), 0.04 + 1e-12);
  }
  const BuiltActuator sym = MakeBuild(a.Symmetric());
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(sym.area_mm2[i], a.geometry.chamber_area_mm2());
    EXPECT_EQ(sym.stiffness_factor[i], 1.0);
  }
}

}  // namespace
}  // namespace softik
