// softik train / predict / evaluate with the BP network, run as a user
// would: JSON keys of CLI.md, provenance, bad options and bad model files
// refused with exit 2 and one line, predictions within the limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/file_util.h"
#include "models/model_file.h"
#include "solvers/train_bp.h"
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
  auto r =
      RunSoftik("train --data samples.csv --model bp --out bp.json --recipe paper --seed 5 --json",
                dir_.path());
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
  for (const char* key : {"n_pairs", "mape_pct", "n_zero_excluded", "max_ape_pct", "r2", "rmse_kpa",
                          "rmse_pct_span"}) {
    EXPECT_TRUE(eval.contains(key)) << key;
  }
  EXPECT_EQ(eval["n_pairs"], 3 * 108);
  EXPECT_GT(eval["r2"].get<double>(), 0.95);

  r = RunSoftik("evaluate --model bp.json --data samples.csv", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("R^2"), std::string::npos);

  // Same seed: byte-identical model file (whatever --threads).
  r = RunSoftik("train --data samples.csv --out bp2.json --recipe paper --seed 5 --threads 2",
                dir_.path());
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
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --epochs 0", dir_.path()), 2,
                     "iterations");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --goal -1", dir_.path()), 2,
                     "goal");
  ExpectOneLineError(
      RunSoftik("train --data samples.csv --out m.json --input-decay -1e-5", dir_.path()), 2,
      "input decay");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --solver adam", dir_.path()),
                     2, "--solver");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --model svm", dir_.path()), 2,
                     "--model");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --split odd", dir_.path()), 2,
                     "--split");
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
  r = RunSoftik("train --data grid.csv --out paper.json --recipe paper --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto paper = ParseJson(r.out);
  EXPECT_EQ(paper["termination"], "goal reached");
  EXPECT_LE(paper["train_loss"].get<double>(), 0.01);
  EXPECT_LT(paper["iterations"].get<int>(), 500);

  // A tighter goal: R^2 >= 0.98 and MAPE <= 5 % on the test levels.
  r = RunSoftik("train --data grid.csv --out bp.json --recipe paper --goal 0.001 --json",
                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("evaluate --model bp.json --data grid.csv --split paper --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto eval = ParseJson(r.out);
  EXPECT_EQ(eval["n_pairs"], 324);
  EXPECT_EQ(eval["n_zero_excluded"], 36);
  EXPECT_GE(eval["r2"].get<double>(), 0.98) << r.out;
  EXPECT_LE(eval["mape_pct"].get<double>(), 5.0) << r.out;

  // Gradient descent with the paper's eta = 0.01 lowers the loss.
  r = RunSoftik(
      "train --data grid.csv --out gd.json --recipe paper --solver gd --lr 0.01 --epochs 100 "
      "--json",
      dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto gd = ParseJson(r.out);
  EXPECT_LT(gd["train_loss"].get<double>(), gd["initial_loss"].get<double>());
}

// The samples file `csv` with the tip of every row whose p1 is one of
// `levels_kpa` moved by `shift_mm`.
std::string ShiftRows(const std::string& csv, const std::vector<double>& levels_kpa,
                      double shift_mm) {
  std::istringstream in(csv);
  std::ostringstream out;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || !header) {
      header = header || (!line.empty() && line[0] != '#');
      out << line << "\n";
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    const double p1 = std::stod(f[0]);
    if (std::find(levels_kpa.begin(), levels_kpa.end(), p1) != levels_kpa.end()) {
      for (int k = 3; k < 6; ++k) f[k] = std::to_string(std::stod(f[k]) + shift_mm);
    }
    for (std::size_t k = 0; k < f.size(); ++k) out << (k ? "," : "") << f[k];
    out << "\n";
  }
  return out.str();
}

class RecipeCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteText(dir_ / "samples.csv", testing::SyntheticSamplesCsv(40.0, 2, 0.05, 3));
  }
  ScratchDir dir_;
};

// The default is the softik recipe; its choices are in the output and in the
// model file's provenance, and its validation rows come from the training rows.
TEST_F(RecipeCliTest, DefaultIsTheSoftikRecipe) {
  auto r = RunSoftik("train --data samples.csv --out bp.json --seed 5 --json", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = ParseJson(r.out);
  EXPECT_EQ(j["recipe"], "softik");
  EXPECT_EQ(j["goal"], 0.0);
  EXPECT_EQ(j["restarts"], 9);  // 3 decays x 3 restarts
  EXPECT_EQ(j["n_train"], 108);
  EXPECT_EQ(j["n_validation"], 22);  // 0.2 of the 108 training rows
  EXPECT_GT(j["test_r2"].get<double>(), 0.95);
  const auto model = ParseJson(ReadText(dir_ / "bp.json"));
  const auto& o = model["provenance"]["options"];
  EXPECT_EQ(o["recipe"], "softik");
  const auto& c = o["recipe_choice"];
  EXPECT_EQ(c["fit_rows"].get<int>() + c["validation_rows"].get<int>(), 108);
  EXPECT_EQ(c["input_decays"], nlohmann::json::parse("[3e-5, 1e-4, 3e-4]"));
  EXPECT_EQ(c["candidates"].size(), 9u);
  EXPECT_EQ(o["input_decay"], c["chosen"]["input_decay"]);
  bool in_grid = false;
  for (double d : {3e-5, 1e-4, 3e-4}) in_grid = in_grid || o["input_decay"].get<double>() == d;
  EXPECT_TRUE(in_grid) << o.dump();
}

// The recipe never looks at the test rows: moving every test tip by 30 mm
// leaves the trained network (and the recipe's choice) unchanged; moving a
// training tip changes it.
TEST_F(RecipeCliTest, TestRowsNeverChangeTheModel) {
  const std::string csv = ReadText(dir_ / "samples.csv");
  WriteText(dir_ / "shifted.csv", ShiftRows(csv, {40.0, 120.0, 200.0}, 30.0));
  ASSERT_NE(ReadText(dir_ / "shifted.csv"), csv);
  for (const char* kind : {"bp", "ensemble", "bp-hysteresis"}) {
    const std::string k = kind;
    auto r = RunSoftik("train --data samples.csv --model " + k + " --out a.json --epochs 60",
                       dir_.path());
    ASSERT_EQ(r.status, 0) << r.err;
    r = RunSoftik("train --data shifted.csv --model " + k + " --out b.json --epochs 60",
                  dir_.path());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto a = ParseJson(ReadText(dir_ / "a.json"));
    const auto b = ParseJson(ReadText(dir_ / "b.json"));
    EXPECT_EQ(a["model"].dump(), b["model"].dump()) << k;
    EXPECT_EQ(a["provenance"]["options"].dump(), b["provenance"]["options"].dump()) << k;
    EXPECT_NE(a["provenance"]["data_sha256"], b["provenance"]["data_sha256"]);
  }
  // A moved training row (p1 = 80 kPa) does change it: the check can fail.
  WriteText(dir_ / "moved.csv", ShiftRows(csv, {80.0}, 1.0));
  auto r = RunSoftik("train --data samples.csv --out a.json --epochs 60", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("train --data moved.csv --out c.json --epochs 60", dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(ParseJson(ReadText(dir_ / "a.json"))["model"].dump(),
            ParseJson(ReadText(dir_ / "c.json"))["model"].dump());
}

// Options given explicitly override the recipe's.
TEST_F(RecipeCliTest, ExplicitOptionsOverrideTheRecipe) {
  auto r = RunSoftik(
      "train --data samples.csv --out bp.json --input-decay 1e-4 --restarts 2 --epochs 40 "
      "--patience 7 --validation 0.25 --goal 0.02 --json",
      dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = ParseJson(r.out);
  EXPECT_EQ(j["recipe"], "softik");
  EXPECT_EQ(j["goal"], 0.02);
  EXPECT_EQ(j["restarts"], 2);  // one decay x 2 restarts
  EXPECT_EQ(j["input_decay"], 1e-4);
  EXPECT_EQ(j["n_validation"], 27);  // 0.25 of 108
  const auto o = ParseJson(ReadText(dir_ / "bp.json"))["provenance"]["options"];
  EXPECT_EQ(o["input_decay"], 1e-4);
  EXPECT_EQ(o["restarts"], 2);
  EXPECT_EQ(o["max_iterations"], 40);
  EXPECT_EQ(o["goal_mse"], 0.02);
  EXPECT_EQ(o["recipe_choice"]["patience"], 7);
  EXPECT_EQ(o["recipe_choice"]["validation_fraction"], 0.25);
  EXPECT_EQ(o["recipe_choice"]["input_decays"], nlohmann::json::parse("[1e-4]"));
  for (const auto& c : o["recipe_choice"]["candidates"]) EXPECT_LE(c["iterations"].get<int>(), 40);

  // The paper recipe with an explicit decay and goal takes them too.
  r = RunSoftik(
      "train --data samples.csv --out p.json --recipe paper --input-decay 1e-5 --goal 0.005 --json",
      dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto p = ParseJson(ReadText(dir_ / "p.json"))["provenance"]["options"];
  EXPECT_EQ(p["input_decay"], 1e-5);
  EXPECT_EQ(p["goal_mse"], 0.005);
  EXPECT_EQ(p["max_iterations"], 500);
  EXPECT_FALSE(p.contains("recipe_choice"));

  // Bad recipe values: exit 2, one line, nothing written.
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --recipe best", dir_.path()),
                     2, "--recipe");
  ExpectOneLineError(
      RunSoftik("train --data samples.csv --out m.json --recipe paper --patience 5", dir_.path()),
      2, "--patience");
  ExpectOneLineError(
      RunSoftik("train --data samples.csv --out m.json --validation 0.9", dir_.path()), 2,
      "--validation");
  ExpectOneLineError(RunSoftik("train --data samples.csv --out m.json --patience 0", dir_.path()),
                     2, "--patience");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "m.json"));
}

// --recipe paper is the training softik train did before recipes, byte for
// byte: the library's TrainBpInverse with TrainerOptions' defaults, saved with
// those options (and the split and limits) as provenance, gives the same file.
TEST_F(RecipeCliTest, PaperRecipeIsThePaperTrainingByteForByte) {
  auto r = RunSoftik("train --data samples.csv --out paper.json --recipe paper --seed 5 --json",
                     dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = ParseJson(r.out);
  EXPECT_EQ(j["recipe"], "paper");
  EXPECT_EQ(j["termination"], "goal reached");
  EXPECT_EQ(j["goal"], 0.01);
  EXPECT_EQ(j["restarts"], 1);

  const Pairs pairs = AverageRepetitions(ReadSamples(dir_ / "samples.csv"));
  const Split split = MakeSplit(pairs, SplitKind::kPaper);
  TrainerOptions o;  // the paper's training: goal 0.01, 500 epochs, no decay, 1 start
  o.seed = 5;
  const PressureLimits limits{0, 200};
  const auto model = TrainBpInverse(Subset(pairs, split.train), o, limits, nullptr);
  const LoadedModel written = LoadModel(dir_ / "paper.json");
  Provenance prov = written.provenance;  // path, hash, version, revision as written
  nlohmann::ordered_json opts = nlohmann::ordered_json::parse(o.ToJsonString());
  opts["split"] = "paper";
  opts["limits"] = limits.ToString();
  prov.options_json = opts.dump();
  prov.seed = 5;
  SaveModel(dir_ / "library.json", *model, prov);
  EXPECT_EQ(ReadText(dir_ / "paper.json"), ReadText(dir_ / "library.json"));

  // The paper's values given explicitly change nothing.
  r = RunSoftik(
      "train --data samples.csv --out explicit.json --recipe paper --seed 5 --goal 0.01 "
      "--epochs 500 --restarts 1 --input-decay 0",
      dir_.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(ReadText(dir_ / "paper.json"), ReadText(dir_ / "explicit.json"));
}

// --threads 1 and 2 write byte-identical model files with the softik recipe
// (its candidates run in parallel) for every kind that trains a network.
TEST_F(RecipeCliTest, ThreadCountNeverChangesTheModelFile) {
  for (const char* kind : {"bp", "ensemble", "bp-hysteresis", "inversion"}) {
    const std::string k = kind;
    for (const char* n : {"1", "2"}) {
      auto r = RunSoftik("train --data samples.csv --model " + k + " --out " + k + n +
                             ".json --epochs 60 --seed 3 --threads " + n,
                         dir_.path());
      ASSERT_EQ(r.status, 0) << r.err;
    }
    EXPECT_EQ(ReadText(dir_ / (k + "1.json")), ReadText(dir_ / (k + "2.json"))) << k;
    EXPECT_EQ(ParseJson(ReadText(dir_ / (k + "1.json")))["provenance"]["options"]["recipe"],
              "softik")
        << k;
  }
}

// The simulated rig's grid: the softik recipe fits the test rows far better
// than the paper's training (R^2 0.9966 against 0.9703 on seed 1).
TEST(RecipeSimGridTest, SoftikRecipeBeatsThePaperTraining) {
  ScratchDir dir;
  auto r = RunSoftik("collect grid --out grid.csv --seed 1", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  r = RunSoftik("train --data grid.csv --out softik.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto softik = ParseJson(r.out);
  r = RunSoftik("train --data grid.csv --out paper.json --recipe paper --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto paper = ParseJson(r.out);
  EXPECT_GE(softik["test_r2"].get<double>(), 0.995) << softik.dump();
  EXPECT_LT(paper["test_r2"].get<double>(), 0.98) << paper.dump();
  EXPECT_LT(softik["test_loss"].get<double>(), 0.5 * paper["test_loss"].get<double>());
  // train's test_r2 is evaluate's R^2.
  r = RunSoftik("evaluate --model softik.json --data grid.csv --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_DOUBLE_EQ(ParseJson(r.out)["r2"].get<double>(), softik["test_r2"].get<double>());
}

}  // namespace
}  // namespace softik
