// softik train / predict / evaluate with the BP network, run as a user
// would: JSON keys of CLI.md, provenance, bad options and bad model files
// refused with exit 2 and one line, predictions within the limits.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/file_util.h"
#include "test_util.h"
#include "tests/models/bp_test_data.h"

namespace softik {
namespace {

using testing::ReadText;
using testing::RunSoftik;
using testing::ScratchDir;
using testing::WriteText;

nlohmann::json ParseJson(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ADD_FAILURE() << "not JSON: " << text;
    return nlohmann::json::object();
  }
}

// One line "softik: error: ..." on stderr, nothing on stdout.
void ExpectOneLineError(const testing::RunResult& r, int status, const std::string& needle) {
  EXPECT_EQ(r.status, status) << r.err;
  EXPECT_EQ(r.err.rfind("softik: error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

class BpCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteText(dir_ / "samples.csv", testing::SyntheticSamplesCsv(40.0, 2, 0.05, 3));
  }
  ScratchDir dir_;
};

TEST_F(BpCliTest, TrainEvaluatePredict) {
  auto r = RunSoftik("train --data samples.csv --model bp --out bp.json --seed 5 --json", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto train = ParseJson(r.out);
  EXPECT_EQ(train["kind"], "bp");
  EXPECT_TRUE(train["iterations"].is_number_integer());
  EXPECT_LE(train["train_loss"].get<double>(), 0.01);
  EXPECT_TRUE(train["seconds"].is_number());
  EXPECT_EQ(train["termination"], "goal reached");
  EXPECT_EQ(train["n_train"], 108);

  const auto model = ParseJson(ReadText(dir_ / "bp.json"));
  EXPECT_EQ(model["kind"], "bp");
  EXPECT_EQ(model["provenance"]["data_sha256"], Sha256OfFile(dir_ / "samples.csv"));
  EXPECT_EQ(model["provenance"]["seed"], 5);
  EXPECT_EQ(model["provenance"]["options"]["hidden"], 13);
  EXPECT_EQ(model["provenance"]["options"]["split"], "paper");
  EXPECT_FALSE(model["provenance"]["git_revision"].get<std::string>().empty());
  EXPECT_FALSE(model["provenance"]["softik_version"].get<std::string>().empty());

  r = RunSoftik("evaluate --model bp.json --data samples.csv --json", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto eval = ParseJson(r.out);
  for (const char* key : {"n_pairs", "mape_pct", "n_zero_excluded", "max_ape_pct", "r2",
                          "rmse_kpa", "rmse_pct_span"}) {
    EXPECT_TRUE(eval.contains(key)) << key;
  }
  EXPECT_EQ(eval["n_pairs"], 3 * 108);
  EXPECT_GT(eval["r2"].get<double>(), 0.95);

  r = RunSoftik("evaluate --model bp.json --data samples.csv", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("R^2"), std::string::npos);

  // Same seed: byte-identical model file (whatever --threads).
  r = RunSoftik("train --data samples.csv --out bp2.json --seed 5 --threads 2", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir_ / "bp.json"), ReadText(dir_ / "bp2.json"));

  // A target far outside the tips the network was trained on is reported
  // unreachable, with pressures still within the limits; one among them is not.
  WriteText(dir_ / "targets.csv", "x_mm,y_mm,z_mm\n0,0,200\n10,-20,210\n500,500,-100\n");
  r = RunSoftik("predict --model bp.json --targets targets.csv --out p.csv", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = ReadPredictions(dir_ / "p.csv");
  ASSERT_EQ(rows.size(), 3u);
  const PressureLimits limits{0, 200};
  for (const auto& row : rows) EXPECT_TRUE(limits.Contains(row.prediction.pressures_kpa));
  EXPECT_NE(rows[1].prediction.status, PredictionStatus::kUnreachable);
  EXPECT_EQ(rows[2].prediction.status, PredictionStatus::kUnreachable);
}

TEST_F(BpCliTest, GradientDescentWithLimits) {
  const auto r = RunSoftik(
      "train --data samples.csv --out gd.json --solver gd --gd-mode online --lr 0.01 "
      "--epochs 30 --hidden 5 --split all --limits 0:150 --json",
      dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = ParseJson(r.out);
  EXPECT_EQ(j["solver"], "gd-online");
  EXPECT_EQ(j["iterations"], 30);
  EXPECT_LT(j["train_loss"].get<double>(), j["initial_loss"].get<double>());
  const auto model = ParseJson(ReadText(dir_ / "gd.json"));
  EXPECT_EQ(model["limits"]["max_kpa"], 150.0);
  EXPECT_EQ(model["name"], "BP 3-5-3");
}

TEST_F(BpCliTest, BadOptionsAreRefusedWithExit2) {
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --hidden 0", dir_.path()), 2,
                     "hidden");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --lr -1", dir_.path()), 2,
                     "learning rate");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --epochs 0", dir_.path()),
                     2, "iterations");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --goal -1", dir_.path()), 2,
                     "goal");
  ExpectOneLineError(
      RunSoftik("train --data samples.csv --out m.json --input-decay -1e-5", dir_.path()), 2,
      "input decay");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --solver adam", dir_.path()),
                     2, "--solver");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --model svm", dir_.path()),
                     2, "--model");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --split odd", dir_.path()),
                     2, "--split");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --limits 5:1", dir_.path()),
                     2, "--limits");
  ExpectOneLineError(RunSoftik("train --data missing.csv --out m.json", dir_.path()), 2,
                     "missing.csv");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "m.json"));
}

TEST_F(BpCliTest, BadModelFilesAreRefusedWithExit2) {
  auto r = RunSoftik("train --data samples.csv --out bp.json --hidden 3 --epochs 3", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string good = ReadText(dir_ / "bp.json");
  auto j = nlohmann::json::parse(good);

  WriteText(dir_ / "truncated.json", good.substr(0, good.size() / 2));
  auto newer = j;
  newer["format_version"] = 99;
  WriteText(dir_ / "newer.json", newer.dump());
  auto unknown = j;
  unknown["kind"] = "svm";
  WriteText(dir_ / "unknown.json", unknown.dump());
  auto broken = j;
  broken["model"]["network"]["w"] = "zero";
  WriteText(dir_ / "broken.json", broken.dump());
  auto nobody = j;
  nobody["model"].erase("network");
  WriteText(dir_ / "nobody.json", nobody.dump());

  for (const auto& [file, needle] :
       std::vector<std::pair<std::string, std::string>>{{"truncated.json", "truncated.json"},
                                                        {"newer.json", "newer"},
                                                        {"unknown.json", "unknown model kind"},
                                                        {"broken.json", "/model/network/w"},
                                                        {"nobody.json", "network"},
                                                        {"absent.json", "absent.json"}}) {
    ExpectOneLineError(RunSoftik("evaluate --model " + file + " --data samples.csv", dir_.path()),
                       2, needle);
    WriteText(dir_ / "t.csv", "x_mm,y_mm,z_mm\n0,0,200\n");
    ExpectOneLineError(
        RunSoftik("predict --model " + file + " --targets t.csv --out p.csv", dir_.path()), 2,
        needle);
    EXPECT_FALSE(std::filesystem::exists(dir_ / "p.csv"));
  }
}

// The simulated rig's grid (softik collect grid), the paper's split.
TEST(BpSimGridTest, PaperSplitReachesTheGoalAndTheAccuracyTargets) {
  ScratchDir dir;
  auto r = RunSoftik("collect grid --out grid.csv --seed 1", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;

  // The paper's settings: LM reaches N_P = 0.01 well within N_T = 500.
  r = RunSoftik("train --data grid.csv --out paper.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto paper = ParseJson(r.out);
  EXPECT_EQ(paper["termination"], "goal reached");
  EXPECT_LE(paper["train_loss"].get<double>(), 0.01);
  EXPECT_LT(paper["iterations"].get<int>(), 500);

  // A tighter goal: R^2 >= 0.98 and MAPE <= 5 % on the test levels.
  r = RunSoftik("train --data grid.csv --out bp.json --goal 0.001 --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("evaluate --model bp.json --data grid.csv --split paper --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto eval = ParseJson(r.out);
  EXPECT_EQ(eval["n_pairs"], 324);
  EXPECT_EQ(eval["n_zero_excluded"], 36);
  EXPECT_GE(eval["r2"].get<double>(), 0.98) << r.out;
  EXPECT_LE(eval["mape_pct"].get<double>(), 5.0) << r.out;

  // Gradient descent with the paper's eta = 0.01 lowers the loss.
  r = RunSoftik("train --data grid.csv --out gd.json --solver gd --lr 0.01 --epochs 100 --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto gd = ParseJson(r.out);
  EXPECT_LT(gd["train_loss"].get<double>(), gd["initial_loss"].get<double>());
}

}  // namespace
}  // namespace softik
