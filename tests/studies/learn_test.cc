// softik learn (studies/learn.h) through the executable: rounds of drive,
// add, retrain on the simulated rig, its files, and its refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "models/model_file.h"
#include "studies/learn.h"
#include "test_util.h"

namespace softik {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunSoftik;
using testing::ScratchDir;

// A BP model trained on a coarse grid of the simulated rig, and the figure-8.
void Prepare(const ScratchDir& dir) {
  auto r = RunSoftik("collect grid --levels 0:200:50 --repeats 2 --seed 3 --out grid.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("train --data grid.csv --model bp --hidden 8 --seed 3 --out bp.json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("trajectory figure8 --waypoints 21 --out f8.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
}

TEST(Learn, RoundsOfDrivingAndRetrainingBringTheTipCloser) {
  ScratchDir dir;
  Prepare(dir);
  auto r = RunSoftik("learn --model bp.json --data grid.csv --targets f8.csv --rounds 3 --seed 5 --out L --json",
                     dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rounds"].size(), 3u);
  // A progress line per round on stderr.
  EXPECT_NE(r.err.find("learn: round 1/3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("learn: round 3/3"), std::string::npos) << r.err;
  // Each round adds one row per waypoint to the data.
  const std::size_t grid_rows = ReadSamples((dir / "grid.csv")).rows.size();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(j["rounds"][k]["rows"].get<std::size_t>(), grid_rows + 21u * (k + 1));
    const std::string round = "L/round-" + std::to_string(k + 1);
    const SampleFile s = ReadSamples(dir / (round + "/samples.csv"));
    EXPECT_EQ(s.rows.size(), grid_rows + 21u * (k + 1));
    // The grid's sensors' columns are kept for the driven rows.
    EXPECT_TRUE(s.rows.back().measured_kpa.has_value());
    EXPECT_EQ(ReadRun(dir / (round + "/run.csv")).size(), 21u);
    EXPECT_EQ(LoadModel(dir / (round + "/model.json")).model->kind(), "bp");
  }
  EXPECT_EQ(ReadText(dir / "L/model.json"), ReadText(dir / "L/round-3/model.json"));
  EXPECT_TRUE(fs::exists(dir / "L/report.md"));
  EXPECT_NE(ReadText(dir / "L/error-by-round.svg").find("<svg"), std::string::npos);
  // The model files name the data as the directory holds it.
  EXPECT_EQ(LoadModel(dir / "L/round-2/model.json").provenance.data_path, "round-2/samples.csv");
  for (const auto& e : fs::directory_iterator(dir / "L")) {
    EXPECT_EQ(e.path().filename().string().rfind(".partial", 0), std::string::npos) << e.path();
  }
  // On the simulated rig the judgement is the noise-free tip's: the last
  // model, driven again after the rounds, comes clearly closer than the
  // starting one driven the same way. One rig's ratio varies with the rig
  // (0.66 to 0.82 over rig seeds 1-5 in bench/learn-rounds, whose mean is the
  // 0.75x target); at least a tenth closer holds for each.
  EXPECT_EQ(j["judged_on"], "true_mean_mm");
  const double start = j["check"]["start"]["true_mean_mm"].get<double>();
  const double last = j["check"]["final"]["true_mean_mm"].get<double>();
  EXPECT_LT(last, 0.9 * start) << "start " << start << " mm, after 3 rounds " << last << " mm";
  EXPECT_DOUBLE_EQ(j["ratio"].get<double>(), last / start);

  // Same inputs and seed: the same files, whatever the thread count.
  r = RunSoftik("learn --model bp.json --data grid.csv --targets f8.csv --rounds 3 --seed 5 --out L2 --threads 1",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"learn.json", "model.json", "report.md", "error-by-round.svg", "round-2/samples.csv",
                        "check/final.csv"}) {
    EXPECT_EQ(ReadText(dir / (std::string("L/") + f)), ReadText(dir / (std::string("L2/") + f))) << f;
  }
}

TEST(Learn, RefusesWhatCannotLearnAndLeavesNothingHalfWritten) {
  ScratchDir dir;
  Prepare(dir);
  // A kind that does not learn from samples.
  auto r = RunSoftik("collect elongation --seed 3 --out el.csv", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("calibrate --data el.csv --out an.json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("learn --model an.json --data grid.csv --targets f8.csv --rounds 1 --out A", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("does not learn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "A"));
  // An inversion of a forward model that cannot take driven samples.
  r = RunSoftik("train --data grid.csv --model inversion --forward spline --out sp.json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("learn --model sp.json --data grid.csv --targets f8.csv --rounds 1 --out S", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("does not learn"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "S"));
  // Out-of-range rounds: a usage error.
  r = RunSoftik("learn --model bp.json --data grid.csv --targets f8.csv --rounds 0 --out B", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(fs::exists(dir / "B"));
  // A malformed targets file: exit 2 naming it, no directory made.
  testing::WriteText(dir / "bad.csv", "x_mm,y_mm,z_mm\n0,0,abc\n");
  r = RunSoftik("learn --model bp.json --data grid.csv --targets bad.csv --rounds 1 --out C", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "C"));
  // The starting model where the learned one would go: refused, kept.
  fs::create_directories(dir / "D");
  fs::copy_file(dir / "bp.json", dir / "D/model.json");
  const std::string before = ReadText(dir / "D/model.json");
  r = RunSoftik("learn --model D/model.json --data grid.csv --targets f8.csv --rounds 1 --out D", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(ReadText(dir / "D/model.json"), before);
  // The data inside a round's directory, which the learning replaces.
  fs::create_directories(dir / "E/round-1");
  fs::copy_file(dir / "grid.csv", dir / "E/round-1/grid.csv");
  r = RunSoftik("learn --model bp.json --data E/round-1/grid.csv --targets f8.csv --rounds 1 --out E", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--data"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "E/round-1/grid.csv"));
}

}  // namespace
}  // namespace softik
