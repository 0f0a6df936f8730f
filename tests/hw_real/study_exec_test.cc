// `softik study paper --rig exec:COMMAND` end to end through the example
// adapter (hw/examples/rig_adapter.py): collection, calibration, sweeps,
// drives and the report, all against a simulator behind the rig protocol.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>

#include "core/csv.h"
#include "core/dataset.h"
#include "test_util.h"

namespace softik::testing {
namespace {

TEST(StudyThroughExec, PaperStudyRunsEndToEndThroughTheExampleAdapter) {
  ScratchDir dir;
  const char* python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string rig = std::string("exec:") + python + " " + SOFTIK_SOURCE_DIR +
                          "/hw/examples/rig_adapter.py --noise-mm 0.2";
  const RunResult r = RunSoftik(
      "study paper --out study --rig '" + rig +
          "' --quick --repeats 2 --from 12 --to 13 --lrs 0.01,0.1 --epochs 80 --waypoints 11 "
          "--grid-repeats 1 --seed 5 --no-pointer",
      dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  // The data came from the adapter, through the protocol.
  const SampleFile samples = ReadSamples(dir / "study/data/samples.csv");
  EXPECT_EQ(samples.rows.size(), 216u);
  ASSERT_FALSE(samples.comments.empty());
  EXPECT_NE(samples.comments[0].find("rig-adapter 1.0 protocol 1"), std::string::npos)
      << samples.comments[0];
  EXPECT_EQ(ReadSamples(dir / "study/data/elongation.csv").rows.size(), 11u);
  // Table 1 has every model, with finite errors; the network tracks the
  // adapter's actuator within a few mm.
  const CsvTable t = CsvTable::Read(dir / "study/table1.csv");
  const int model = t.Require("model"), mean = t.Require("mean_mm");
  bool saw_bp = false;
  EXPECT_GE(t.rows().size(), 4u);
  for (const auto& row : t.rows()) {
    const double m = t.Number(row, mean);
    EXPECT_TRUE(std::isfinite(m) && m >= 0) << row.fields[static_cast<std::size_t>(model)];
    if (row.fields[static_cast<std::size_t>(model)] == "bp") {
      saw_bp = true;
      EXPECT_LT(m, 10.0);
    }
  }
  EXPECT_TRUE(saw_bp);
  const std::string report = ReadText(dir / "study/report.md");
  EXPECT_NE(report.find("rig-adapter"), std::string::npos);
}

}  // namespace
}  // namespace softik::testing
