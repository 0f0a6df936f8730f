// The chamber offset d identified from pressure -> tip pairs.
#include "calibration/offset_fit.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"

namespace softik {
namespace {

struct Rows {
  std::vector<Vec3> p, tip;
};

Rows GridOf(const AnalyticalParameters& truth, double max_kpa = 200.0) {
  Rows r;
  for (int a = 0; a <= 4; ++a) {
    for (int b = 0; b <= 4; ++b) {
      for (int c = 0; c <= 4; ++c) {
        const Vec3 p = Vec3(a, b, c) * max_kpa / 4.0;
        r.p.push_back(p);
        r.tip.push_back(AnalyticalTipMm(truth, p));
      }
    }
  }
  return r;
}

TEST(OffsetFit, RecoversTheChamberOffsetOfTheData) {
  for (const double d : {4.0, 10.0, 20.0, 35.0}) {
    for (const double cap : {0.0, 20.0}) {
      AnalyticalParameters truth;
      truth.d_mm = d;
      truth.cap_mm = cap;
      truth.l0_mm = 150.0;
      const Rows rows = GridOf(truth);
      AnalyticalParameters start = truth;
      start.d_mm = 10.0;  // whatever the placeholder, the data decide
      const OffsetFitResult r = FitChamberOffset(rows.p, rows.tip, start);
      EXPECT_NEAR(r.d_mm, d, 1e-6 * d) << "d " << d << " cap " << cap;
      EXPECT_LT(r.rms_tip_error_mm, 1e-6);
      EXPECT_FALSE(r.at_bound);
      EXPECT_EQ(r.n, 125);
    }
  }
}

TEST(OffsetFit, NoisyTipsGiveANearbyOffset) {
  AnalyticalParameters truth;
  truth.d_mm = 14.0;
  Rows rows = GridOf(truth, 300.0);
  for (std::size_t i = 0; i < rows.tip.size(); ++i) {
    rows.tip[i] += Vec3(((i * 7) % 5) - 2.0, ((i * 3) % 5) - 2.0, ((i * 11) % 5) - 2.0) * 0.2;
  }
  const OffsetFitResult r = FitChamberOffset(rows.p, rows.tip, truth);
  EXPECT_NEAR(r.d_mm, 14.0, 0.3);
  EXPECT_GT(r.rms_tip_error_mm, 0.1);
}

// A rig whose body is turned in the cameras' frame: d and the rotation come
// out of the data together; without fit_rotation the given rotation stays.
TEST(OffsetFit, RecoversTheRotationWithTheOffset) {
  for (const double rotation : {-90.0, 17.5, 150.0}) {
    AnalyticalParameters truth;
    truth.d_mm = 13.0;
    truth.rotation_deg = rotation;
    const Rows rows = GridOf(truth);
    AnalyticalParameters start = truth;
    start.d_mm = 10.0;
    start.rotation_deg = 0.0;
    const OffsetFitResult r = FitChamberOffset(rows.p, rows.tip, start);
    EXPECT_NEAR(r.d_mm, 13.0, 1e-6) << rotation;
    EXPECT_NEAR(r.rotation_deg, rotation, 1e-6) << rotation;
    EXPECT_LT(r.rms_tip_error_mm, 1e-6) << rotation;
    OffsetFitOptions fixed;
    fixed.fit_rotation = false;
    const OffsetFitResult f = FitChamberOffset(rows.p, rows.tip, start, fixed);
    EXPECT_EQ(f.rotation_deg, 0.0);
    EXPECT_GT(f.rms_tip_error_mm, 1.0) << rotation;  // the turn is not explained by d
  }
}

TEST(OffsetFit, RefusesDataThatCannotIdentifyIt) {
  AnalyticalParameters p;
  std::vector<Vec3> pressures = {Vec3::Constant(0), Vec3::Constant(100), Vec3::Constant(200)};
  std::vector<Vec3> tips;
  for (const Vec3& q : pressures) tips.push_back(AnalyticalTipMm(p, q));
  EXPECT_THROW(FitChamberOffset(pressures, tips, p), Error);  // no bending
  EXPECT_THROW(FitChamberOffset({Vec3(100, 0, 0)}, {}, p), Error);
  OffsetFitOptions bad;
  bad.d_min_mm = 5.0;
  bad.d_max_mm = 5.0;
  EXPECT_THROW(FitChamberOffset({Vec3(100, 0, 0)}, {Vec3(1, 2, 3)}, p, bad), Error);
}

}  // namespace
}  // namespace softik
