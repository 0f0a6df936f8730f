#include "studies/figure8.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "models/analytical_model.h"
#include "study_test_util.h"

namespace softik {
namespace {

TipFunction AnalyticalTip() {
  return [](const Vec3& p) { return AnalyticalTipMm(AnalyticalParameters{}, p); };
}

TEST(Figure8, GivenSizeIsAClosedFigure8OfReachableWaypoints) {
  Figure8Options o;
  o.half_width_x_mm = 40.0;
  o.half_width_y_mm = 20.0;
  o.centre_x_mm = 0.0;
  o.centre_y_mm = 0.0;
  const PressureLimits limits;
  const Figure8 f = MakeFigure8(o, AnalyticalTip(), limits);
  ASSERT_EQ(f.targets_mm.size(), 41u);
  ASSERT_EQ(f.pressures_kpa.size(), 41u);
  EXPECT_LT((f.targets_mm.front() - f.targets_mm.back()).norm(), 1e-6);
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (std::size_t k = 0; k < f.targets_mm.size(); ++k) {
    x_min = std::min(x_min, f.targets_mm[k][0]);
    x_max = std::max(x_max, f.targets_mm[k][0]);
    y_min = std::min(y_min, f.targets_mm[k][1]);
    y_max = std::max(y_max, f.targets_mm[k][1]);
    // Every waypoint is reached by pressures within the limits.
    EXPECT_TRUE(limits.Contains(f.pressures_kpa[k]));
    EXPECT_LT((AnalyticalTipMm(AnalyticalParameters{}, f.pressures_kpa[k]) - f.targets_mm[k]).norm(),
              o.reach.tolerance_mm);
  }
  EXPECT_NEAR(x_max, 40.0, 0.5);
  EXPECT_NEAR(x_min, -40.0, 0.5);
  EXPECT_NEAR(y_max, 20.0, 0.5);
  EXPECT_NEAR(y_min, -20.0, 0.5);
  // The path crosses itself at the centre halfway: a figure-8, not an ellipse.
  EXPECT_LT(f.targets_mm[20].head<2>().norm(), 1e-6);
  // z follows the workspace: it varies along the path.
  double z_min = 1e9, z_max = -1e9;
  for (const Vec3& t : f.targets_mm) {
    z_min = std::min(z_min, t[2]);
    z_max = std::max(z_max, t[2]);
  }
  EXPECT_GT(z_max - z_min, 0.5);
  // Real bending, well inside the box.
  EXPECT_GT(f.min_pressure_kpa.minCoeff(), limits.min_kpa + 0.1 * limits.span_kpa() - 1e-6);
  EXPECT_LT(f.max_pressure_kpa.maxCoeff(), limits.max_kpa - 0.1 * limits.span_kpa() + 1e-6);
  EXPECT_GT((f.max_pressure_kpa - f.min_pressure_kpa).maxCoeff(), 30.0);
}

TipFunction AnalyticalTipOf(const AnalyticalParameters& params) {
  return [params](const Vec3& p) { return AnalyticalTipMm(params, p); };
}

// The x extent of the path, and checks every waypoint is reached within the
// 10 % band of `limits`.
double HalfWidthOf(const Figure8& f, const PressureLimits& limits, const TipFunction& tip) {
  double x_min = 1e9, x_max = -1e9;
  for (std::size_t k = 0; k < f.targets_mm.size(); ++k) {
    x_min = std::min(x_min, f.targets_mm[k][0]);
    x_max = std::max(x_max, f.targets_mm[k][0]);
    EXPECT_TRUE(limits.Contains(f.pressures_kpa[k]));
    EXPECT_LT((tip(f.pressures_kpa[k]) - f.targets_mm[k]).norm(), 0.25);
  }
  EXPECT_GE(f.min_pressure_kpa.minCoeff(), limits.min_kpa + 0.1 * limits.span_kpa() - 1e-6);
  EXPECT_LE(f.max_pressure_kpa.maxCoeff(), limits.max_kpa - 0.1 * limits.span_kpa() + 1e-6);
  return 0.5 * (x_max - x_min);
}

// The default size follows the workspace: an actuator that bends half as
// much (twice the chamber offset) or a narrower pressure range gets a smaller
// figure-8, each a fixed share of what fits; not a constant.
TEST(Figure8, DefaultSizeFollowsTheWorkspace) {
  const Figure8Options o;
  AnalyticalParameters nominal, stiff, short_body;
  stiff.d_mm = 20.0;
  short_body.l0_mm = 110.0;
  const PressureLimits limits;
  const Figure8 a = MakeFigure8(o, AnalyticalTipOf(nominal), limits);
  const Figure8 b = MakeFigure8(o, AnalyticalTipOf(stiff), limits);
  const Figure8 c = MakeFigure8(o, AnalyticalTipOf(short_body), limits);
  const Figure8 d = MakeFigure8(o, AnalyticalTipOf(nominal), PressureLimits{0, 100});
  for (const Figure8* f : {&a, &b, &c, &d}) {
    EXPECT_TRUE(f->sized_from_workspace);
    EXPECT_GT(f->workspace_half_width_mm, 0.0);
    EXPECT_LE(f->half_width_x_mm, o.workspace_fill * f->workspace_half_width_mm + 1e-9);
    EXPECT_GE(f->half_width_x_mm, 0.5 * o.workspace_fill * f->workspace_half_width_mm);
    EXPECT_DOUBLE_EQ(f->half_width_y_mm, 0.5 * f->half_width_x_mm);
  }
  const double ha = HalfWidthOf(a, limits, AnalyticalTipOf(nominal));
  const double hb = HalfWidthOf(b, limits, AnalyticalTipOf(stiff));
  const double hc = HalfWidthOf(c, limits, AnalyticalTipOf(short_body));
  const double hd = HalfWidthOf(d, PressureLimits{0, 100}, AnalyticalTipOf(nominal));
  EXPECT_NEAR(ha, a.half_width_x_mm, 1e-6);
  EXPECT_LT(hb, 0.7 * ha);
  EXPECT_LT(hc, 0.7 * ha);
  EXPECT_LT(hd, 0.8 * ha);
  // Centred on the symmetric model's axis.
  EXPECT_LT(std::hypot(a.centre_x_mm, a.centre_y_mm), 1e-9);
  // Pressures reach towards the band's edges: the path uses the workspace.
  EXPECT_GT((a.max_pressure_kpa - a.min_pressure_kpa).maxCoeff(), 0.4 * limits.span_kpa());
}

// An off-centre workspace (an offset rig): the default path is centred on it.
TEST(Figure8, DefaultCentreIsTheTipAtEqualPressures) {
  const TipFunction shifted = [](const Vec3& p) -> Vec3 {
    Vec3 tip = AnalyticalTipMm(AnalyticalParameters{}, p);
    tip[0] += 7.0;
    tip[1] -= 4.0;
    return tip;
  };
  const Figure8 f = MakeFigure8({}, shifted, {});
  EXPECT_NEAR(f.centre_x_mm, 7.0, 1e-9);
  EXPECT_NEAR(f.centre_y_mm, -4.0, 1e-9);
  EXPECT_NEAR(f.targets_mm[20][0], 7.0, 1e-6);
}

// A rig's model that refuses pressures beyond the limits (as the simulated
// rig's oracle does) is never asked for them.
TEST(Figure8, NeverAsksTheModelBeyondTheLimits) {
  const PressureLimits limits{0, 150};
  int calls = 0;
  const TipFunction strict = [&](const Vec3& p) {
    ++calls;
    if (!limits.Contains(p)) throw InputError("outside the limits");
    AnalyticalParameters soft;
    soft.d_mm = 6.0;
    return AnalyticalTipMm(soft, p);
  };
  Figure8Options o;
  o.margin_pct = 2.0;  // the path close to the limits, where a step outwards would leave them
  EXPECT_NO_THROW(MakeFigure8(o, strict, limits));
  EXPECT_GT(calls, 0);
}

TEST(Figure8, TooLargeIsRefusedNamingTheWaypoint) {
  Figure8Options o;
  o.half_width_x_mm = 400.0;
  try {
    MakeFigure8(o, AnalyticalTip(), PressureLimits{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("waypoint"), std::string::npos) << e.what();
  }
}

TEST(Figure8, InvalidOptionsAreRefused) {
  std::string why;
  Figure8Options o;
  o.waypoints = 2;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.margin_pct = 60;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.half_width_y_mm = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(MakeFigure8(o, AnalyticalTip(), PressureLimits{}), Error);
}

TEST(Figure8, CheckReachableFlagsUnreachableTargets) {
  const std::vector<Vec3> targets = {Vec3(0, 0, 212), Vec3(0, 0, 400), Vec3(5, -5, 215)};
  const ReachCheck c = CheckReachable(targets, AnalyticalTip(), PressureLimits{}, ReachOptions{});
  ASSERT_EQ(c.results.size(), 3u);
  EXPECT_TRUE(c.results[0].reachable);
  EXPECT_FALSE(c.results[1].reachable);
  EXPECT_TRUE(c.results[2].reachable);
  EXPECT_EQ(c.unreachable, 1);
  EXPECT_GT(c.max_residual_mm, 100.0);
  for (const auto& r : c.results) EXPECT_TRUE(PressureLimits{}.Contains(r.pressures_kpa));
}

TEST(Figure8, SamePathEveryTime) {
  const Figure8 a = MakeFigure8({}, AnalyticalTip(), {});
  const Figure8 b = MakeFigure8({}, AnalyticalTip(), {});
  ASSERT_EQ(a.targets_mm.size(), b.targets_mm.size());
  for (std::size_t k = 0; k < a.targets_mm.size(); ++k) EXPECT_EQ(a.targets_mm[k], b.targets_mm[k]);
  EXPECT_EQ(a.comments, b.comments);
}

}  // namespace
}  // namespace softik
