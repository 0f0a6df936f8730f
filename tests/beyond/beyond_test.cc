// The study's beyond-the-paper stage on the small known-map rig.
#include "studies/beyond.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "beyond/test_rig.h"
#include "core/csv.h"
#include "core/error.h"
#include "solvers/train_bp.h"
#include "studies/drive.h"

namespace softik {
namespace {

using testing::KnownTip;
using testing::TestRig;

// A serpentine grid (consecutive points one level apart), two passes.
SampleFile CollectSerpentine(Rig& rig, const std::vector<double>& levels) {
  SampleFile f;
  for (int pass = 1; pass <= 2; ++pass) {
    rig.Vent();
    const int n = static_cast<int>(levels.size());
    for (int a = 0; a < n; ++a) {
      for (int bb = 0; bb < n; ++bb) {
        const int b = a % 2 == 0 ? bb : n - 1 - bb;
        for (int cc = 0; cc < n; ++cc) {
          const int c = (a * n + bb) % 2 == 0 ? cc : n - 1 - cc;
          SampleRow r;
          r.pressures_kpa = Vec3(levels[a], levels[b], levels[c]);
          rig.SetPressures(r.pressures_kpa);
          r.tip_mm = rig.MeasureTip();
          r.rep = pass;
          f.rows.push_back(r);
        }
      }
    }
  }
  rig.Vent();
  return f;
}

TEST(Beyond, RunsEveryExtensionAndReportsIt) {
  TestRig rig(/*play_kpa=*/4.0, /*noise_mm=*/0.05);
  const SampleFile samples = CollectSerpentine(rig, {0, 40, 80, 120, 160, 200});
  const Pairs pairs = AverageRepetitions(samples);
  const SweepData data = MakeSweepData(pairs, SplitKind::kPaper, 0.2, 3, PressureLimits{});
  TrainerOptions bo;
  bo.hidden = 6;
  bo.max_iterations = 100;
  bo.goal_mse = 0.0;
  bo.seed = 5;
  const auto bp = TrainBpInverse(data.fit, bo, PressureLimits{}, nullptr);
  std::vector<Vec3> targets;
  for (int k = 0; k < 10; ++k) {
    const double s = 2 * std::numbers::pi * k / 10;
    Vec3 p;
    for (int i = 0; i < 3; ++i) p[i] = 90.0 + 40.0 * std::cos(s + 2 * std::numbers::pi * i / 3);
    targets.push_back(KnownTip(p));
  }
  BeyondInputs in;
  in.models = {{"bp", bp.get()}};
  in.samples = &samples;
  in.data = &data;
  in.bp = bo;
  in.hidden_from = 2;
  in.hidden_to = 3;
  in.targets_mm = targets;
  in.rig = &rig;
  BeyondOptions o;
  o.MakeQuick();
  o.init_lm_restarts = 2;
  o.global.max_evaluations = 2000;
  const BeyondResult r = RunBeyond(in, o);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].model, "closed-loop-bp");
  EXPECT_EQ(r.rows[1].model, "bp-hysteresis");
  EXPECT_EQ(r.rows[2].model, "ensemble");
  EXPECT_LT(r.bp_closed_loop_mm, r.bp_open_loop_mm);
  EXPECT_TRUE(std::isfinite(r.hysteresis_mm));
  EXPECT_TRUE(std::isfinite(r.init.best_r2));
  for (const Vec3& c : rig.commands()) EXPECT_TRUE(rig.limits().Contains(c));
  std::map<std::string, std::string> files(r.files.begin(), r.files.end());
  for (const char* f : {"runs/closed-loop-bp.csv", "runs/bp-hysteresis.csv", "runs/ensemble.csv",
                        "models/bp-hysteresis.json", "models/ensemble.json", "beyond/table1.csv",
                        "beyond/closed-loop-curve.csv", "beyond/init-comparison.csv",
                        "beyond/ensemble-figure8.csv"}) {
    EXPECT_TRUE(files.count(f)) << f;
  }
  EXPECT_EQ(CsvTable::Parse("ensemble.csv", files["runs/ensemble.csv"]).rows().size(), 10u);
  ASSERT_EQ(r.section.blocks.size(), 4u);
  const std::string& p = r.section.blocks[0].text;
  EXPECT_NE(p.find("Closed-loop correction"), std::string::npos);
  EXPECT_NE(p.find("bp-hysteresis"), std::string::npos);
  EXPECT_NE(p.find("ensemble"), std::string::npos);
  EXPECT_EQ(p.find("seconds"), std::string::npos);  // wall times stay in timing
  EXPECT_TRUE(r.timing.contains("init_comparison"));
  EXPECT_EQ(r.figure.name, "fig-closed-loop");
  EXPECT_EQ(r.figure.data.size(), 1u);
  // Missing inputs are refused.
  BeyondInputs bad = in;
  bad.models = {};
  EXPECT_THROW(RunBeyond(bad, o), Error);
}

TEST(Beyond, ExcitationStaysInsideTheBandAndMovesBothWays) {
  TestRig rig(2.0);
  const SampleFile f = CollectExcitation(rig, 200, 9, 10.0);
  ASSERT_EQ(f.rows.size(), 200u);
  int up = 0, down = 0;
  for (std::size_t n = 0; n < f.rows.size(); ++n) {
    const Vec3& p = f.rows[n].pressures_kpa;
    EXPECT_GE(p.minCoeff(), 20.0 - 1e-9);
    EXPECT_LE(p.maxCoeff(), 180.0 + 1e-9);
    if (n > 0) {
      up += p[0] > f.rows[n - 1].pressures_kpa[0];
      down += p[0] < f.rows[n - 1].pressures_kpa[0];
    }
  }
  EXPECT_GT(up, 50);
  EXPECT_GT(down, 50);
  EXPECT_THROW(CollectExcitation(rig, 0, 1), Error);
}

}  // namespace
}  // namespace softik
