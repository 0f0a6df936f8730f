#include "studies/closed_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "beyond/test_rig.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"

namespace softik {
namespace {

using testing::KnownTip;
using testing::LinearInverse;
using testing::TestRig;

// Reachable targets: the known map along a closed pressure loop.
std::vector<Vec3> LoopTargets(int n, double amplitude_kpa = 50.0) {
  std::vector<Vec3> t;
  for (int k = 0; k < n; ++k) {
    const double s = 2 * std::numbers::pi * k / n;
    Vec3 p;
    for (int i = 0; i < 3; ++i) p[i] = 90.0 + amplitude_kpa * std::cos(s + 2 * std::numbers::pi * i / 3);
    t.push_back(KnownTip(p));
  }
  return t;
}

double MeanBefore(const ClosedLoopRun& run) {
  double s = 0.0;
  for (const auto& w : run.waypoints) s += w.error_before_mm;
  return s / run.waypoints.size();
}

double MeanAfter(const ClosedLoopRun& run) {
  double s = 0.0;
  for (const auto& w : run.waypoints) s += w.row.error_mm;
  return s / run.waypoints.size();
}

TEST(ClosedLoop, ConvergesOnAKnownMapAndStaysWithinTheLimits) {
  TestRig rig(/*play_kpa=*/2.0, /*noise_mm=*/0.05);
  LinearInverse model;
  const std::vector<Vec3> targets = LoopTargets(12);
  ClosedLoopOptions o;
  o.max_iterations = 6;
  o.tolerance_mm = 0.2;
  const ClosedLoopRun run = DriveClosedLoop(model, rig, targets, o);
  ASSERT_EQ(run.waypoints.size(), targets.size());
  EXPECT_GT(MeanBefore(run), 2.0);  // the model's bias is real
  EXPECT_LT(MeanAfter(run), 0.25 * MeanBefore(run));
  for (const auto& w : run.waypoints) {
    EXPECT_LE(w.iterations, o.max_iterations);
    EXPECT_EQ(w.error_history_mm.size(), static_cast<std::size_t>(w.iterations) + 1);
    EXPECT_DOUBLE_EQ(w.error_history_mm.front(), w.error_before_mm);
    EXPECT_GE(w.commands, w.iterations + 1);
  }
  for (const Vec3& c : rig.commands()) EXPECT_TRUE(rig.limits().Contains(c)) << c.transpose();
  const std::vector<double> curve = run.MeanErrorByIteration(o.max_iterations);
  ASSERT_EQ(curve.size(), 7u);
  EXPECT_NEAR(curve.front(), MeanBefore(run), 1e-12);
  EXPECT_NEAR(curve.back(), MeanAfter(run), 1e-12);
  EXPECT_LT(curve[2], curve[0]);
}

TEST(ClosedLoop, NeverCommandsAboveTheLimitsForUnreachableTargets) {
  PressureLimits limits{0.0, 120.0};
  TestRig rig(0.0, 0.0, limits);
  LinearInverse model;  // made for 0:200: asks for more than the rig allows
  std::vector<Vec3> targets = {KnownTip(Vec3(200, 0, 0)), KnownTip(Vec3(0, 190, 10)),
                               Vec3(80, -80, 150)};
  ClosedLoopOptions o;
  o.max_iterations = 8;
  o.tolerance_mm = 0.01;
  const ClosedLoopRun run = DriveClosedLoop(model, rig, targets, o);
  for (const Vec3& c : rig.commands()) {
    EXPECT_TRUE(limits.Contains(c)) << c.transpose();
  }
  for (const auto& w : run.waypoints) {
    EXPECT_NE(w.row.status, PredictionStatus::kOk);
    EXPECT_LE(w.row.error_mm, w.error_before_mm + 1e-9);  // return_to_best
  }
}

TEST(ClosedLoop, ZeroIterationsIsOpenLoop) {
  TestRig rig;
  LinearInverse model;
  ClosedLoopOptions o;
  o.max_iterations = 0;
  const ClosedLoopRun run = DriveClosedLoop(model, rig, LoopTargets(5), o);
  for (const auto& w : run.waypoints) {
    EXPECT_EQ(w.iterations, 0);
    EXPECT_EQ(w.commands, 1);
    EXPECT_DOUBLE_EQ(w.row.error_mm, w.error_before_mm);
  }
}

TEST(ClosedLoop, CorrectionStepHoldsTheBoxAndTheStepLimit) {
  const Mat3 j = Mat3::Identity() * 0.25;
  const PressureLimits limits{0.0, 200.0};
  // Wants +80 kPa in chamber 1 from 190 kPa: held at 200; step limit 30.
  const Vec3 dp = CorrectionStep(j, Vec3(20, 5, -2), Vec3(190, 100, 1), limits, 0.0, 30.0);
  EXPECT_LE(190 + dp[0], 200.0 + 1e-12);
  EXPECT_GE(1 + dp[2], 0.0 - 1e-12);
  EXPECT_LE(dp.cwiseAbs().maxCoeff(), 30.0 + 1e-12);
  EXPECT_GT(dp[1], 0.0);
  // Undamped, unconstrained: the Gauss-Newton step.
  const Vec3 gn = CorrectionStep(j, Vec3(1, -1, 0.5), Vec3(100, 100, 100), limits, 0.0, 1e9);
  EXPECT_NEAR((gn - Vec3(4, -4, 2)).norm(), 0.0, 1e-9);
}

// LinearInverse with chamber 1 off by +30 kPa: the first correction at every
// waypoint wants about -30 kPa there.
class OffsetInverse final : public InverseModel {
 public:
  OffsetInverse() : InverseModel(PressureLimits{}) {}
  std::string_view kind() const override { return "test-offset"; }
  std::string name() const override { return "offset"; }
  void SaveBody(nlohmann::json*) const override {}

 protected:
  Raw PredictRaw(const Vec3& tip_mm) const override {
    Raw r;
    r.pressures_kpa = inner_.Predict(tip_mm).pressures_kpa + Vec3(30, 0, 0);
    return r;
  }

 private:
  LinearInverse inner_;
};

// The largest correction follows the span the drive works in: an eighth of
// it unless --max-step-kpa says otherwise.
TEST(ClosedLoop, StepLimitScalesWithTheLimitsSpan) {
  const PressureLimits limits{0.0, 80.0};
  std::vector<Vec3> targets;
  for (int k = 0; k < 6; ++k) {
    const double s = 2 * std::numbers::pi * k / 6;
    targets.push_back(KnownTip(Vec3(30 + 10 * std::cos(s), 40 + 10 * std::sin(s), 40)));
  }
  const auto largest_correction = [&](const ClosedLoopOptions& o) {
    TestRig rig(0.0, 0.0, limits);
    OffsetInverse model;
    const ClosedLoopRun run = DriveClosedLoop(model, rig, targets, o);
    double largest = 0.0;
    std::size_t c = 0;
    for (const auto& w : run.waypoints) {
      for (int k = 1; k < w.commands; ++k) {
        largest = std::max(largest, (rig.commands()[c + k] - rig.commands()[c + k - 1]).cwiseAbs().maxCoeff());
      }
      c += static_cast<std::size_t>(w.commands);
    }
    EXPECT_EQ(c, rig.commands().size());
    return largest;
  };
  ClosedLoopOptions o;
  o.max_iterations = 6;
  o.tolerance_mm = 0.01;
  o.return_to_best = false;
  o.vent_before = o.vent_after = false;
  const double by_default = largest_correction(o);
  EXPECT_NEAR(by_default, 80.0 / 8, 1e-9);  // binds: the offset asks for 30 kPa
  o.max_step_kpa = 4.0;
  EXPECT_NEAR(largest_correction(o), 4.0, 1e-9);
}

TEST(ClosedLoop, RejectsBadOptionsAndDisjointLimits) {
  TestRig rig(0.0, 0.0, PressureLimits{300.0, 400.0});
  LinearInverse model;
  ClosedLoopOptions o;
  std::string why;
  o.max_iterations = -1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(DriveClosedLoop(model, rig, LoopTargets(3), o), Error);
  o = ClosedLoopOptions{};
  o.max_step_kpa = -1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = ClosedLoopOptions{};
  o.broyden_min_step_fraction = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  o = ClosedLoopOptions{};
  EXPECT_THROW(DriveClosedLoop(model, rig, LoopTargets(3), o), Error);
  EXPECT_TRUE(rig.commands().empty());
  TestRig ok_rig;
  EXPECT_THROW(DriveClosedLoop(model, ok_rig, {}, o), Error);
}

TEST(ClosedLoop, RunFileReadsBackAsARunWithExtraColumns) {
  TestRig rig;
  LinearInverse model;
  const ClosedLoopRun run = DriveClosedLoop(model, rig, LoopTargets(4), ClosedLoopOptions{});
  const std::string text = FormatClosedLoopRun(run, {"test"});
  const CsvTable t = CsvTable::Parse("run.csv", text);
  ASSERT_EQ(t.rows().size(), 4u);
  EXPECT_GE(t.Find("iterations"), 0);
  EXPECT_GE(t.Find("error_before_mm"), 0);
  EXPECT_GE(t.Find("error_mm"), 0);
  const int col = t.Require("iterations");
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(t.Integer(t.rows()[i], col), run.waypoints[i].iterations);
  }
}

}  // namespace
}  // namespace softik
