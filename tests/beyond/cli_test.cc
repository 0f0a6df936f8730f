// The beyond-the-paper commands through the softik executable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/dataset.h"
#include "models/analytical_model.h"
#include "models/model_file.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::ReadText;
using testing::RunSoftik;
using testing::ScratchDir;

TEST(BeyondCli, TrainPredictWithUncertaintyAndDriveClosedLoop) {
  ScratchDir dir;
  auto r = RunSoftik("collect grid --out grid.csv --levels 0:200:50 --repeats 1 --seed 3", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("beyond train --data grid.csv --model ensemble --members 3 --hidden 5 --epochs 60 "
                "--out ens.json --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["kind"], "ensemble");
  EXPECT_EQ(LoadModel(dir / "ens.json").model->kind(), "ensemble");
  testing::WriteText(dir / "t.csv", "x_mm,y_mm,z_mm\n0,0,215\n5,-5,214\n0,0,400\n");
  r = RunSoftik("predict --model ens.json --targets t.csv --out p.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const CsvTable t = CsvTable::Parse("p.csv", ReadText(dir / "p.csv"));
  ASSERT_GE(t.Find("uncertainty_kpa"), 0);
  ASSERT_GE(t.Find("flag"), 0);
  EXPECT_EQ(t.rows()[2].fields[t.Find("flag")], "high-uncertainty");
  EXPECT_EQ(ReadPredictions(dir / "p.csv").size(), 3u);

  r = RunSoftik("beyond train --data grid.csv --model bp-hysteresis --hidden 5 --epochs 60 --out h.json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(LoadModel(dir / "h.json").model->kind(), "bp-hysteresis");
  testing::WriteText(dir / "path.csv", "x_mm,y_mm,z_mm\n0,0,212\n3,-3,212\n6,-6,211\n");
  r = RunSoftik("beyond drive --model h.json --targets path.csv --out run.csv --max-iterations 3 --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LE(j["mean_mm"].get<double>(), j["mean_before_mm"].get<double>() + 0.5);
  EXPECT_EQ(ReadRun(dir / "run.csv").size(), 3u);

  // `softik drive --closed-loop` writes the extra columns; plain drive does not.
  r = RunSoftik("drive --model h.json --targets path.csv --out cl.csv --closed-loop --max-iterations 2",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const CsvTable cl = CsvTable::Parse("cl.csv", ReadText(dir / "cl.csv"));
  // Closed loop averages 4 tip measurements per correction unless told otherwise.
  EXPECT_NE(ReadText(dir / "cl.csv").find(" measurements=4 "), std::string::npos);
  ASSERT_GE(cl.Find("iterations"), 0);
  for (const auto& row : cl.rows()) EXPECT_LE(cl.Integer(row, cl.Find("iterations")), 2);
  EXPECT_EQ(ReadRun(dir / "cl.csv").size(), 3u);
  r = RunSoftik("drive --model h.json --targets path.csv --out cl2.csv --closed-loop --max-iterations 1 "
                "--measurements 2",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(ReadText(dir / "cl2.csv").find(" measurements=2 "), std::string::npos);
  r = RunSoftik("drive --model h.json --targets path.csv --out open.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(CsvTable::Parse("open.csv", ReadText(dir / "open.csv")).Find("iterations"), 0);
  r = RunSoftik("drive --model h.json --targets path.csv --out bad.csv --closed-loop --max-iterations -1",
                dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
}

// The ensemble's members train on every pair unless --bootstrap; the model
// file records which, and `softik learn` retrains the same way. A file
// without the option was written before it existed, when every ensemble was
// a bootstrap ensemble.
TEST(BeyondCli, EnsembleRecordsWhetherItsMembersTrainOnBootstrapSamples) {
  ScratchDir dir;
  auto r = RunSoftik("collect grid --out grid.csv --levels 0:200:50 --repeats 1 --seed 3", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string train = "train --data grid.csv --model ensemble --members 2 --hidden 4 --epochs 30 ";
  r = RunSoftik(train + "--out all.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["bootstrap"], false);
  r = RunSoftik(train + "--bootstrap --out boot.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["bootstrap"], true);
  r = RunSoftik("beyond train --data grid.csv --model ensemble --members 2 --hidden 4 --epochs 30 --bootstrap "
                "--out beyond.json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  auto options = [&](const std::string& file) {
    return nlohmann::json::parse(ReadText(dir / file))["provenance"]["options"];
  };
  EXPECT_EQ(options("all.json")["bootstrap"], false);
  EXPECT_EQ(options("boot.json")["bootstrap"], true);
  EXPECT_EQ(options("beyond.json")["bootstrap"], true);
  EXPECT_NE(nlohmann::json::parse(ReadText(dir / "all.json"))["model"].dump(),
            nlohmann::json::parse(ReadText(dir / "boot.json"))["model"].dump());
  // all.json as an older softik wrote it: no "bootstrap" among the options.
  auto old = nlohmann::json::parse(ReadText(dir / "all.json"));
  old["provenance"]["options"].erase("bootstrap");
  testing::WriteText(dir / "old.json", old.dump());
  r = RunSoftik("trajectory figure8 --waypoints 5 --out f8.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const std::string m : {"all", "old"}) {
    r = RunSoftik("learn --model " + m + ".json --data grid.csv --targets f8.csv --rounds 1 --out L" + m,
                  dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  EXPECT_EQ(options("Lall/model.json")["bootstrap"], false);
  EXPECT_EQ(options("Lold/model.json")["bootstrap"], true);
}

TEST(BeyondCli, BpHysteresisTakesThePlayFormWhenTheRowsCarryTheSensorsPressures) {
  ScratchDir dir;
  auto r = RunSoftik("collect excitation --steps 240 --seed 4 --out ex.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const CsvTable ex = CsvTable::Parse("ex.csv", ReadText(dir / "ex.csv"));
  ASSERT_GE(ex.Find("m1_kpa"), 0);
  r = RunSoftik("train --data ex.csv --model bp-hysteresis --out h.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["form"], "play");
  // The fitted valve explains the measured pressures better than the commands do.
  EXPECT_LT(j["play_rms_kpa"].get<double>(), j["plain_rms_kpa"].get<double>());
  EXPECT_EQ(j["play_weights"].size(), 3u);
  testing::WriteText(dir / "path.csv", "x_mm,y_mm,z_mm\n0,0,212\n3,-3,212\n6,-6,211\n");
  r = RunSoftik("drive --model h.json --targets path.csv --out run.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadRun(dir / "run.csv").size(), 3u);

  // Without the sensors' columns: the offset form.
  SampleFile f = ReadSamples(dir / "ex.csv");
  for (SampleRow& row : f.rows) row.measured_kpa.reset();
  WriteSamples(dir / "ex-no-m.csv", f);
  r = RunSoftik("train --data ex-no-m.csv --model bp-hysteresis --out o.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["form"], "offset");
}

TEST(BeyondCli, TrainShowsProgressOnlyOnATerminal) {
  ScratchDir dir;
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  const char* exe = std::getenv("SOFTIK_EXE");
  ASSERT_NE(exe, nullptr);
  // A 3x3x3 grid with tips from the analytical law.
  std::string grid = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n";
  for (int a = 0; a <= 200; a += 100)
    for (int b = 0; b <= 200; b += 100)
      for (int c = 0; c <= 200; c += 100) {
        const Vec3 tip = AnalyticalTipMm({}, Vec3(a, b, c));
        grid += std::to_string(a) + "," + std::to_string(b) + "," + std::to_string(c) + "," +
                std::to_string(tip.x()) + "," + std::to_string(tip.y()) + "," + std::to_string(tip.z()) + "\n";
      }
  testing::WriteText(dir / "g.csv", grid);
  // script(1) gives the command a terminal on stderr.
  auto on_tty = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir.path().string() + "' && script -qec \"'" + exe + "' " + args +
                            " >/dev/null\" /dev/null >tty.txt 2>&1 </dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << args;
    return ReadText(dir / "tty.txt");
  };
  for (const std::string model : {"ensemble --members 2", "bp-hysteresis"}) {
    const std::string args = "beyond train --data g.csv --model " + model + " --hidden 4 --epochs 20 --out m.json";
    const std::string tty = on_tty(args);
    EXPECT_NE(tty.find("train"), std::string::npos) << model << ": " << tty;
    EXPECT_NE(tty.find("elapsed"), std::string::npos) << model << ": " << tty;
  }
  // Not a terminal: quiet.
  const auto r = RunSoftik("beyond train --data g.csv --model ensemble --members 2 --hidden 4 --epochs 20 "
                           "--out m.json",
                           dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(BeyondCli, BadInputExitsTwoWithOneLine) {
  ScratchDir dir;
  auto r = RunSoftik("beyond train --data missing.csv --model ensemble --out e.json", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("softik: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  testing::WriteText(dir / "g.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n40,0,0,0,-3,211\n");
  r = RunSoftik("beyond train --data g.csv --model nonsense --out e.json", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  r = RunSoftik("collect excitation --out x.csv --steps 0", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.csv"));
}

}  // namespace
}  // namespace softik
