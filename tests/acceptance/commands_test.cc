// CLI.md's subcommands, options, defaults and --json keys, run on the built
// executable with small data; outputs checked against DATA.md and against
// numbers the test computes itself.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <regex>

#include "acceptance_util.h"

namespace softik::acceptance {
namespace {

TEST(AcceptanceCommands, HelpListsTheContractsSubcommandsAndDefaults) {
  ScratchDir dir;
  auto r = RunSoftik("--help", dir.path());
  EXPECT_RUN_OK(r);
  for (const char* c : {"collect", "calibrate", "train", "predict", "evaluate", "trajectory", "drive",
                        "sweep", "study", "learn"}) {
    EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string("\\n\\s+") + c + "\\s"))) << c;
  }
  // Defaults CLI.md lists that the cheap runs below do not exercise.
  const std::map<std::string, std::vector<std::string>> defaults = {
      {"collect grid", {"--levels", "0:200:40", "--repeats", "5"}},
      {"sweep hidden", {"--from", "3", "--to", "13", "--repeats", "20"}},
  };
  for (const auto& [cmd, pairs] : defaults) {
    r = RunSoftik(cmd + " --help", dir.path());
    EXPECT_RUN_OK(r);
    for (std::size_t i = 0; i < pairs.size(); i += 2) {
      const std::regex re(pairs[i] + "[^\\n]*=" + pairs[i + 1] + "(\\s|$)");
      EXPECT_TRUE(std::regex_search(r.out, re)) << cmd << " " << pairs[i] << " default " << pairs[i + 1]
                                                << "\n" << r.out;
    }
  }
}

TEST(AcceptanceCommands, CollectFollowsTheProtocolsWithinTheLimits) {
  ScratchDir dir;
  auto r = RunSoftik("collect elongation --out e.csv --repeats 1 --seed 4", dir.path());
  EXPECT_RUN_OK(r);
  const Csv e = ReadCsv(dir / "e.csv");
  ASSERT_EQ(e.rows.size(), 11u);  // 0 to 200 kPa in 20 kPa steps
  for (std::size_t i = 0; i < e.rows.size(); ++i) {
    EXPECT_EQ(e.Num(i, "p1_kpa"), 20.0 * i);
    EXPECT_EQ(e.Num(i, "p2_kpa"), e.Num(i, "p1_kpa"));
    EXPECT_EQ(e.Num(i, "p3_kpa"), e.Num(i, "p1_kpa"));
    EXPECT_GT(e.Num(i, "z_mm"), 100.0);  // +z from base to tip
  }
  for (const char* c : {"x_mm", "y_mm", "z_mm"}) EXPECT_GE(e.Col(c), 0) << c;
  EXPECT_FALSE(e.comments.empty());  // provenance

  // Pressurising chamber 1 alone bends the tip towards -y (DATA.md frame).
  r = RunSoftik("collect grid --out g.csv --levels 0,150 --repeats 1 --limits 0:150 --seed 4", dir.path());
  EXPECT_RUN_OK(r);
  const Csv g = ReadCsv(dir / "g.csv");
  ASSERT_EQ(g.rows.size(), 8u);
  std::set<std::string> combos;
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    combos.insert(g.Text(i, "p1_kpa") + "/" + g.Text(i, "p2_kpa") + "/" + g.Text(i, "p3_kpa"));
    if (g.Num(i, "p1_kpa") == 150 && g.Num(i, "p2_kpa") == 0 && g.Num(i, "p3_kpa") == 0) {
      EXPECT_LT(g.Num(i, "y_mm"), -5.0);
      EXPECT_LT(std::fabs(g.Num(i, "x_mm")), std::fabs(g.Num(i, "y_mm")));
    }
  }
  EXPECT_EQ(combos.size(), 8u);

  // Levels outside --limits are never commanded: refused before the rig moves.
  r = RunSoftik("collect grid --out h.csv --levels 0:200:100 --repeats 1 --limits 20:180", dir.path());
  ExpectError(r, 2, "limits");
  EXPECT_FALSE(std::filesystem::exists(dir / "h.csv"));
  // An elongation run within 20:180 starts and ends at the limits.
  r = RunSoftik("collect elongation --out e2.csv --repeats 1 --limits 20:180", dir.path());
  EXPECT_RUN_OK(r);
  const Csv e2 = ReadCsv(dir / "e2.csv");
  ASSERT_FALSE(e2.rows.empty());
  double lo = 1e9, hi = -1e9;
  for (std::size_t i = 0; i < e2.rows.size(); ++i) {
    for (const char* c : {"p1_kpa", "p2_kpa", "p3_kpa"}) {
      lo = std::min(lo, e2.Num(i, c));
      hi = std::max(hi, e2.Num(i, c));
    }
  }
  EXPECT_EQ(lo, 20.0);
  EXPECT_EQ(hi, 180.0);
}

// The paper split on a 4-level grid: p1 in {0, 130} trains, p1 in {60, 200}
// tests.
class BpWorkflow : public ::testing::Test {
 protected:
  void SetUp() override { WriteText(dir_ / "s.csv", GridCsv({0, 60, 130, 200}, 2)); }
  ScratchDir dir_;
};

TEST_F(BpWorkflow, TrainEvaluatePredictDriveKeepTheContract) {
  auto r = RunSoftik("train --data s.csv --model bp --out bp.json --epochs 80 --seed 3 --json",
                     dir_.path());
  EXPECT_RUN_OK(r);
  const auto train = ParseJson(r.out);
  EXPECT_EQ(train["kind"], "bp");
  EXPECT_TRUE(train["iterations"].is_number_integer());
  EXPECT_GE(train["iterations"].get<int>(), 1);
  EXPECT_LE(train["iterations"].get<int>(), 80);
  EXPECT_TRUE(train["train_loss"].is_number());
  EXPECT_GE(train["train_loss"].get<double>(), 0.0);
  EXPECT_TRUE(train["seconds"].is_number());
  EXPECT_TRUE(train["termination"].is_string());
  EXPECT_EQ(CountLines(r.out), 1);

  // The model file: kind, limits (default 0:200), provenance.
  const auto m = ParseJson(ReadText(dir_ / "bp.json"));
  EXPECT_EQ(m["kind"], "bp");
  EXPECT_EQ(m["limits"]["min_kpa"], 0.0);
  EXPECT_EQ(m["limits"]["max_kpa"], 200.0);
  const auto& prov = m["provenance"];
  EXPECT_EQ(prov["data_sha256"], Sha256Sum(dir_ / "s.csv"));
  EXPECT_EQ(prov["seed"], 3);
  EXPECT_FALSE(prov["softik_version"].get<std::string>().empty());
  EXPECT_FALSE(prov["git_revision"].get<std::string>().empty());
  // CLI.md's defaults, as the model records them.
  const auto& o = prov["options"];
  EXPECT_EQ(o["hidden"], 13);
  EXPECT_EQ(o["split"], "paper");
  // The default recipe is softik's (early stopping, no goal); the paper's
  // goal 0.01 is --recipe paper's.
  EXPECT_EQ(o["recipe"], "softik");
  EXPECT_EQ(o["goal_mse"].is_number() ? o["goal_mse"] : o["goal"], 0.0);
  r = RunSoftik("train --data s.csv --model bp --out paper.json --recipe paper --epochs 80 --seed 3",
                dir_.path());
  EXPECT_RUN_OK(r);
  EXPECT_EQ(ParseJson(ReadText(dir_ / "paper.json"))["provenance"]["options"]["goal_mse"], 0.01);
  EXPECT_EQ(o["learning_rate"].is_number() ? o["learning_rate"] : o["lr"], 0.01);
  EXPECT_NE(o.dump().find("\"lm\""), std::string::npos) << o.dump();

  // The test rows, repetitions averaged, then far targets.
  std::string targets = "x_mm,y_mm,z_mm\n";
  std::vector<V3> truth;
  for (double p1 : {60, 200}) {
    for (double p2 : {0, 60, 130, 200}) {
      for (double p3 : {0, 60, 130, 200}) truth.push_back({p1, p2, p3});
    }
  }
  const Csv s = ReadCsv(dir_ / "s.csv");
  for (const V3& p : truth) {
    V3 mean = {0, 0, 0};
    int n = 0;
    for (std::size_t i = 0; i < s.rows.size(); ++i) {
      if (s.Num(i, "p1_kpa") == p[0] && s.Num(i, "p2_kpa") == p[1] && s.Num(i, "p3_kpa") == p[2]) {
        mean[0] += s.Num(i, "x_mm"), mean[1] += s.Num(i, "y_mm"), mean[2] += s.Num(i, "z_mm");
        ++n;
      }
    }
    ASSERT_EQ(n, 2);
    targets += Num(mean[0] / n) + "," + Num(mean[1] / n) + "," + Num(mean[2] / n) + "\n";
  }
  const std::string far = FarTargetsCsv();
  targets += far.substr(far.find('\n') + 1);
  WriteText(dir_ / "t.csv", targets);
  r = RunSoftik("predict --model bp.json --targets t.csv --out p.csv", dir_.path());
  EXPECT_RUN_OK(r);
  const Csv p = ReadCsv(dir_ / "p.csv");
  ASSERT_EQ(p.rows.size(), truth.size() + 8);
  EXPECT_EQ(std::vector<std::string>(p.header.begin(), p.header.begin() + 7),
            (std::vector<std::string>{"x_mm", "y_mm", "z_mm", "p1_kpa", "p2_kpa", "p3_kpa", "status"}));
  ExpectPressuresWithin(p, 0, 200, "bp predict");
  EXPECT_EQ(p.Text(truth.size() + 7, "status") == "ok", false) << "a target at 1e300 mm is not ok";

  // evaluate's metrics, recomputed from predict's pressures (CLI.md's definitions).
  r = RunSoftik("evaluate --model bp.json --data s.csv --json", dir_.path());
  EXPECT_RUN_OK(r);
  const auto ev = ParseJson(r.out);
  double ape_sum = 0, ape_max = 0, ss = 0;
  int n_ape = 0, n_zero = 0;
  double r2 = 0;
  for (int c = 0; c < 3; ++c) {
    const std::string col = "p" + std::to_string(c + 1) + "_kpa";
    double mean = 0;
    for (const V3& t : truth) mean += t[c];
    mean /= static_cast<double>(truth.size());
    double ss_res = 0, ss_tot = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const double f = p.Num(i, col), t = truth[i][c];
      ss += (f - t) * (f - t);
      ss_res += (f - t) * (f - t);
      ss_tot += (t - mean) * (t - mean);
      if (t == 0) {
        ++n_zero;
      } else {
        const double ape = std::fabs(f - t) / std::fabs(t) * 100;
        ape_sum += ape, ape_max = std::max(ape_max, ape), ++n_ape;
      }
    }
    r2 += (1 - ss_res / ss_tot) / 3;
  }
  const double rmse = std::sqrt(ss / (3.0 * truth.size()));
  EXPECT_EQ(ev["n_pairs"], 3 * static_cast<int>(truth.size()));
  EXPECT_EQ(ev["n_zero_excluded"], n_zero);
  EXPECT_NEAR(ev["mape_pct"].get<double>(), ape_sum / n_ape, 1e-6);
  EXPECT_NEAR(ev["max_ape_pct"].get<double>(), ape_max, 1e-6);
  EXPECT_NEAR(ev["r2"].get<double>(), r2, 1e-9);
  EXPECT_NEAR(ev["rmse_kpa"].get<double>(), rmse, 1e-6);
  EXPECT_NEAR(ev["rmse_pct_span"].get<double>(), rmse / 200.0 * 100.0, 1e-6);

  // drive: DATA.md's run columns, the rig's narrower limits respected, the
  // error the distance from target to measured tip.
  WriteText(dir_ / "far.csv", FarTargetsCsv());
  r = RunSoftik("drive --model bp.json --targets far.csv --out run.csv --limits 0:150", dir_.path());
  EXPECT_RUN_OK(r);
  const Csv run = ReadCsv(dir_ / "run.csv");
  for (const char* c : {"x_mm", "y_mm", "z_mm", "p1_kpa", "p2_kpa", "p3_kpa", "mx_mm", "my_mm", "mz_mm",
                        "error_mm", "status"}) {
    EXPECT_GE(run.Col(c), 0) << c;
  }
  ASSERT_EQ(run.rows.size(), 8u);
  ExpectPressuresWithin(run, 0, 150, "drive");
  for (std::size_t i = 0; i + 1 < run.rows.size(); ++i) {  // the last is 1e300 away
    const double d = std::sqrt(std::pow(run.Num(i, "x_mm") - run.Num(i, "mx_mm"), 2) +
                               std::pow(run.Num(i, "y_mm") - run.Num(i, "my_mm"), 2) +
                               std::pow(run.Num(i, "z_mm") - run.Num(i, "mz_mm"), 2));
    EXPECT_NEAR(run.Num(i, "error_mm"), d, 1e-9 * std::max(1.0, d)) << i;
  }
  // The simulated rig adds its noise-free tip: true_error_mm is the
  // target's distance from it, and the measurement lies within its noise.
  for (std::size_t i = 0; i + 1 < run.rows.size(); ++i) {
    double d = 0, noise = 0;
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, "xyz"[k]);
      d += std::pow(run.Num(i, axis + "_mm") - run.Num(i, "true_" + axis + "_mm"), 2);
      noise += std::pow(run.Num(i, "m" + axis + "_mm") - run.Num(i, "true_" + axis + "_mm"), 2);
    }
    EXPECT_NEAR(run.Num(i, "true_error_mm"), std::sqrt(d), 1e-9 * std::max(1.0, std::sqrt(d))) << i;
    EXPECT_LT(std::sqrt(noise), 3.0) << i;
  }
  // --json: the noise-free tip's summary beside the measured one (all but
  // the 1e300 target, whose distance is not finite).
  std::string near = FarTargetsCsv();
  near.erase(near.find("1e300,"));
  WriteText(dir_ / "near.csv", near);
  r = RunSoftik("drive --model bp.json --targets near.csv --out run2.csv --limits 0:150 --json", dir_.path());
  EXPECT_RUN_OK(r);
  const auto summary = ParseJson(r.out);
  double true_mean = 0;
  for (std::size_t i = 0; i + 1 < run.rows.size(); ++i) true_mean += run.Num(i, "true_error_mm") / (run.rows.size() - 1);
  EXPECT_NEAR(summary["true_mean_mm"].get<double>(), true_mean, 1e-6 * std::max(1.0, true_mean));
  EXPECT_GE(summary["true_max_mm"].get<double>(), summary["true_mean_mm"].get<double>());
}

TEST(AcceptanceCommands, TrajectoryFigure8HasFortyOneWaypointsByDefault) {
  ScratchDir dir;
  const auto r = RunSoftik("trajectory figure8 --out f8.csv", dir.path());
  EXPECT_RUN_OK(r);
  const Csv f = ReadCsv(dir / "f8.csv");
  ASSERT_EQ(f.rows.size(), 41u);
  for (const char* c : {"x_mm", "y_mm", "z_mm"}) {
    EXPECT_NEAR(f.Num(0, c), f.Num(40, c), 1e-6) << c;  // a closed path
  }
  double span = 0;
  for (std::size_t i = 0; i < f.rows.size(); ++i) span = std::max(span, std::fabs(f.Num(i, "x_mm")));
  EXPECT_GT(span, 1.0);
  EXPECT_GT(f.Num(0, "z_mm"), 100.0);
}

// study paper at its smallest: table1.csv's columns and models, and its
// position errors recomputed from the run files the study wrote.
TEST(AcceptanceCommands, StudyTable1HasTheContractsColumns) {
  ScratchDir dir;
  const auto r = RunSoftik(
      "study paper --out st --no-pointer --quick --repeats 1 --from 3 --to 3 --epochs 5 --waypoints 5 "
      "--levels 0:200:100 --grid-repeats 1 --lrs 0.1 --trainers lm --seed 2",
      dir.path());
  EXPECT_RUN_OK(r);
  for (const char* f : {"report.md", "report.html", "table1.csv"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / "st" / f)) << f;
  }
  EXPECT_TRUE(std::filesystem::is_directory(dir.path() / "st" / "figures"));
  const Csv t = ReadCsv(dir / "st/table1.csv");
  // CLI.md's columns, then (the simulated rig knows its noise-free tip) the
  // true error's.
  EXPECT_EQ(t.header, (std::vector<std::string>{"model", "mean_mm", "max_mm", "std_mm", "mean_pct_length",
                                                "mape_pct", "max_ape_pct", "r2", "true_mean_mm", "true_max_mm",
                                                "true_std_mm"}));
  std::set<std::string> models;
  for (std::size_t i = 0; i < t.rows.size(); ++i) models.insert(t.Text(i, "model"));
  for (const char* m : {"bp", "analytical", "inversion-bp", "inversion-analytical"}) {
    EXPECT_EQ(models.count(m), 1u) << m;
  }
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const std::string model = t.Text(i, "model");
    EXPECT_LE(t.Num(i, "mean_mm"), t.Num(i, "max_mm")) << model;
    EXPECT_GE(t.Num(i, "std_mm"), 0.0) << model;
    const std::string run_path = dir / ("st/runs/" + model + ".csv");
    if (!std::filesystem::exists(run_path)) continue;
    const Csv run = ReadCsv(run_path);
    double sum = 0, mx = 0, true_sum = 0, true_mx = 0;
    for (std::size_t k = 0; k < run.rows.size(); ++k) {
      sum += run.Num(k, "error_mm");
      mx = std::max(mx, run.Num(k, "error_mm"));
      true_sum += run.Num(k, "true_error_mm");
      true_mx = std::max(true_mx, run.Num(k, "true_error_mm"));
    }
    ASSERT_FALSE(run.rows.empty()) << model;
    const double mean = sum / run.rows.size();
    EXPECT_NEAR(t.Num(i, "true_mean_mm"), true_sum / run.rows.size(), 1e-9 * std::max(1.0, mean)) << model;
    EXPECT_NEAR(t.Num(i, "true_max_mm"), true_mx, 1e-9 * std::max(1.0, mx)) << model;
    EXPECT_NEAR(t.Num(i, "mean_mm"), mean, 1e-9 * std::max(1.0, mean)) << model;
    EXPECT_NEAR(t.Num(i, "max_mm"), mx, 1e-9 * std::max(1.0, mx)) << model;
    // mean as % of the length at rest, recorded in the run file's provenance.
    for (const auto& c : run.comments) {
      const auto at = c.find("length_at_rest_mm=");
      if (at == std::string::npos) continue;
      const double l = std::stod(c.substr(at + 18));
      EXPECT_NEAR(t.Num(i, "mean_pct_length"), mean / l * 100.0, 1e-9 * std::max(1.0, mean)) << model;
    }
  }
}

// train --model inversion --forward spline: a spline fitted to the
// training rows, smoothing cross-validated over the repetitions, inverted
// within the limits; its model file predicts as the CLI's predict.
TEST(AcceptanceCommands, TrainInversionWithTheSplineForwardModel) {
  ScratchDir dir;
  auto r = RunSoftik("collect grid --out g.csv --repeats 2 --seed 3", dir.path());
  EXPECT_RUN_OK(r);
  r = RunSoftik("train --data g.csv --model inversion --forward spline --out s.json --json", dir.path());
  EXPECT_RUN_OK(r);
  const auto j = ParseJson(r.out);
  EXPECT_EQ(j["kind"], "inversion");
  EXPECT_EQ(j["forward"], "spline");
  EXPECT_EQ(j["spline_intervals"], 5);  // six levels: knots at the grid's levels
  EXPECT_NE(j["termination"].get<std::string>().find("repetitions (2 folds)"), std::string::npos) << r.out;
  // On the training rows the spline is within the rig's noise of the
  // measured tips; on the test rows (chamber 1 at levels it never saw)
  // within a few millimetres.
  EXPECT_LT(j["forward_rms_train_mm"].get<double>(), 1.0);
  EXPECT_LT(j["forward_rms_test_mm"].get<double>(), 4.0);
  const auto model = ParseJson(ReadText(dir / "s.json"));
  EXPECT_EQ(model["model"]["forward_kind"], "spline");
  EXPECT_EQ(model["model"]["forward"]["coefficients"][0].size(), 512u);

  WriteText(dir / "far.csv", FarTargetsCsv());
  r = RunSoftik("predict --model s.json --targets far.csv --out p.csv", dir.path());
  EXPECT_RUN_OK(r);
  const Csv p = ReadCsv(dir / "p.csv");
  ExpectPressuresWithin(p, 0, 200, "predict");
  EXPECT_EQ(p.Text(p.rows.size() - 1, "status"), "unreachable");  // 1e300 away

  r = RunSoftik("train --data g.csv --model inversion --forward spline --calibration a.json --out x.json",
                dir.path());
  ExpectError(r, 2, "--calibration is only for --forward analytical");
  r = RunSoftik("train --data g.csv --model inversion --forward splines --out x.json", dir.path());
  ExpectError(r, 2, "bp|analytical|spline");
}

// Progress goes to stderr on a terminal only: quiet in every other test
// (EXPECT_RUN_OK), drawn under a pseudo-terminal here.
TEST(AcceptanceCommands, ProgressOnlyOnATerminal) {
  ScratchDir dir;
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  const char* exe = std::getenv("SOFTIK_EXE");
  ASSERT_NE(exe, nullptr);
  auto on_tty = [&](const std::string& args) {
    const std::string cmd = "cd '" + dir.path().string() + "' && script -qec \"'" + exe + "' " + args +
                            " >/dev/null\" /dev/null >tty.txt 2>&1 </dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << args;
    return ReadText(dir / "tty.txt");
  };
  // Collection: a bar counting the 27 grid points.
  std::string tty = on_tty("collect grid --levels 0:200:100 --repeats 1 --out g.csv");
  EXPECT_NE(tty.find("27/27"), std::string::npos) << tty;
  // Training: a line with the elapsed time.
  tty = on_tty("train --data g.csv --out bp.json --epochs 20 --hidden 4");
  EXPECT_NE(tty.find("train"), std::string::npos) << tty;
  EXPECT_NE(tty.find("elapsed"), std::string::npos) << tty;
}

}  // namespace
}  // namespace softik::acceptance
