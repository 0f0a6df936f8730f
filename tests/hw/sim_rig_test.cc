// The simulated rig behind the Rig interface: limits, ideal mode, hysteresis,
// noise, determinism and the noise-free oracle.
#include "hw/sim_rig.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "hw/rig_factory.h"

namespace softik {
namespace {

RigConfig Quiet() {
  RigConfig c;  // hysteresis on, everything random off
  c.pressure.ripple_kpa = 0.0;
  c.pressure.sensor_noise_kpa = 0.0;
  c.camera.noise_mm = 0.0;
  return c;
}

TEST(SimRigTest, RefusesPressuresOutsideTheLimits) {
  SimRig rig(RigConfig{}, SimRigOptions{});
  rig.SetPressures(Vec3(40, 0, 0));
  const Vec3 before = rig.realised_kpa();
  for (const Vec3& p : {Vec3(201, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, NAN)}) {
    try {
      rig.SetPressures(p);
      FAIL() << p.transpose();
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
    }
  }
  EXPECT_EQ(rig.realised_kpa(), before);
  EXPECT_EQ(rig.commanded_kpa(), Vec3(40, 0, 0));
  EXPECT_THROW(rig.EquilibriumTip(Vec3(0, 0, 250)), Error);
}

TEST(SimRigTest, IdealRigMeasuresTheOracle) {
  SimRigOptions o;
  o.ideal = true;
  SimRig rig(RigConfig{}, o);
  for (const Vec3& p : {Vec3(200, 0, 0), Vec3(40, 120, 80), Vec3(0, 0, 0)}) {
    rig.SetPressures(p);
    EXPECT_LT((rig.MeasureTip() - rig.EquilibriumTip(p)).norm(), 1e-4);
    EXPECT_EQ(rig.ReadPressures(), p);
  }
  EXPECT_NEAR(rig.length_at_rest_mm(), 210.0, 2.0);
}

TEST(SimRigTest, HysteresisSeparatesApproachesFromBelowAndAbove) {
  SimRigOptions o;
  SimRig rig(Quiet(), o);
  rig.SetPressures(Vec3(0, 0, 0));
  rig.SetPressures(Vec3(100, 0, 0));
  const Vec3 from_below = rig.MeasureTip();
  EXPECT_LT(rig.realised_kpa()[0], 100.0);
  rig.SetPressures(Vec3(200, 0, 0));
  rig.SetPressures(Vec3(100, 0, 0));
  const Vec3 from_above = rig.MeasureTip();
  EXPECT_GT(rig.realised_kpa()[0], 100.0);
  EXPECT_GT((from_above - from_below).norm(), 0.5);
  EXPECT_LT((from_above - from_below).norm(), 10.0);

  o.ideal = true;
  SimRig ideal(Quiet(), o);
  ideal.SetPressures(Vec3(100, 0, 0));
  const Vec3 a = ideal.MeasureTip();
  ideal.SetPressures(Vec3(200, 0, 0));
  ideal.SetPressures(Vec3(100, 0, 0));
  EXPECT_LT((ideal.MeasureTip() - a).norm(), 1e-4);
}

TEST(SimRigTest, NoiseAndRippleHaveTheConfiguredSize) {
  SimRigOptions o;
  o.seed = 3;
  SimRig rig(RigConfig{}, o);
  rig.SetPressures(Vec3(120, 40, 0));
  const Vec3 truth = rig.settled().marker_mm;
  const int n = 400;
  Vec3 mean = Vec3::Zero(), var = Vec3::Zero(), p_mean = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 t = rig.MeasureTip() - truth;
    mean += t / n;
    var += t.cwiseProduct(t) / n;
    p_mean += (rig.ReadPressures() - rig.realised_kpa()) / n;
  }
  for (int k = 0; k < 3; ++k) {
    const double sd = std::sqrt(var[k]);
    EXPECT_GT(sd, 0.2) << k;  // camera 0.3 mm plus ripple
    EXPECT_LT(sd, 2.0) << k;
    EXPECT_LT(std::abs(mean[k]), 0.25) << k;
    EXPECT_LT(std::abs(p_mean[k]), 0.3) << k;
  }
}

TEST(SimRigTest, SameSeedSameMeasurements) {
  SimRigOptions o;
  o.seed = 11;
  SimRig a(RigConfig{}, o), b(RigConfig{}, o);
  o.seed = 12;
  SimRig c(RigConfig{}, o);
  for (const Vec3& p : {Vec3(80, 0, 40), Vec3(200, 160, 0)}) {
    a.SetPressures(p);
    b.SetPressures(p);
    c.SetPressures(p);
    const Vec3 ta = a.MeasureTip();
    EXPECT_EQ(ta, b.MeasureTip());
    EXPECT_NE(ta, c.MeasureTip());
    EXPECT_EQ(a.ReadPressures(), b.ReadPressures());
  }
  EXPECT_EQ(a.ElapsedSeconds(), b.ElapsedSeconds());
  EXPECT_EQ(a.Describe().substr(0, 21), "sim seed=11 build_see");
}

TEST(SimRigTest, OracleLeavesTheRigAlone) {
  SimRig rig(Quiet(), SimRigOptions{});
  rig.SetPressures(Vec3(160, 0, 40));
  const Vec3 t = rig.MeasureTip();
  rig.EquilibriumTip(Vec3(0, 200, 0));
  EXPECT_EQ(rig.MeasureTip(), t);
  // Hysteresis made the realised pressure differ from the command.
  EXPECT_GT((rig.EquilibriumTip(Vec3(160, 0, 40)) - t).norm(), 0.1);
}

TEST(SimRigTest, VentReturnsToRest) {
  SimRig rig(Quiet(), SimRigOptions{});
  const Vec3 rest = rig.MeasureTip();
  rig.SetPressures(Vec3(200, 200, 0));
  rig.Vent();
  EXPECT_EQ(rig.realised_kpa(), Vec3::Zero());
  EXPECT_LT((rig.MeasureTip() - rest).norm(), 1e-4);
}

TEST(RigFactoryTest, MakesTheSimulatedRigAndRejectsUnknownSpecs) {
  RigOptions o;
  std::unique_ptr<Rig> rig = MakeRig(o);
  EXPECT_EQ(rig->Describe().substr(0, 4), "sim ");
  EXPECT_EQ(rig->limits().max_kpa, 200.0);
  o.spec = "simulator";
  try {
    MakeRig(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
  o.spec = "sim";
  o.limits.max_kpa = -5.0;
  EXPECT_THROW(MakeRig(o), Error);
}

}  // namespace
}  // namespace softik
