#include "core/types.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/error.h"

namespace softik {
namespace {

TEST(PressureLimits, ParseAndValidate) {
  const PressureLimits l = ParseLimits("-20:150.5");
  EXPECT_EQ(l.min_kpa, -20.0);
  EXPECT_EQ(l.max_kpa, 150.5);
  EXPECT_EQ(l.ToString(), "-20:150.5");
  for (const char* bad : {"", "200", "10:5", "5:5", "a:b", "0:inf", "0:nan", "0:200:3"}) {
    EXPECT_THROW(ParseLimits(bad), Error) << bad;
  }
}

TEST(PressureLimits, SafePressureIsVentWhenAllowed) {
  EXPECT_EQ((PressureLimits{0, 200}.safe_kpa()), 0.0);
  EXPECT_EQ((PressureLimits{-50, 200}.safe_kpa()), 0.0);
  EXPECT_EQ((PressureLimits{20, 200}.safe_kpa()), 20.0);
}

TEST(LimitsPolicy, OkClampedUnreachable) {
  const PressureLimits l{0, 200};
  Prediction p = ApplyLimits(l, Vec3(10, 20, 200), true);
  EXPECT_EQ(p.status, PredictionStatus::kOk);
  EXPECT_EQ(p.pressures_kpa, Vec3(10, 20, 200));

  p = ApplyLimits(l, Vec3(-5, 100, 250), true);
  EXPECT_EQ(p.status, PredictionStatus::kClamped);
  EXPECT_EQ(p.pressures_kpa, Vec3(0, 100, 200));

  p = ApplyLimits(l, Vec3(50, 300, 10), false);
  EXPECT_EQ(p.status, PredictionStatus::kUnreachable);
  EXPECT_EQ(p.pressures_kpa, Vec3(50, 200, 10));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  p = ApplyLimits(l, Vec3(nan, inf, -inf), true);
  EXPECT_EQ(p.status, PredictionStatus::kUnreachable);
  EXPECT_TRUE(l.Contains(p.pressures_kpa));
  EXPECT_EQ(p.pressures_kpa, Vec3(0, 200, 0));
}

TEST(LimitsPolicy, StatusNamesRoundTrip) {
  for (auto s : {PredictionStatus::kOk, PredictionStatus::kClamped, PredictionStatus::kUnreachable}) {
    PredictionStatus back;
    ASSERT_TRUE(ParseStatus(ToString(s), &back));
    EXPECT_EQ(back, s);
  }
  PredictionStatus back;
  EXPECT_FALSE(ParseStatus("OK", &back));
}

}  // namespace
}  // namespace softik
