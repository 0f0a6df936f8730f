#include "core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace softik {
namespace {

// Worked by hand: two rows, one 0 kPa target.
//  chamber 1: T (0, 40)    F (2, 44)   -> APE -, 10 %
//  chamber 2: T (100, 80)  F (90, 80)  -> APE 10, 0 %
//  chamber 3: T (50, 100)  F (55, 90)  -> APE 10, 10 %
// R^2 per chamber: 1 - 20/800, 1 - 100/200, 1 - 125/1250.
TEST(PressureMetrics, MatchesHandWorkedValues) {
  const std::vector<Vec3> truth = {{0, 100, 50}, {40, 80, 100}};
  const std::vector<Vec3> pred = {{2, 90, 55}, {44, 80, 90}};
  const PressureMetrics m = ComputePressureMetrics(pred, truth, PressureLimits{0, 200});
  EXPECT_EQ(m.n_pairs, 6);
  EXPECT_EQ(m.n_zero_excluded, 1);
  EXPECT_NEAR(m.mape_pct, 8.0, 1e-12);
  EXPECT_NEAR(m.max_ape_pct, 10.0, 1e-12);
  EXPECT_NEAR(m.r2, (0.975 + 0.5 + 0.9) / 3.0, 1e-12);
  EXPECT_NEAR(m.rmse_kpa, std::sqrt(245.0 / 6.0), 1e-12);
  EXPECT_NEAR(m.rmse_pct_span, std::sqrt(245.0 / 6.0) / 2.0, 1e-12);
}

TEST(PressureMetrics, PerfectPredictionAndAllZeroTargets) {
  const std::vector<Vec3> truth = {{0, 0, 0}, {0, 0, 0}};
  const PressureMetrics m = ComputePressureMetrics(truth, truth, PressureLimits{0, 200});
  EXPECT_EQ(m.n_zero_excluded, 6);
  EXPECT_TRUE(std::isnan(m.mape_pct));
  EXPECT_TRUE(std::isnan(m.max_ape_pct));
  EXPECT_EQ(m.r2, 1.0);
  EXPECT_EQ(m.rmse_kpa, 0.0);
}

TEST(PressureMetrics, RejectsMismatchedSizes) {
  EXPECT_THROW(ComputePressureMetrics({{1, 1, 1}}, {}, PressureLimits{}), Error);
  EXPECT_THROW(ComputePressureMetrics({}, {}, PressureLimits{}), Error);
}

TEST(PositionMetrics, MeanMaxSampleStdAndPercentOfLength) {
  const PositionMetrics m = ComputePositionMetrics({3, 4, 5}, 210.0);
  EXPECT_EQ(m.n, 3);
  EXPECT_DOUBLE_EQ(m.mean_mm, 4.0);
  EXPECT_DOUBLE_EQ(m.max_mm, 5.0);
  EXPECT_DOUBLE_EQ(m.std_mm, 1.0);
  EXPECT_NEAR(m.mean_pct_length, 400.0 / 210.0, 1e-12);
  EXPECT_EQ(ComputePositionMetrics({2.5}, 210.0).std_mm, 0.0);
}

}  // namespace
}  // namespace softik
