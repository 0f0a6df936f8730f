// `softik study paper --data` on samples recorded from one simulated
// configuration (build seed 4, limits -20:34 kPa) while the default rig is
// another: without --rig nothing is driven and Table 1 is an offline
// estimate through a surrogate of the data; those estimates are checked
// against driving the configuration the data came from with the study's own
// model files along its own figure-8. With --rig sim, the study warns when
// the samples' provenance names another build, and says so when it does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/types.h"
#include "test_util.h"

namespace softik {
namespace {

using nlohmann::json;
using softik::testing::ReadText;
using softik::testing::RunSoftik;
using softik::testing::ScratchDir;
using softik::testing::WriteText;

const std::string kStudy =
    "--quick --repeats 2 --from 12 --to 13 --lrs 0.01,0.1 --epochs 80 --waypoints 41 --grid-repeats 1 "
    "--no-pointer --limits -20:34 --seed 3";

// Records a grid and an elongation run from the simulated build seed 4
// (b4.json) on -20:34 kPa, three passes each.
void Record(const ScratchDir& dir) {
  WriteText(dir / "b4.json", R"({"build":{"seed":4}})");
  for (const char* what : {"grid --out g.csv", "elongation --out e.csv"}) {
    const auto r = RunSoftik(std::string("collect ") + what + " --rig-config b4.json --limits -20:34 --repeats 3 --seed 2",
                             dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
}

std::map<std::string, double> TrueMeans(const std::string& table1_csv) {
  const CsvTable t = CsvTable::Parse("table1.csv", table1_csv);
  const int model = t.Require("model"), mean = t.Require("true_mean_mm");
  std::map<std::string, double> out;
  for (const auto& row : t.rows()) out[row.fields[static_cast<std::size_t>(model)]] = t.Number(row, mean);
  return out;
}

TEST(OfflineStudy, TableOneEstimatesTheActuatorTheDataCameFromWithoutDrivingAnother) {
  ScratchDir dir;
  Record(dir);
  const auto r = RunSoftik("study paper --out s --data g.csv --elongation e.csv " + kStudy, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("offline estimates"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;

  // Nothing drove the default rig: every drive's rig is the surrogate.
  const json metrics = json::parse(ReadText(dir / "s/metrics.json"));
  ASSERT_TRUE(metrics.contains("offline"));
  EXPECT_EQ(metrics["rig"].get<std::string>().rfind("offline surrogate", 0), 0u) << metrics["rig"];
  const std::map<std::string, double> offline = TrueMeans(ReadText(dir / "s/table1.csv"));
  ASSERT_GE(offline.size(), 8u);
  for (const auto& [model, mean] : offline) {
    for (const std::string& run : {"s/runs/" + model + ".csv", "s/runs/test/" + model + ".csv"}) {
      const std::string text = ReadText(dir / run);
      EXPECT_NE(text.find("# rig offline surrogate"), std::string::npos) << run;
      EXPECT_EQ(text.find("# rig sim"), std::string::npos) << run;
    }
  }
  const std::string report = ReadText(dir / "s/report.md");
  EXPECT_NE(report.find("Offline estimates: no rig was driven"), std::string::npos);
  EXPECT_NE(report.find("The workspace is the recorded data's"), std::string::npos);

  // Each model file driven along the study's figure-8 on the data's own
  // configuration (the same commands: the plans are open-loop). The offline
  // estimate must be within 15 % of the true error driven there for every
  // model well above the surrogate's resolution (its own error on held-out
  // rows, noise taken out); below that, within the resolution.
  const double resolution = metrics["offline"]["resolution_mm"].get<double>();
  EXPECT_GT(resolution, 0.0);
  EXPECT_LT(resolution, 1.0);
  int at_15_percent = 0;
  for (const auto& [model, estimate] : offline) {
    const auto d = RunSoftik("drive --model s/models/" + model +
                                 ".json --targets s/data/figure8.csv --out d-" + model +
                                 ".csv --rig sim --rig-config b4.json --limits -20:34 --seed 9 --json",
                             dir.path());
    ASSERT_EQ(d.status, 0) << model << ": " << d.err;
    const double driven = json::parse(d.out)["true_mean_mm"].get<double>();
    const bool resolved = driven >= 2.0 * resolution;
    at_15_percent += resolved;
    EXPECT_NEAR(estimate, driven, resolved ? 0.15 * driven : resolution)
        << model << ": offline " << estimate << " mm, driven " << driven << " mm (resolution " << resolution
        << " mm)";
  }
  EXPECT_GE(at_15_percent, static_cast<int>(offline.size()) / 2);

  // The stated resolution is not flattering: along the figure-8 (bp's
  // commands), the surrogate's noise-free tip is that far from the
  // actuator's, within half as much again.
  const auto tips = [&](const std::string& file) {
    const CsvTable t = CsvTable::Parse(file, ReadText(dir / file));
    std::vector<Vec3> out;
    const int x = t.Require("true_x_mm"), y = t.Require("true_y_mm"), z = t.Require("true_z_mm");
    for (const auto& row : t.rows()) out.emplace_back(t.Number(row, x), t.Number(row, y), t.Number(row, z));
    return out;
  };
  const std::vector<Vec3> surrogate = tips("s/runs/bp.csv"), actuator = tips("d-bp.csv");
  ASSERT_EQ(surrogate.size(), actuator.size());
  double ss = 0.0;
  for (std::size_t n = 0; n < surrogate.size(); ++n) ss += (surrogate[n] - actuator[n]).squaredNorm();
  EXPECT_LT(std::sqrt(ss / static_cast<double>(surrogate.size())), 1.5 * resolution);
}

TEST(OfflineStudy, DataWithARigSaysWhatItTakesTheRigToBe) {
  ScratchDir dir;
  Record(dir);
  // The built-in simulated rig is another build than the samples': a warning.
  auto r = RunSoftik("study paper --out other --data g.csv --elongation e.csv --rig sim " + kStudy, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("softik: warning: the samples came from `sim "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("driving another"), std::string::npos) << r.err;
  EXPECT_NE(ReadText(dir / "other/report.md").find("**but** the samples came from"), std::string::npos);
  EXPECT_FALSE(json::parse(ReadText(dir / "other/metrics.json")).contains("offline"));
  // The configuration the samples came from: no warning, and the report says why.
  r = RunSoftik("study paper --out same --data g.csv --elongation e.csv --rig sim --rig-config b4.json " + kStudy,
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(ReadText(dir / "same/report.md").find("shows the same simulated build and configuration"),
            std::string::npos);
}

}  // namespace
}  // namespace softik
