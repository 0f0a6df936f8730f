// softik collect as a user runs it: files that DATA.md's readers accept,
// reproducibility, and clean failures that leave nothing behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/dataset.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::RunSoftik;
using testing::ScratchDir;

TEST(CollectCliTest, ElongationWritesAReadableElongationRun) {
  ScratchDir dir;
  const auto r = RunSoftik("collect elongation --out elong.csv --seed 3", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const SampleFile f = ReadElongation(dir / "elong.csv");
  EXPECT_EQ(f.rows.size(), 55u);
  EXPECT_NE(testing::ReadText(dir / "elong.csv").find("# source: sim seed=3"), std::string::npos);
}

TEST(CollectCliTest, GridWritesReadableSamplesReproducibly) {
  ScratchDir dir;
  const std::string args = " --levels 0:200:40 --repeats 2 --seed 9";
  ASSERT_EQ(RunSoftik("collect grid --out a.csv" + args, dir.path()).status, 0);
  ASSERT_EQ(RunSoftik("collect grid --out b.csv" + args, dir.path()).status, 0);
  const SampleFile f = ReadSamples(dir / "a.csv");
  EXPECT_EQ(f.rows.size(), 432u);
  EXPECT_EQ(AverageRepetitions(f).size(), 216u);
  EXPECT_EQ(testing::ReadText(dir / "a.csv"), testing::ReadText(dir / "b.csv"));
  ASSERT_EQ(RunSoftik("collect grid --out c.csv --ideal --levels 0,200 --repeats 1", dir.path())
                .status,
            0);
  EXPECT_EQ(ReadSamples(dir / "c.csv").rows.size(), 8u);
}

TEST(CollectCliTest, GridLevelsFollowTheLimitsUnlessGiven) {
  ScratchDir dir;
  ASSERT_EQ(RunSoftik("collect grid --out d.csv --ideal --repeats 1 --limits 0:150", dir.path()).status, 0);
  std::set<double> levels;
  for (const auto& row : ReadSamples(dir / "d.csv").rows) levels.insert(row.pressures_kpa[0]);
  EXPECT_EQ(levels, (std::set<double>{0, 30, 60, 90, 120, 150}));
  // On the default limits, the paper's grid (CLI.md's 0:200:40).
  ASSERT_EQ(RunSoftik("collect grid --out e.csv --ideal --repeats 1", dir.path()).status, 0);
  levels.clear();
  for (const auto& row : ReadSamples(dir / "e.csv").rows) levels.insert(row.pressures_kpa[0]);
  EXPECT_EQ(levels, (std::set<double>{0, 40, 80, 120, 160, 200}));
  // Given levels are taken as given, and refused beyond the limits.
  const auto r = RunSoftik("collect grid --out f.csv --repeats 1 --limits 0:150 --levels 0:200:40", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "f.csv"));
}

// Vacuum and asymmetric limits: the grid's levels and the elongation run's
// are written cleanly, in the rows and in the protocol comment.
TEST(CollectCliTest, VacuumLimitsWriteCleanLevels) {
  ScratchDir dir;
  ASSERT_EQ(RunSoftik("collect grid --out g.csv --ideal --repeats 1 --limits -20:34", dir.path()).status, 0);
  const std::string text = testing::ReadText(dir / "g.csv");
  EXPECT_NE(text.find("grid levels=-20,-9.2,1.6,12.4,23.2,34 "), std::string::npos) << text.substr(0, 400);
  EXPECT_EQ(text.find("1.6000000000000014"), std::string::npos);
  std::set<double> levels;
  for (const auto& row : ReadSamples(dir / "g.csv").rows) levels.insert(row.pressures_kpa[2]);
  EXPECT_EQ(levels, (std::set<double>{-20, -9.2, 1.6, 12.4, 23.2, 34}));
  ASSERT_EQ(RunSoftik("collect elongation --out e.csv --ideal --repeats 1 --limits -20:34", dir.path()).status, 0);
  levels.clear();
  for (const auto& row : ReadElongation(dir / "e.csv").rows) levels.insert(row.pressures_kpa[0]);
  EXPECT_EQ(levels, (std::set<double>{-20, 0, 20, 34}));
}

TEST(CollectCliTest, BadRigConfigExitsTwoNamingTheSpotAndWritesNothing) {
  ScratchDir dir;
  testing::WriteText(dir / "rig.json", "{\n  \"material\": {\"yeoh_c1_mpa\": 0.04,}\n}\n");
  const auto r = RunSoftik("collect grid --out out.csv --rig-config rig.json", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.substr(0, 30), "softik: error: rig.json:2:36: ") << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1);  // one line
  EXPECT_EQ(dir.FileCount(), 1u);                 // rig.json alone
  testing::WriteText(dir / "rig.json", "{\"camera\": {\"noise_mm\": -1}}");
  const auto r2 = RunSoftik("collect elongation --out out.csv --rig-config rig.json", dir.path());
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.err.find("rig.json:1:2: camera.noise_mm"), std::string::npos) << r2.err;
  EXPECT_EQ(dir.FileCount(), 1u);
}

TEST(CollectCliTest, GoodRigConfigIsUsedAndNamedInTheProvenance) {
  ScratchDir dir;
  testing::WriteText(dir / "rig.json", "{\"geometry\": {\"body_length_mm\": 150}}");
  const auto r = RunSoftik(
      "collect elongation --out e.csv --ideal --repeats 1 --rig-config rig.json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const SampleFile f = ReadElongation(dir / "e.csv");
  EXPECT_LT(f.rows.front().tip_mm.z(), 175.0);  // 150 + 20 mm, not 210
  EXPECT_NE(f.comments.front().find("config=rig.json"), std::string::npos);
}

TEST(CollectCliTest, BadUsageExitsTwo) {
  ScratchDir dir;
  for (const char* args : {"collect grid", "collect grid --out x.csv --rig nonsense",
                           "collect grid --out x.csv --limits 0:150 --levels 0:200:40",
                           "collect grid --out x.csv --levels 0:200",
                           "collect grid --out x.csv --repeats 0",
                           "collect elongation --out x.csv --limits 5:1", "collect"}) {
    const auto r = RunSoftik(args, dir.path());
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err.substr(0, 15), "softik: error: ") << args;
  }
  EXPECT_EQ(dir.FileCount(), 0u);
}

}  // namespace
}  // namespace softik
