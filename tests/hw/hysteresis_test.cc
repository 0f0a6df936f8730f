#include "hw/hysteresis.h"

#include <gtest/gtest.h>

namespace softik {
namespace {

TEST(PlayHysteresisTest, OutputDependsOnTheDirectionOfApproach) {
  PlayHysteresis h({1.0, 2.5, 4.0}, {0.3, 0.4, 0.3}, 0.0);
  const double from_below = h.Apply(100.0);
  EXPECT_DOUBLE_EQ(from_below, 100.0 - (0.3 * 1.0 + 0.4 * 2.5 + 0.3 * 4.0));
  h.Apply(200.0);
  const double from_above = h.Apply(100.0);
  EXPECT_DOUBLE_EQ(from_above, 100.0 + (0.3 * 1.0 + 0.4 * 2.5 + 0.3 * 4.0));
}

TEST(PlayHysteresisTest, IsRateIndependentAndStaysWithinTheCommands) {
  PlayHysteresis a({2.0}, {1.0}, 0.0), b({2.0}, {1.0}, 0.0);
  // The same path in one step or in many gives the same output.
  for (double p = 0; p <= 150.0; p += 0.5) b.Apply(p);
  EXPECT_DOUBLE_EQ(a.Apply(150.0), b.output_kpa());
  // A small reversal inside the play does not move the output.
  const double y = a.output_kpa();
  EXPECT_DOUBLE_EQ(a.Apply(148.5), y);
  EXPECT_DOUBLE_EQ(a.Apply(0.0), 0.0 + 2.0);
  EXPECT_GE(a.output_kpa(), 0.0);
  a.Reset(0.0);
  EXPECT_DOUBLE_EQ(a.output_kpa(), 0.0);
}

TEST(PlayHysteresisTest, NoOperatorsIsTheIdentity) {
  PlayHysteresis h({}, {}, 5.0);
  EXPECT_DOUBLE_EQ(h.output_kpa(), 5.0);
  EXPECT_DOUBLE_EQ(h.Apply(37.5), 37.5);
  EXPECT_DOUBLE_EQ(h.Apply(0.0), 0.0);
}

}  // namespace
}  // namespace softik
