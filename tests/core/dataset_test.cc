#include "core/dataset.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::ReadText;
using testing::ScratchDir;
using testing::WriteText;

std::string ErrorReading(const std::string& path) {
  try {
    ReadSamples(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    return e.what();
  }
  return "";
}

// The paper's grid, or any levels, as pairs.
Pairs Grid(const std::vector<double>& levels) {
  Pairs p;
  for (double a : levels)
    for (double b : levels)
      for (double c : levels) {
        p.pressures_kpa.emplace_back(a, b, c);
        p.tips_mm.emplace_back(0, 0, 210);
        p.repetitions.push_back(1);
      }
  return p;
}

TEST(Samples, RoundTripWithOptionalColumnsAndComments) {
  ScratchDir dir;
  SampleFile f;
  f.comments = {"source: sim seed=7", "softik 0.1.0"};
  for (int rep = 0; rep < 2; ++rep) {
    SampleRow r;
    r.pressures_kpa = Vec3(40, 0, 200);
    r.tip_mm = Vec3(0.1 * rep, -20.25, 1.0 / 3.0);
    r.rep = rep;
    r.measured_kpa = Vec3(39.5, 0.25, 199.75);
    r.t_s = 1.5 * rep;
    f.rows.push_back(r);
  }
  WriteSamples(dir / "s.csv", f);
  const SampleFile back = ReadSamples(dir / "s.csv");
  ASSERT_EQ(back.rows.size(), 2u);
  EXPECT_EQ(back.comments, f.comments);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.rows[i].pressures_kpa, f.rows[i].pressures_kpa);
    EXPECT_EQ(back.rows[i].tip_mm, f.rows[i].tip_mm);  // shortest round-trip: exact
    EXPECT_EQ(back.rows[i].rep, f.rows[i].rep);
    EXPECT_EQ(*back.rows[i].measured_kpa, *f.rows[i].measured_kpa);
    EXPECT_EQ(*back.rows[i].t_s, *f.rows[i].t_s);
  }
  // Byte-identical when written again.
  WriteSamples(dir / "t.csv", back);
  EXPECT_EQ(ReadText(dir / "s.csv"), ReadText(dir / "t.csv"));
}

TEST(Samples, ColumnOrderIsFreeAndUnknownColumnsAreIgnored) {
  ScratchDir dir;
  WriteText(dir / "s.csv", "z_mm,note,y_mm,x_mm,p3_kpa,p2_kpa,p1_kpa\n210,a,1,2,3,4,5\n");
  const SampleFile f = ReadSamples(dir / "s.csv");
  ASSERT_EQ(f.rows.size(), 1u);
  EXPECT_EQ(f.rows[0].pressures_kpa, Vec3(5, 4, 3));
  EXPECT_EQ(f.rows[0].tip_mm, Vec3(2, 1, 210));
  EXPECT_FALSE(f.rows[0].rep.has_value());
}

TEST(Samples, EveryMalformedCaseNamesFileLineAndColumn) {
  ScratchDir dir;
  const std::string h = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n";
  const std::string p = dir / "bad.csv";
  EXPECT_EQ(ErrorReading(dir / "missing.csv").rfind(dir / "missing.csv: cannot open", 0), 0u);
  WriteText(p, "");
  EXPECT_EQ(ErrorReading(p), p + ":1:1: empty file: no header line");
  WriteText(p, h);
  EXPECT_EQ(ErrorReading(p), p + ":1:1: no data rows after the header");
  WriteText(p, "p1_kpa,p2_kpa,x_mm,y_mm,z_mm\n0,0,0,0,210\n");
  EXPECT_EQ(ErrorReading(p), p + ":1:1: missing required column 'p3_kpa'");
  WriteText(p, h + "0,0,0,0,0,210\n0,0,abc,0,0,210\n");
  EXPECT_EQ(ErrorReading(p), p + ":3:5: column 'p3_kpa': 'abc' is not a number");
  WriteText(p, h + "0,0,0,NaN,0,210\n");
  EXPECT_EQ(ErrorReading(p), p + ":2:7: column 'x_mm': 'NaN' is not finite");
  WriteText(p, h + "0,0,0,0,-inf,210\n");
  EXPECT_EQ(ErrorReading(p), p + ":2:9: column 'y_mm': '-inf' is not finite");
  WriteText(p, h + "0,0,0,0,0\n");
  EXPECT_EQ(ErrorReading(p), p + ":2:10: expected 6 fields, found 5");
  WriteText(p, "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,x_mm\n0,0,0,0,0,210,1\n");
  EXPECT_EQ(ErrorReading(p), p + ":1:37: duplicate column 'x_mm'");
  WriteText(p, "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep\n0,0,0,0,0,210,1.5\n");
  EXPECT_EQ(ErrorReading(p), p + ":2:15: column 'rep': '1.5' is not an integer");
}

TEST(Samples, RepetitionsAreAveragedInOrderOfFirstAppearance) {
  SampleFile f;
  auto add = [&](Vec3 p, Vec3 tip) { f.rows.push_back(SampleRow{p, tip, {}, {}, {}}); };
  add({40, 0, 0}, {1, 2, 3});
  add({0, 0, 0}, {0, 0, 210});
  add({40, 0, 0}, {3, 4, 5});
  add({40, 0, 0}, {5, 6, 7});
  const Pairs p = AverageRepetitions(f);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.pressures_kpa[0], Vec3(40, 0, 0));
  EXPECT_EQ(p.tips_mm[0], Vec3(3, 4, 5));
  EXPECT_EQ(p.repetitions[0], 3);
  EXPECT_EQ(p.tips_mm[1], Vec3(0, 0, 210));
}

TEST(Split, PaperSplitOnThePapersGrid) {
  const Pairs grid = Grid({0, 40, 80, 120, 160, 200});
  const Split s = MakeSplit(grid, SplitKind::kPaper);
  EXPECT_EQ(s.train.size(), 108u);
  EXPECT_EQ(s.test.size(), 108u);
  for (auto i : s.train) {
    const double p1 = grid.pressures_kpa[i][0];
    EXPECT_TRUE(p1 == 0 || p1 == 80 || p1 == 160) << p1;
  }
  for (auto i : s.test) {
    const double p1 = grid.pressures_kpa[i][0];
    EXPECT_TRUE(p1 == 40 || p1 == 120 || p1 == 200) << p1;
  }
}

TEST(Split, PaperSplitOnOtherLevelsAndAll) {
  const Pairs grid = Grid({10, 35, 60, 85, 110});  // five levels: 3 train, 2 test
  const Split s = MakeSplit(grid, SplitKind::kPaper);
  EXPECT_EQ(s.train.size(), 75u);
  EXPECT_EQ(s.test.size(), 50u);
  for (auto i : s.test) {
    const double p1 = grid.pressures_kpa[i][0];
    EXPECT_TRUE(p1 == 35 || p1 == 85) << p1;
  }
  const Split all = MakeSplit(grid, SplitKind::kAll);
  EXPECT_EQ(all.train.size(), 125u);
  EXPECT_EQ(all.test, all.train);
  EXPECT_THROW(MakeSplit(Grid({50}), SplitKind::kPaper), Error);
  EXPECT_THROW(ParseSplit("half"), Error);
}

TEST(Elongation, RequiresEqualPressures) {
  ScratchDir dir;
  WriteText(dir / "e.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n20,20,20,0,0,215\n20,21,20,0,0,215\n");
  try {
    ReadElongation(dir / "e.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "e.csv" + ":3:4: elongation run needs p1 = p2 = p3 on every row");
  }
}

TEST(Targets, PredictionsAndRunsRoundTrip) {
  ScratchDir dir;
  std::vector<Target> targets = {{Vec3(1, 2, 200), 0.0}, {Vec3(-3.25, 0, 199), 0.5}};
  WriteTargets(dir / "t.csv", targets, {"figure8"});
  const auto t = ReadTargets(dir / "t.csv");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[1].tip_mm, targets[1].tip_mm);
  EXPECT_EQ(*t[1].t_s, 0.5);

  std::vector<PredictionRow> pred = {{targets[0], {Vec3(0, 10, 200), PredictionStatus::kClamped}},
                                     {targets[1], {Vec3(1, 2, 3), PredictionStatus::kUnreachable}}};
  WritePredictions(dir / "p.csv", pred);
  EXPECT_EQ(ReadText(dir / "p.csv").substr(0, 49), "x_mm,y_mm,z_mm,t_s,p1_kpa,p2_kpa,p3_kpa,status\n1,");
  const auto pb = ReadPredictions(dir / "p.csv");
  ASSERT_EQ(pb.size(), 2u);
  EXPECT_EQ(pb[0].prediction.status, PredictionStatus::kClamped);
  EXPECT_EQ(pb[1].prediction.pressures_kpa, Vec3(1, 2, 3));

  std::vector<RunRow> run(1);
  run[0].target_mm = Vec3(1, 2, 3);
  run[0].commanded_kpa = Vec3(4, 5, 6);
  run[0].measured_mm = Vec3(1, 2, 4);
  run[0].error_mm = 1.0;
  WriteRun(dir / "r.csv", run, {"run"});
  const auto rb = ReadRun(dir / "r.csv");
  ASSERT_EQ(rb.size(), 1u);
  EXPECT_EQ(rb[0].measured_mm, Vec3(1, 2, 4));
  EXPECT_EQ(rb[0].error_mm, 1.0);
  WriteText(dir / "bad.csv", "x_mm,y_mm,z_mm,p1_kpa,p2_kpa,p3_kpa,status\n0,0,0,0,0,0,fine\n");
  EXPECT_THROW(ReadPredictions(dir / "bad.csv"), Error);
}

}  // namespace
}  // namespace softik
