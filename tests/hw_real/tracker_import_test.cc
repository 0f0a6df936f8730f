// Import of Tracker's exported tables: every delimiter, decimal commas,
// unmarked frames, and the merge of two views with the commanded pressures.
#include "hw/tracker_import.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "test_util.h"

namespace softik::testing {
namespace {

TEST(TrackerImport, ReadsEachDelimiter) {
  const std::vector<std::pair<std::string, char>> cases = {
      {"mass A\nt\tx\ty\n0.0\t1.5\t200.25\n0.5\t-2\t201\n", '\t'},
      {"mass A\r\nt,x,y\r\n0.0,1.5,200.25\r\n0.5,-2,201\r\n\r\n", ','},
      {"\xEF\xBB\xBFmass A\nt;x;y\n0,0;1,5;200,25\n0,5;-2;201\n", ';'},
      {"mass A\n t   x   y\n0.0  1.5   200.25\n 0.5 -2 201  \n", ' '},
  };
  for (const auto& [text, delim] : cases) {
    const TrackerTable t = ParseTrackerTable("front.txt", text);
    EXPECT_EQ(t.delimiter, delim);
    EXPECT_EQ(t.track_name, "mass A");
    ASSERT_EQ(t.xy.size(), 2u) << text;
    EXPECT_TRUE(t.has_time);
    EXPECT_DOUBLE_EQ(t.t_s[1], 0.5);
    EXPECT_DOUBLE_EQ(t.xy[0].x(), 1.5);
    EXPECT_DOUBLE_EQ(t.xy[0].y(), 200.25);
    EXPECT_DOUBLE_EQ(t.xy[1].x(), -2);
  }
}

TEST(TrackerImport, ExtraColumnsAnyCaseAndUnmarkedFrames) {
  const TrackerTable t =
      ParseTrackerTable("f.txt", "tip\nT,X,Y,v_{x}\n0,1,2,9\n0.1,,,\n0.2,3,4,9\n");
  ASSERT_EQ(t.xy.size(), 3u);
  EXPECT_FALSE(t.xy[1].allFinite());
  EXPECT_DOUBLE_EQ(t.xy[2].y(), 4);
}

TEST(TrackerImport, ErrorsNameFileLineAndColumn) {
  auto error_of = [](const std::string& text) {
    try {
      ParseTrackerTable("side.txt", text);
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("mass A\nt,x,y\n0,1,abc\n"), "side.txt:3:5: 'y' is not a number: 'abc'");
  EXPECT_NE(error_of("mass A\nt,x\n0,1\n").find("side.txt:2:1: missing column 'y'"), std::string::npos);
  EXPECT_NE(error_of("mass A\nt,x,y\n0,1,2,3\n").find("side.txt:3:"), std::string::npos);
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("mass A\n").find("no column names"), std::string::npos);
  EXPECT_NE(error_of("mass A\nt,x,y\n").find("no rows"), std::string::npos);
  EXPECT_NE(error_of("mass A\nt,x,y\n0,1,inf\n").find("not a number"), std::string::npos);
}

TEST(TrackerImport, AxesSpecs) {
  const ViewAxes a = ParseViewAxes("-y,z");
  EXPECT_EQ(a.horizontal_axis, 1);
  EXPECT_EQ(a.horizontal_sign, -1.0);
  EXPECT_EQ(a.vertical_axis, 2);
  for (const char* bad : {"x", "x,x", "w,z", "x,z,y", ""}) {
    EXPECT_THROW(ParseViewAxes(bad), Error) << bad;
  }
}

TEST(TrackerImport, MergesTwoViewsWithTheScheduleByTime) {
  ScratchDir dir;
  // Front camera (x right, z up), side camera (-y right, z up), metres.
  WriteText(dir / "front.txt",
            "mass A\nt\tx\ty\n0.000\t0.000\t0.2100\n0.033\t0.000\t0.2101\n1.000\t0.0100\t0.2050\n"
            "1.033\t0.0101\t0.2050\n2.000\t-0.0050\t0.2150\n");
  WriteText(dir / "side.txt",
            "mass A\nt;x;y\n0,000;0,000;0,2102\n1,000;0,0200;0,2052\n2,000;-0,0030;0,2148\n");
  WriteText(dir / "schedule.csv",
            "p1_kpa,p2_kpa,p3_kpa,t_s,rep\n0,0,0,0.01,0\n80,0,0,1.02,0\n0,40,40,1.99,1\n");
  std::vector<TrackerView> views{{ReadTrackerTable(dir / "front.txt"), ParseViewAxes("x,z")},
                                 {ReadTrackerTable(dir / "side.txt"), ParseViewAxes("-y,z")}};
  TrackerImportOptions o;
  o.scale_to_mm = 1000.0;
  const SampleFile s = MergeTrackerViews(views, ReadSchedule(dir / "schedule.csv"), o);
  ASSERT_EQ(s.rows.size(), 3u);
  EXPECT_EQ(s.rows[1].pressures_kpa, Vec3(80, 0, 0));
  EXPECT_LT((s.rows[0].tip_mm - Vec3(0, 0, 210.1)).norm(), 1e-9);       // z: mean of both views
  EXPECT_LT((s.rows[1].tip_mm - Vec3(10.1, -20, 205.1)).norm(), 1e-9);  // front: nearest frame t=1.033
  EXPECT_LT((s.rows[2].tip_mm - Vec3(-5, 3, 214.9)).norm(), 1e-9);
  EXPECT_EQ(*s.rows[2].rep, 1);
  WriteSamples(dir / "samples.csv", s);
  EXPECT_EQ(ReadSamples(dir / "samples.csv").rows.size(), 3u);
  // A schedule time with no frame near it.
  WriteText(dir / "late.csv", "p1_kpa,p2_kpa,p3_kpa,t_s\n0,0,0,5\n");
  try {
    MergeTrackerViews(views, ReadSchedule(dir / "late.csv"), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("no marked frame within"), std::string::npos) << e.what();
  }
  // An axis no view measures.
  std::vector<TrackerView> one{{views[0].table, ParseViewAxes("x,z")}};
  EXPECT_THROW(MergeTrackerViews(one, ReadSchedule(dir / "schedule.csv"), o), Error);
}

TEST(TrackerImport, MergesByRow) {
  TrackerView a{ParseTrackerTable("a.txt", "A\nx,y\n1,2\n3,4\n"), ParseViewAxes("x,z")};
  TrackerView b{ParseTrackerTable("b.txt", "B\nx,y\n5,6\n7,8\n"), ParseViewAxes("y,z")};
  std::vector<ScheduleRow> sched(2);
  sched[1].pressures_kpa = Vec3(1, 2, 3);
  TrackerImportOptions o;
  o.match = TrackerImportOptions::Match::kRow;
  const SampleFile s = MergeTrackerViews({a, b}, sched, o);
  EXPECT_EQ(s.rows[1].tip_mm, Vec3(3, 7, 6));
  sched.pop_back();
  EXPECT_THROW(MergeTrackerViews({a, b}, sched, o), Error);  // counts differ
  o.match = TrackerImportOptions::Match::kTime;
  EXPECT_THROW(MergeTrackerViews({a, b}, sched, o), Error);  // no t column
}

// Found by fuzzing (tests/fuzz/fuzz_tracker): a track name with a lone CR
// (a line break to the samples reader) went into a comment of the merged
// samples, which then did not read back.
TEST(TrackerImport, ATrackNameWithALoneCrStillWritesReadableSamples) {
  TrackerView a{ParseTrackerTable("a.txt", "tip\r,x\nx,y\n1,2\n"), ParseViewAxes("x,z")};
  TrackerView b{ParseTrackerTable("b.txt", "B\nx,y\n5,6\n"), ParseViewAxes("y,z")};
  EXPECT_EQ(a.table.track_name, "tip\r,x");
  TrackerImportOptions o;
  o.match = TrackerImportOptions::Match::kRow;
  const SampleFile s = MergeTrackerViews({a, b}, std::vector<ScheduleRow>(1), o);
  const CsvTable back = CsvTable::Parse("samples.csv", FormatSamples(s));
  ASSERT_EQ(back.rows().size(), 1u);
  EXPECT_EQ(back.comments().size(), s.comments.size());
  EXPECT_EQ(back.Number(back.rows()[0], back.Require("x_mm")), 1.0);
}

}  // namespace
}  // namespace softik::testing
