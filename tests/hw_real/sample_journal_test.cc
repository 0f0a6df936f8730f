// Resumable collection (`collect --resume`, hw/sample_journal.h): a run
// stopped part way and run again gives every row exactly once, in order.
#include "hw/sample_journal.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <unistd.h>

#include "core/error.h"
#include "hw/collect.h"
#include "test_util.h"

namespace softik::testing {
namespace {

// A rig whose tip is a known function of the pressures and which fails at
// the n-th measurement (a pulled cable).
class FlakyRig : public Rig {
 public:
  explicit FlakyRig(int fail_at = -1) : fail_at_(fail_at) {}
  const PressureLimits& limits() const override { return limits_; }
  double length_at_rest_mm() const override { return 210; }
  std::string Describe() const override { return "flaky"; }
  Vec3 ReadPressures() override { return p_; }
  Vec3 MeasureTip() override {
    if (++measured_ == fail_at_) throw RuntimeError("flaky: connection lost");
    return Vec3(p_[0] / 10, p_[1] / 10, 210 + p_[2] / 10);
  }
  void Vent() override { p_.setZero(); }
  double ElapsedSeconds() const override { return measured_; }

 protected:
  void DoSetPressures(const Vec3& p) override { p_ = p; }

 private:
  PressureLimits limits_;
  Vec3 p_ = Vec3::Zero();
  int fail_at_;
  int measured_ = 0;
};

GridProtocol SmallGrid() {
  GridProtocol g;
  g.levels_kpa = {0, 100, 200};
  g.repeats = 2;
  return g;
}

TEST(SampleJournal, AnInterruptedGridResumesWithoutLosingOrRepeatingARow) {
  ScratchDir dir;
  const std::string out = dir / "samples.csv";
  {
    FlakyRig rig(/*fail_at=*/11);
    SampleJournal journal(out);
    EXPECT_THROW(CollectGrid(rig, SmallGrid(), &journal), Error);
  }
  EXPECT_FALSE(std::filesystem::exists(out));  // the output appears whole or not at all
  ASSERT_TRUE(std::filesystem::exists(out + ".partial"));
  // The process died while writing a row: a torn line at the end.
  {
    std::ofstream f(out + ".partial", std::ios::app);
    f << "100,0,20";
  }
  {
    FlakyRig rig;
    SampleJournal journal(out);
    const SampleFile fresh = CollectGrid(rig, SmallGrid(), &journal);
    EXPECT_EQ(journal.rows_kept(), 10u);
    EXPECT_EQ(fresh.rows.size(), 2u * 27u - 10u);
    journal.Finish();
  }
  EXPECT_FALSE(std::filesystem::exists(out + ".partial"));
  const SampleFile resumed = ReadSamples(out);
  FlakyRig reference_rig;
  const SampleFile reference = CollectGrid(reference_rig, SmallGrid());
  ASSERT_EQ(resumed.rows.size(), reference.rows.size());
  for (std::size_t i = 0; i < reference.rows.size(); ++i) {
    EXPECT_EQ(resumed.rows[i].pressures_kpa, reference.rows[i].pressures_kpa) << i;
    EXPECT_EQ(resumed.rows[i].tip_mm, reference.rows[i].tip_mm) << i;
    EXPECT_EQ(*resumed.rows[i].rep, *reference.rows[i].rep) << i;
  }
  // Time goes on across the interruption.
  for (std::size_t i = 1; i < resumed.rows.size(); ++i) {
    EXPECT_GT(*resumed.rows[i].t_s, *resumed.rows[i - 1].t_s) << i;
  }
}

TEST(SampleJournal, RefusesToResumeADifferentProtocol) {
  ScratchDir dir;
  const std::string out = dir / "samples.csv";
  {
    FlakyRig rig(5);
    SampleJournal journal(out);
    EXPECT_THROW(CollectGrid(rig, SmallGrid(), &journal), Error);
  }
  FlakyRig rig;
  SampleJournal journal(out);
  GridProtocol other = SmallGrid();
  other.levels_kpa = {0, 50, 100};
  try {
    CollectGrid(rig, other, &journal);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("different protocol"), std::string::npos) << e.what();
  }
}

std::string AdapterCommand() {
  const char* python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  return std::string(python) + " " + SOFTIK_SOURCE_DIR + "/hw/examples/rig_adapter.py";
}

TEST(SampleJournal, CollectResumeThroughTheCommandLine) {
  ScratchDir dir;
  // The simulator's link dies after 40 lines: the collection stops part way.
  WriteText(dir / "limit.sh",
            "n=0\nwhile [ \"$n\" -lt 40 ] && IFS= read -r line; do\n"
            "  printf '%s\\n' \"$line\"; n=$((n+1))\ndone\n");
  const std::string grid = "collect grid --levels 0:200:100 --repeats 2 --out s.csv --resume ";
  RunResult r = RunSoftik(grid + "--rig 'exec:sh limit.sh | " + AdapterCommand() + "'", dir.path());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.csv"));
  const std::size_t partial_rows = ReadSamples(dir / "s.csv.partial").rows.size();
  EXPECT_GT(partial_rows, 0u);
  EXPECT_LT(partial_rows, 54u);
  r = RunSoftik(grid + "--rig 'exec:" + AdapterCommand() + "'", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.csv.partial"));
  const SampleFile s = ReadSamples(dir / "s.csv");
  ASSERT_EQ(s.rows.size(), 54u);
  std::set<std::pair<long, std::vector<double>>> seen;
  for (const SampleRow& row : s.rows) {
    const auto key = std::make_pair(*row.rep, std::vector<double>{row.pressures_kpa[0],
                                                                  row.pressures_kpa[1],
                                                                  row.pressures_kpa[2]});
    EXPECT_TRUE(seen.insert(key).second) << "duplicated row";
  }
  EXPECT_EQ(seen.size(), 54u);
}

TEST(SampleJournal, ResumeOnTheSimulatedRigIsByteIdenticalToAPlainRun) {
  ScratchDir dir;
  const std::string grid = "collect grid --levels 0:200:100 --repeats 1 --seed 3 ";
  ASSERT_EQ(RunSoftik(grid + "--out plain.csv", dir.path()).status, 0);
  ASSERT_EQ(RunSoftik(grid + "--out resumable.csv --resume", dir.path()).status, 0);
  EXPECT_EQ(ReadText(dir / "plain.csv"), ReadText(dir / "resumable.csv"));
}

}  // namespace
}  // namespace softik::testing
