#include "studies/table1.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/sim_rig.h"
#include "models/analytical_model.h"
#include "studies/drive.h"
#include "studies/figure8.h"
#include "study_test_util.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::AnalyticalRig;

TEST(Drive, AnalyticalModelOnItsOwnRigHitsEveryTarget) {
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{});
  AnalyticalRig rig;
  const Figure8 f = MakeFigure8({}, [](const Vec3& p) { return AnalyticalTipMm({}, p); }, {});
  const std::vector<RunRow> run = Drive(model, rig, f.targets_mm, DriveOptions{});
  ASSERT_EQ(run.size(), f.targets_mm.size());
  ASSERT_EQ(rig.commands().size(), f.targets_mm.size());
  EXPECT_EQ(rig.vents(), 2);
  for (std::size_t k = 0; k < run.size(); ++k) {
    EXPECT_EQ(run[k].target_mm, f.targets_mm[k]);
    EXPECT_EQ(run[k].commanded_kpa, rig.commands()[k]);  // in path order
    EXPECT_LT(run[k].error_mm, 1e-6);
    EXPECT_EQ(run[k].status, PredictionStatus::kOk);
  }
}

TEST(Drive, NeverCommandsAboveTheRigsLimits) {
  // A model made for 0:300 kPa driving a rig limited to 0:100 kPa.
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{0, 300});
  AnalyticalRig rig(PressureLimits{0, 100}, Vec3(1, 0, 0));
  const std::vector<Vec3> targets = {Vec3(0, -60, 200), Vec3(0, 0, 212)};
  const std::vector<RunRow> run = Drive(model, rig, targets, DriveOptions{});
  for (const Vec3& c : rig.commands()) EXPECT_TRUE(PressureLimits(0, 100).Contains(c));
  EXPECT_EQ(run[0].status, PredictionStatus::kClamped);
  EXPECT_NEAR(run[1].error_mm, 1.0, 1e-6);  // the rig's offset
}

TEST(Drive, RefusesAModelWhoseLimitsMissTheRigsBeforeCommandingAnything) {
  // A model made for 20:180 kPa driving a rig limited to 0:10 kPa: clipping to
  // the rig would command pressures outside the model's limits.
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{20, 180});
  AnalyticalRig rig(PressureLimits{0, 10});
  const std::vector<Vec3> targets = {Vec3(0, 0, 212)};
  try {
    Drive(model, rig, targets, DriveOptions{});
    FAIL() << "expected an input error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("20:180"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0:10"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(rig.commands().empty());
  EXPECT_EQ(rig.vents(), 0);
}

TEST(Drive, OverlappingLimitsAreClippedToTheRigsAndMarkedClamped) {
  // 20:180 against 0:100 overlap on 20:100: driven, clipped to the rig.
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{20, 180});
  AnalyticalRig rig(PressureLimits{0, 100});
  const std::vector<RunRow> run = Drive(model, rig, {Vec3(0, -60, 200)}, DriveOptions{});
  ASSERT_EQ(run.size(), 1u);
  EXPECT_EQ(run[0].status, PredictionStatus::kClamped);
  for (const Vec3& c : rig.commands()) EXPECT_TRUE(PressureLimits(20, 100).Contains(c));
}

TEST(Drive, CommentsCarryTheLengthAtRest) {
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{});
  AnalyticalRig rig;
  const auto c = DriveComments(model, rig);
  EXPECT_DOUBLE_EQ(LengthAtRestFromComments(c), 210.0);
  EXPECT_TRUE(std::isnan(LengthAtRestFromComments({"length_at_rest_mm=abc"})));
}

TEST(Drive, OnTheSimulatedRigEachRowCarriesTheNoiseFreeTip) {
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{});
  SimRigOptions o;
  o.seed = 5;
  SimRig rig(RigConfig{}, o);
  const std::vector<Vec3> targets = {Vec3(0, -20, 205), Vec3(15, 10, 206), Vec3(0, 0, 212)};
  const std::vector<RunRow> run = Drive(model, rig, targets, DriveOptions{});
  ASSERT_TRUE(RunHasTrueTip(run));
  for (const RunRow& r : run) {
    // The measurement is the true tip plus camera noise and ripple (about
    // 0.3 mm per axis): never more than a few mm apart.
    EXPECT_GT((*r.true_mm - r.measured_mm).norm(), 0.0);
    EXPECT_LT((*r.true_mm - r.measured_mm).norm(), 3.0);
    EXPECT_DOUBLE_EQ(r.true_error_mm, (*r.true_mm - r.target_mm).norm());
  }
  // The columns round-trip through the run file, after DATA.md's.
  testing::ScratchDir dir;
  WriteRun(dir / "r.csv", run, DriveComments(model, rig));
  const std::string text = testing::ReadText(dir / "r.csv");
  EXPECT_NE(text.find("error_mm,status,true_x_mm,true_y_mm,true_z_mm,true_error_mm\n"), std::string::npos);
  const std::vector<RunRow> back = ReadRun(dir / "r.csv");
  ASSERT_EQ(back.size(), run.size());
  for (std::size_t k = 0; k < run.size(); ++k) {
    EXPECT_EQ(*back[k].true_mm, *run[k].true_mm);
    EXPECT_EQ(back[k].true_error_mm, run[k].true_error_mm);
  }
  // A rig that cannot know the noise-free tip writes DATA.md's columns only.
  AnalyticalRig plain;
  const std::vector<RunRow> measured_only = Drive(model, plain, targets, DriveOptions{});
  EXPECT_FALSE(RunHasTrueTip(measured_only));
  EXPECT_EQ(FormatRun(measured_only, {}).substr(0, 70),
            "x_mm,y_mm,z_mm,p1_kpa,p2_kpa,p3_kpa,mx_mm,my_mm,mz_mm,error_mm,status\n");
  EXPECT_FALSE(ReadRun(dir / "r.csv").empty());
}

TEST(Drive, ARunFileWithPartOfTheTrueTipIsAnInputError) {
  testing::ScratchDir dir;
  testing::WriteText(dir / "r.csv",
                     "x_mm,y_mm,z_mm,p1_kpa,p2_kpa,p3_kpa,mx_mm,my_mm,mz_mm,error_mm,status,true_x_mm\n"
                     "0,0,200,0,0,0,0,0,201,1,ok,0\n");
  try {
    ReadRun(dir / "r.csv");
    FAIL() << "read";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("true_y_mm"), std::string::npos) << e.what();
  }
  std::vector<RunRow> mixed(2);
  mixed[0].true_mm = Vec3(0, 0, 200);
  EXPECT_THROW(FormatRun(mixed, {}), Error);
}

TEST(Table1, TheNoiseFreeErrorBesideTheMeasuredOne) {
  std::vector<RunRow> run(2);
  run[0].error_mm = 1;
  run[1].error_mm = 3;
  run[0].true_mm = Vec3(0, 0, 1);
  run[0].true_error_mm = 0.5;
  run[1].true_mm = Vec3(0, 0, 2);
  run[1].true_error_mm = 2.5;
  PressureMetrics pm;
  pm.mape_pct = 4.5;
  pm.max_ape_pct = 9;
  pm.r2 = 0.97;
  const Table1Row row = MakeTable1Row("bp", run, 200, pm);
  ASSERT_TRUE(row.true_position.has_value());
  EXPECT_DOUBLE_EQ(row.true_position->mean_mm, 1.5);
  EXPECT_DOUBLE_EQ(row.true_position->max_mm, 2.5);
  EXPECT_EQ(FormatTable1Csv({row}),
            "model,mean_mm,max_mm,std_mm,mean_pct_length,mape_pct,max_ape_pct,r2,true_mean_mm,"
            "true_max_mm,true_std_mm\n"
            "bp,2,3," + FormatDouble(std::sqrt(2.0)) + ",1,4.5,9,0.97,1.5,2.5," +
                FormatDouble(std::sqrt(2.0)) + "\n");
  // Without it in every row, the columns stay DATA.md's.
  Table1Row plain = row;
  plain.true_position.reset();
  const std::string mixed = FormatTable1Csv({row, plain});
  EXPECT_EQ(mixed.substr(0, mixed.find('\n') + 1),
            "model,mean_mm,max_mm,std_mm,mean_pct_length,mape_pct,max_ape_pct,r2\n");
}

TEST(Table1, RowsFromRunErrors) {
  std::vector<RunRow> run(3);
  run[0].error_mm = 1;
  run[1].error_mm = 2;
  run[2].error_mm = 6;
  PressureMetrics pm;
  pm.mape_pct = 4.5;
  pm.max_ape_pct = 9;
  pm.r2 = 0.97;
  const Table1Row row = MakeTable1Row("bp", run, 210, pm);
  EXPECT_DOUBLE_EQ(row.position.mean_mm, 3.0);
  EXPECT_DOUBLE_EQ(row.position.max_mm, 6.0);
  EXPECT_NEAR(row.position.std_mm, std::sqrt(7.0), 1e-12);
  EXPECT_NEAR(row.position.mean_pct_length, 300.0 / 210.0, 1e-12);
  EXPECT_EQ(FormatTable1Csv({row}),
            "model,mean_mm,max_mm,std_mm,mean_pct_length,mape_pct,max_ape_pct,r2\n"
            "bp,3,6," + FormatDouble(std::sqrt(7.0)) + "," + FormatDouble(300.0 / 210.0) +
                ",4.5,9,0.97\n");
}

TEST(Table1, PaperValuesAreThePapers) {
  const auto& p = PaperTable1();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].model, "bp");
  EXPECT_DOUBLE_EQ(p[0].mean_mm, 5.17);
  EXPECT_DOUBLE_EQ(p[0].max_mm, 9.35);
  EXPECT_DOUBLE_EQ(p[0].mean_pct_length, 2.46);
  EXPECT_DOUBLE_EQ(p[0].r2, 0.9767);
  EXPECT_EQ(p[1].model, "analytical");
  EXPECT_DOUBLE_EQ(p[1].mean_mm, 6.34);
  EXPECT_DOUBLE_EQ(p[1].max_mm, 12.96);
  EXPECT_DOUBLE_EQ(p[1].mean_pct_length, 3.09);
}

TEST(Table1, RecomputedFromRunAndEvalFiles) {
  softik::testing::ScratchDir dir;
  MakeDirectories(dir / "runs");
  MakeDirectories(dir / "eval");
  const AnalyticalInverseModel model(AnalyticalParameters{}, PressureLimits{});
  AnalyticalRig rig(PressureLimits{}, Vec3(0.5, -0.25, 1.0));
  const Figure8 f = MakeFigure8({}, [](const Vec3& p) { return AnalyticalTipMm({}, p); }, {});
  const auto run = Drive(model, rig, f.targets_mm, {});
  WriteRun(dir / "runs/analytical.csv", run, DriveComments(model, rig));
  std::vector<EvalRow> eval;
  std::vector<Vec3> pred, truth;
  for (int i = 0; i < 5; ++i) {
    EvalRow r;
    r.true_kpa = Vec3(40.0 * i, 20, 0);
    r.tip_mm = AnalyticalTipMm({}, r.true_kpa);
    r.predicted = model.Predict(r.tip_mm + Vec3(0.3 * i, 0, 0));
    eval.push_back(r);
    pred.push_back(r.predicted.pressures_kpa);
    truth.push_back(r.true_kpa);
  }
  WriteFileAtomic(dir / "eval/analytical.csv", FormatEval(eval, PressureLimits{}, {"test"}));
  const auto direct = MakeTable1Row("analytical", run, 210,
                                    ComputePressureMetrics(pred, truth, PressureLimits{}));
  const auto again = Table1FromFiles(dir.path().string(), {"analytical"});
  EXPECT_EQ(FormatTable1Csv(again), FormatTable1Csv({direct}));
  EXPECT_GT(again[0].position.mean_mm, 1.0);  // the rig's offset, sqrt(1.3125)
  // The eval file is a pressures.csv that DATA.md's reader accepts.
  EXPECT_EQ(ReadPredictions(dir / "eval/analytical.csv").size(), 5u);
}

TEST(Table1, MissingFilesOrCommentsAreInputErrors) {
  softik::testing::ScratchDir dir;
  MakeDirectories(dir / "runs");
  MakeDirectories(dir / "eval");
  EXPECT_THROW(Table1FromFiles(dir.path().string(), {"bp"}), Error);
  WriteRun(dir / "runs/bp.csv", std::vector<RunRow>(2), {"no length here"});
  try {
    Table1FromFiles(dir.path().string(), {"bp"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("length_at_rest_mm"), std::string::npos);
  }
  softik::testing::WriteText(dir / "eval/x.csv", "x_mm,y_mm,z_mm,p1_kpa,p2_kpa,p3_kpa,status\n1,2,3,4,5,6,ok\n");
  EXPECT_THROW(ReadEval(dir / "eval/x.csv"), Error);
}

}  // namespace
}  // namespace softik
