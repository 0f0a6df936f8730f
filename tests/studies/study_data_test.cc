// `softik study paper` on recorded data as it comes: vacuum and asymmetric
// limits (-20:34 kPa) from collection to calibration and report, grids with
// points deleted, grids of other sizes, elongation runs that do not start at
// 0 kPa, and files without a rep column. Each study is small (a few seconds).
#include <gtest/gtest.h>

#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/dataset.h"
#include "test_util.h"

namespace softik {
namespace {

using nlohmann::json;
using softik::testing::ReadText;
using softik::testing::RunSoftik;
using softik::testing::ScratchDir;
using softik::testing::WriteText;

const std::string kSmall = softik::testing::kSmallStudy;
const std::vector<std::string> kModels = {"bp", "analytical", "inversion-bp",
                                          "inversion-analytical"};

// The lines of `text` split at '\n' (comments and header kept).
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

std::string Join(const std::vector<std::string>& fields) {
  std::string s;
  for (const auto& f : fields) s += (s.empty() ? "" : ",") + f;
  return s;
}

// The CSV `text` without the data rows for which `drop(fields)` is true and,
// when `column` is given, without that column.
std::string Edit(const std::string& text,
                 const std::function<bool(const std::vector<std::string>&)>& drop,
                 const std::string& column = "") {
  std::string out;
  int col = -1;
  bool header = true;
  for (const std::string& line : Lines(text)) {
    if (line.empty() || line[0] == '#') {
      out += line + "\n";
      continue;
    }
    std::vector<std::string> f = Fields(line);
    if (header) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == column) col = static_cast<int>(i);
      }
      header = false;
    } else if (drop && drop(f)) {
      continue;
    }
    if (col >= 0) f.erase(f.begin() + col);
    out += Join(f) + "\n";
  }
  return out;
}

json Metrics(const ScratchDir& dir, const std::string& study) {
  return json::parse(ReadText(dir / (study + "/metrics.json")));
}

// Every pressure the study commanded or predicted is within [lo, hi], and
// Table 1 holds the paper's four models.
void ExpectWithin(const ScratchDir& dir, const std::string& study, double lo, double hi) {
  for (const std::string& model : kModels) {
    const CsvTable run =
        CsvTable::Parse("run", ReadText(dir / (study + "/runs/" + model + ".csv")));
    ASSERT_FALSE(run.rows().empty()) << model;
    for (const auto& row : run.rows()) {
      for (int c = 3; c < 6; ++c) {
        EXPECT_GE(run.Number(row, c), lo) << study << " " << model;
        EXPECT_LE(run.Number(row, c), hi) << study << " " << model;
      }
    }
  }
  const std::string table = ReadText(dir / (study + "/table1.csv"));
  for (const std::string& model : kModels)
    EXPECT_NE(table.find("\n" + model + ","), std::string::npos) << model;
}

// The study collects on -20:34; the same study on the files it collected,
// and `softik calibrate` on its elongation run, agree with it.
TEST(StudyData, VacuumLimitsThroughTheWholeStudy) {
  ScratchDir dir;
  auto r = RunSoftik("study paper --out c --limits -20:34 --seed 5 " + kSmall, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<double> levels = {-20, -9.2, 1.6, 12.4, 23.2, 34};
  EXPECT_EQ(Metrics(dir, "c")["options"]["grid_levels_kpa"].get<std::vector<double>>(), levels);
  // The grid and the elongation run, written cleanly.
  const std::string samples = ReadText(dir / "c/data/samples.csv");
  const std::string elongation = ReadText(dir / "c/data/elongation.csv");
  EXPECT_NE(samples.find("grid levels=-20,-9.2,1.6,12.4,23.2,34 "), std::string::npos);
  EXPECT_NE(elongation.find("elongation levels=-20,-14.6,-9.2,-3.8,1.6,7,12.4,17.8,23.2,28.6,34 "),
            std::string::npos);
  std::set<double> p1;
  for (const auto& row : ReadSamples(dir / "c/data/samples.csv").rows)
    p1.insert(row.pressures_kpa[0]);
  EXPECT_EQ(p1, std::set<double>(levels.begin(), levels.end()));
  // The paper split on these levels: -20, 1.6, 23.2 train; -9.2, 12.4, 34 test.
  std::set<double> tested;
  const CsvTable eval = CsvTable::Parse("eval", ReadText(dir / "c/eval/bp.csv"));
  const int true_p1 = eval.Require("true_p1_kpa");
  for (const auto& row : eval.rows()) tested.insert(eval.Number(row, true_p1));
  EXPECT_EQ(tested, (std::set<double>{-9.2, 12.4, 34}));
  ExpectWithin(dir, "c", -20, 34);
  // Fig. 7's axes span the limits, vacuum included.
  const std::string fig7 = ReadText(dir / "c/figures/fig7.svg");
  EXPECT_NE(fig7.find(">-20</text>"), std::string::npos);

  // The same study on the collected files.
  r = RunSoftik(
      "study paper --out d --limits -20:34 --seed 5 --data c/data/samples.csv "
      "--elongation c/data/elongation.csv " +
          kSmall,
      dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Metrics(dir, "d")["options"]["limits_kpa"], "-20:34");
  EXPECT_EQ(Metrics(dir, "d")["options"]["grid_levels_kpa"].get<std::vector<double>>(), levels);
  ExpectWithin(dir, "d", -20, 34);
  // `softik calibrate` on the run from -20 kPa: the study's calibration.
  r = RunSoftik("calibrate --data c/data/elongation.csv --out a.json --limits -20:34 --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const json cal = Metrics(dir, "d")["calibration"];
  EXPECT_DOUBLE_EQ(json::parse(r.out)["k_per_mpa"].get<double>(), cal["k_per_mpa"].get<double>());
  EXPECT_DOUBLE_EQ(json::parse(r.out)["l0_mm"].get<double>(), cal["l0_mm"].get<double>());
}

// A 6x6x6 grid with points and a whole p1 level deleted, and neither file
// with a rep column.
TEST(StudyData, IncompleteGridWithoutRepColumns) {
  ScratchDir dir;
  ASSERT_EQ(RunSoftik("collect grid --out g.csv --repeats 2 --seed 2", dir.path()).status, 0);
  ASSERT_EQ(RunSoftik("collect elongation --out e.csv --repeats 2 --seed 2", dir.path()).status, 0);
  int n = 0;
  WriteText(dir / "holes.csv", Edit(
                                   ReadText(dir / "g.csv"),
                                   [&](const std::vector<std::string>& f) {
                                     return f[0] == "120" || (f[1] == "40" && f[2] == "80") ||
                                            ++n % 17 == 0;
                                   },
                                   "rep"));
  WriteText(dir / "e-norep.csv", Edit(ReadText(dir / "e.csv"), nullptr, "rep"));
  const SampleFile holes = ReadSamples(dir / "holes.csv");
  ASSERT_FALSE(holes.rows.front().rep.has_value());
  ASSERT_LT(AverageRepetitions(holes).size(), 180u);
  const auto r =
      RunSoftik("study paper --out s --seed 2 --data holes.csv --elongation e-norep.csv " + kSmall,
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  ExpectWithin(dir, "s", 0, 200);
  // The split alternates over the p1 levels present: 0, 80, 200 train; 40, 160 test.
  std::set<double> tested;
  const CsvTable eval = CsvTable::Parse("eval", ReadText(dir / "s/eval/bp.csv"));
  for (const auto& row : eval.rows()) tested.insert(eval.Number(row, eval.Require("true_p1_kpa")));
  EXPECT_EQ(tested, (std::set<double>{40, 160}));
}

// Grids of 4, 5 and 7 levels, with an elongation run from 20 kPa.
TEST(StudyData, GridsOfOtherSizesAndAnElongationRunWithoutZero) {
  ScratchDir dir;
  ASSERT_EQ(
      RunSoftik("collect elongation --out e20.csv --limits 20:200 --repeats 2 --seed 4", dir.path())
          .status,
      0);
  EXPECT_EQ(ReadElongation(dir / "e20.csv").rows.front().pressures_kpa[0], 20.0);
  const std::vector<std::pair<std::string, std::size_t>> grids = {
      {"0:200:50", 5}, {"0,66,133,200", 4}, {"0:198:33", 7}};
  for (const auto& [levels, count] : grids) {
    const std::string name = "g" + std::to_string(count);
    ASSERT_EQ(
        RunSoftik("collect grid --out " + name + ".csv --repeats 1 --seed 4 --levels " + levels,
                  dir.path())
            .status,
        0);
    const auto r = RunSoftik("study paper --out " + name + " --seed 4 --data " + name +
                                 ".csv --elongation e20.csv " + kSmall,
                             dir.path());
    ASSERT_EQ(r.status, 0) << levels << ": " << r.err;
    ExpectWithin(dir, name, 0, 200);
    const CsvTable eval = CsvTable::Parse("eval", ReadText(dir / (name + "/eval/bp.csv")));
    EXPECT_EQ(eval.rows().size(), count * count * (count / 2))
        << levels;  // the even-ranked p1 levels
  }
}

}  // namespace
}  // namespace softik
