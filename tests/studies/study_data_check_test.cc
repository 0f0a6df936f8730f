// CheckStudyData: what the paper study needs of given data, on grids that
// are complete, incomplete, of other sizes, on vacuum limits, without rep
// columns, and elongation runs that do not start at 0 kPa.
#include "studies/study_data_check.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "models/analytical_model.h"

namespace softik {
namespace {

std::vector<double> Levels(double lo, double hi, int n) {
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(lo + (hi - lo) * k / (n - 1));
  return out;
}

// Every combination of `levels` (p1 slowest), `reps` passes, tips from the
// analytical model; rows for which `drop` is true are left out. The rows
// carry the lines they would have in a file named `path` (header on line 1).
SampleFile Grid(const std::vector<double>& levels, int reps = 2,
                const std::function<bool(const Vec3&)>& drop = nullptr, bool with_rep = true,
                const std::string& path = "grid.csv") {
  SampleFile f;
  f.path = path;
  for (int r = 1; r <= reps; ++r) {
    for (double a : levels) {
      for (double b : levels) {
        for (double c : levels) {
          const Vec3 p(a, b, c);
          if (drop && drop(p)) continue;
          SampleRow row;
          row.pressures_kpa = p;
          row.tip_mm = AnalyticalTipMm(AnalyticalParameters{}, p);
          if (with_rep) row.rep = r;
          f.rows.push_back(row);
          f.lines.push_back(static_cast<int>(f.rows.size()) + 1);
        }
      }
    }
  }
  return f;
}

SampleFile Elongation(const std::vector<double>& pressures, const std::string& path = "elong.csv") {
  SampleFile f;
  f.path = path;
  for (double p : pressures) {
    SampleRow row;
    row.pressures_kpa = Vec3::Constant(p);
    row.tip_mm = Vec3(0, 0, AnalyticalLengthMm(AnalyticalParameters{}, p));
    f.rows.push_back(row);
    f.lines.push_back(static_cast<int>(f.rows.size()) + 1);
  }
  return f;
}

const SampleFile kElongation = Elongation(Levels(0, 200, 11));

// The input Error CheckStudyData throws, or "" when it does not.
std::string ErrorOf(const SampleFile& samples, const SampleFile& elongation,
                    const PressureLimits& limits = {}) {
  try {
    CheckStudyData(samples, elongation, limits);
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  return "";
}

TEST(StudyDataCheck, TheFullPaperGridPassesWithoutNotes) {
  const StudyDataCheck check =
      CheckStudyData(Grid(Levels(0, 200, 6)), kElongation, PressureLimits{});
  EXPECT_EQ(check.p1_levels, Levels(0, 200, 6));
  EXPECT_TRUE(check.notes.empty()) << check.notes.front();
}

TEST(StudyDataCheck, GridsOfOtherSizesPass) {
  for (int n : {3, 4, 5, 7, 8}) {
    const StudyDataCheck check =
        CheckStudyData(Grid(Levels(0, 200, n)), kElongation, PressureLimits{});
    EXPECT_EQ(check.p1_levels.size(), static_cast<std::size_t>(n));
    EXPECT_TRUE(check.notes.empty()) << n << ": " << check.notes.front();
  }
}

TEST(StudyDataCheck, VacuumLimitsPass) {
  const PressureLimits vacuum{-20, 34};
  const StudyDataCheck check = CheckStudyData(Grid(Levels(-20, 34, 6)),
                                              Elongation({-20, 0, 20, 34, -20, 0, 20, 34}), vacuum);
  EXPECT_EQ(check.p1_levels.front(), -20.0);
  EXPECT_EQ(check.grid.levels, Levels(-20, 34, 6));
  EXPECT_EQ(check.grid.expected, 216u);
  EXPECT_TRUE(check.notes.empty()) << check.notes.front();
}

TEST(StudyDataCheck, MissingGridPointsAreNotedFirstFewAndCount) {
  // Seven points gone from every pass, and one more from the second pass
  // only (it is still measured once, so it is present).
  const std::vector<Vec3> gone = {{0, 40, 80},    {40, 0, 0},    {80, 80, 80},   {120, 200, 0},
                                  {160, 40, 160}, {200, 0, 200}, {200, 200, 200}};
  int pass = 0;
  SampleFile f = Grid(Levels(0, 200, 6), 2, [&](const Vec3& p) {
    if (p == Vec3::Zero()) ++pass;
    if (pass == 2 && p == Vec3(0, 0, 40)) return true;
    for (const Vec3& g : gone) {
      if (g == p) return true;
    }
    return false;
  });
  const StudyDataCheck check = CheckStudyData(f, kElongation, PressureLimits{});
  ASSERT_EQ(check.notes.size(), 1u);
  EXPECT_EQ(
      check.notes[0],
      "grid.csv: 7 of the 216 points of its 6x6x6 grid (levels 0, 40, 80, 120, 160, 200 kPa) are "
      "missing, in kPa: (0, 40, 80), (40, 0, 0), (80, 80, 80), (120, 200, 0), (160, 40, 160) and 2 "
      "more; "
      "the study uses the 209 present");
  const GridCoverage grid = FindGridCoverage(AverageRepetitions(f));
  ASSERT_TRUE(grid.is_grid());
  EXPECT_EQ(grid.missing, gone);
}

TEST(StudyDataCheck, AWholeMissingP1LevelIsNotedAndTheSplitAlternatesOverTheRest) {
  const SampleFile f = Grid(Levels(0, 200, 6), 1, [](const Vec3& p) { return p[0] == 120; });
  const StudyDataCheck check = CheckStudyData(f, kElongation, PressureLimits{});
  EXPECT_EQ(check.p1_levels, (std::vector<double>{0, 40, 80, 160, 200}));
  ASSERT_EQ(check.notes.size(), 1u);
  EXPECT_NE(check.notes[0].find("36 of the 216 points"), std::string::npos) << check.notes[0];
  EXPECT_NE(check.notes[0].find("(120, 0, 0)"), std::string::npos) << check.notes[0];
  EXPECT_NE(check.notes[0].find("and 31 more"), std::string::npos) << check.notes[0];
  // DATA.md's rule on the levels present: 0, 80, 200 train; 40, 160 test.
  const Pairs pairs = AverageRepetitions(f);
  const Split split = MakeSplit(pairs, SplitKind::kPaper);
  for (std::size_t i : split.train) {
    const double p1 = pairs.pressures_kpa[i][0];
    EXPECT_TRUE(p1 == 0 || p1 == 80 || p1 == 200) << p1;
  }
}

TEST(StudyDataCheck, ScatteredPressuresAreNotedAsNotAGrid) {
  SampleFile f;
  f.path = "scattered.csv";
  for (int i = 0; i < 60; ++i) {
    SampleRow row;
    row.pressures_kpa = Vec3((i * 37) % 200, (i * 53 + 11) % 200, (i * 71 + 23) % 200);
    row.tip_mm = AnalyticalTipMm(AnalyticalParameters{}, row.pressures_kpa);
    f.rows.push_back(row);
  }
  const StudyDataCheck check = CheckStudyData(f, kElongation, PressureLimits{});
  ASSERT_EQ(check.notes.size(), 2u);  // not a grid; no rep column
  EXPECT_NE(check.notes[0].find(
                "scattered.csv: the commanded pressures are not a grid (60 distinct points"),
            std::string::npos)
      << check.notes[0];
  EXPECT_FALSE(FindGridCoverage(AverageRepetitions(f)).is_grid());
}

TEST(StudyDataCheck, NoRepColumnIsNoted) {
  const SampleFile f = Grid(Levels(0, 200, 6), 2, nullptr, false);
  const StudyDataCheck check = CheckStudyData(f, Elongation(Levels(0, 200, 11)), PressureLimits{});
  ASSERT_EQ(check.notes.size(), 1u);
  EXPECT_EQ(
      check.notes[0],
      "grid.csv: no rep column: the 432 rows are averaged by commanded pressures into 216 pairs, "
      "and the history-aware model takes them as one pass");
}

TEST(StudyDataCheck, AnElongationRunWithoutZeroIsNotedNotRefused) {
  const StudyDataCheck check = CheckStudyData(
      Grid(Levels(20, 200, 6)), Elongation(Levels(20, 200, 10)), PressureLimits{20, 200});
  ASSERT_EQ(check.notes.size(), 1u);
  EXPECT_EQ(check.notes[0],
            "elong.csv: the elongation run starts at 20 kPa, not at 0 kPa: l0, the length at 0 "
            "kPa, is the "
            "fitted law's extrapolation");
}

TEST(StudyDataCheck, PressuresOutsideTheLimitsAreRefusedNamingTheLine) {
  // The default 0:200 grid given to a study on -20:34.
  EXPECT_EQ(
      ErrorOf(Grid(Levels(0, 200, 6)), Elongation({-20, 0, 20, 34}), PressureLimits{-20, 34}),
      "grid.csv:3: commanded pressures (0, 0, 40) kPa are outside the limits -20:34 kPa (430 of "
      "432 "
      "rows are); the study keeps every row within its limits: give --limits covering the file's "
      "0:200 kPa");
  // A -20:34 grid given to a study on the default limits.
  EXPECT_NE(ErrorOf(Grid(Levels(-20, 34, 6)), kElongation)
                .find("grid.csv:2: commanded pressures (-20, -20, -20)"),
            std::string::npos);
  // The elongation run too.
  EXPECT_NE(
      ErrorOf(Grid(Levels(0, 150, 6)), kElongation, PressureLimits{0, 150})
          .find(
              "elong.csv:10: commanded pressures (160, 160, 160) kPa are outside the limits 0:150"),
      std::string::npos);
  // Rows made in memory are named as such.
  SampleFile collected = Grid(Levels(0, 200, 6));
  collected.path.clear();
  collected.lines.clear();
  EXPECT_EQ(ErrorOf(collected, kElongation, PressureLimits{0, 150}).substr(0, 36),
            "the samples: commanded pressures (0,");
}

TEST(StudyDataCheck, TooFewP1LevelsAreRefused) {
  EXPECT_EQ(ErrorOf(Grid({0, 200}), kElongation),
            "grid.csv: the paper split needs at least three distinct p1 levels (sorted, the 1st, "
            "3rd, ... train "
            "and the 2nd, 4th, ... test; the models need two trained levels in every chamber); the "
            "file has 2: "
            "0, 200 kPa");
  const SampleFile one_p1 = Grid(Levels(0, 200, 6), 1, [](const Vec3& p) { return p[0] != 40; });
  EXPECT_NE(ErrorOf(one_p1, kElongation).find("the file has 1: 40 kPa"), std::string::npos);
  EXPECT_NE(ErrorOf(SampleFile{}, kElongation)
                .find("the samples: the paper split needs at least three distinct "
                      "p1 levels"),
            std::string::npos);
  // A chamber that does not vary in the training rows.
  const SampleFile flat_p3 = Grid(Levels(0, 200, 6), 1, [](const Vec3& p) { return p[2] != 80; });
  EXPECT_EQ(ErrorOf(flat_p3, kElongation),
            "grid.csv: p3 has the one level 80 kPa in the training rows of the paper split; the "
            "models need "
            "two levels or more in every chamber");
}

TEST(StudyDataCheck, TooFewTrainingPairsAreRefused) {
  // Three p1 levels, two of them train; 2 x 2 x 2 = 8 training pairs, 2 held out.
  const SampleFile sparse =
      Grid({0, 100, 200}, 1, [](const Vec3& p) { return p[1] == 100 || p[2] == 100; });
  EXPECT_EQ(ErrorOf(sparse, kElongation),
            "grid.csv: the paper split leaves 8 training pairs (distinct commanded pressures), of "
            "which 2 are "
            "held out for validation; the study needs at least 8 beyond them (10 training pairs)");
  // The 3x3x3 grid is enough: 18 training pairs, 4 held out.
  EXPECT_EQ(ErrorOf(Grid({0, 100, 200}, 1), kElongation), "");
}

TEST(StudyDataCheck, ElongationRunsThatCannotCalibrateAreRefused) {
  EXPECT_EQ(ErrorOf(Grid(Levels(0, 200, 6)), Elongation({40, 40, 40, 40})),
            "elong.csv: the elongation run has 4 rows at 40 kPa; the calibration needs at least 3 "
            "rows at two "
            "equal pressures or more (the paper: 0 to 200 kPa in steps of 20)");
  EXPECT_NE(ErrorOf(Grid(Levels(0, 200, 6)), Elongation({0, 200}))
                .find("elong.csv: the elongation run has 2 rows at 0, 200 kPa"),
            std::string::npos);
  SampleFile flat = Elongation(Levels(0, 200, 11));
  for (SampleRow& r : flat.rows) r.tip_mm.z() = 215;
  EXPECT_EQ(ErrorOf(Grid(Levels(0, 200, 6)), flat),
            "elong.csv: z_mm is 215 mm on every row of the elongation run; the calibration needs "
            "lengths that "
            "change with pressure");
}

}  // namespace
}  // namespace softik
