// DATA.md: nothing outside [p_min, p_max] is ever commanded or written as a
// prediction, for every model kind, with non-default limits, for targets far
// outside the workspace. CLI.md: --threads never changes an output file.
#include <gtest/gtest.h>

#include "acceptance_util.h"

namespace softik::acceptance {
namespace {

struct Kind {
  std::string name;
  std::string make;  // the command that writes m.json
  double lo, hi;
};

TEST(AcceptanceLimits, EveryKindPredictsAndDrivesWithinItsLimits) {
  ScratchDir dir;
  WriteText(dir / "s.csv", GridCsv({20, 100, 180}, 1));
  WriteText(dir / "e.csv", ElongationCsv({0, 20, 40, 60, 80, 100, 120, 140, 160, 180, 200}, 1));
  WriteText(dir / "far.csv", FarTargetsCsv());

  // calibrate --json keys (CLI.md) and the analytical model file.
  auto r = RunSoftik("calibrate --data e.csv --out an.json --limits 0:150 --json", dir.path());
  EXPECT_RUN_OK(r);
  const auto cal = ParseJson(r.out);
  for (const char* k : {"k_per_mpa", "k_stderr", "l0_mm", "l0_stderr", "mu0_mpa", "rms_residual_kpa", "n"}) {
    EXPECT_TRUE(cal.contains(k)) << k;
  }
  EXPECT_EQ(cal["n"], 11);
  EXPECT_GT(cal["k_per_mpa"].get<double>(), 0.0);
  EXPECT_GT(cal["mu0_mpa"].get<double>(), 0.0);
  EXPECT_GE(cal["k_stderr"].get<double>(), 0.0);
  // The length of each row is z_mm: the 0 kPa row is 200 mm long.
  EXPECT_NEAR(cal["l0_mm"].get<double>(), 200.0, 5.0);

  const std::vector<Kind> kinds = {
      {"bp", "train --data s.csv --out m.json --epochs 40 --limits 20:180 --json", 20, 180},
      {"analytical", "", 0, 150},
      {"inversion", "train --data s.csv --model inversion --forward analytical --calibration an.json "
                    "--out m.json --limits 20:180 --json", 20, 180},
      {"inversion", "train --data s.csv --model inversion --forward bp --out m.json --epochs 40 "
                    "--limits 0:150 --json", 0, 150},
      {"ensemble", "beyond train --data s.csv --model ensemble --members 2 --hidden 4 --epochs 20 "
                   "--out m.json --limits 20:180", 20, 180},
      {"bp-hysteresis", "beyond train --data s.csv --model bp-hysteresis --hidden 4 --epochs 20 "
                        "--out m.json --limits 20:180", 20, 180},
  };
  for (const Kind& k : kinds) {
    SCOPED_TRACE(k.name + " " + k.make);
    const std::string model = k.make.empty() ? "an.json" : "m.json";
    if (!k.make.empty()) {
      r = RunSoftik(k.make, dir.path());
      EXPECT_RUN_OK(r);
      if (k.make.find("--json") != std::string::npos) {
        const auto j = ParseJson(r.out);
        for (const char* key : {"kind", "iterations", "train_loss", "seconds", "termination"}) {
          EXPECT_TRUE(j.contains(key)) << key;
        }
        EXPECT_EQ(j["kind"], k.name);
      }
    }
    const auto m = ParseJson(ReadText(dir / model));
    EXPECT_EQ(m["kind"], k.name);
    EXPECT_EQ(m["limits"]["min_kpa"], k.lo);
    EXPECT_EQ(m["limits"]["max_kpa"], k.hi);
    EXPECT_TRUE(m["provenance"].contains("data_sha256"));
    r = RunSoftik("predict --model " + model + " --targets far.csv --out p.csv", dir.path());
    EXPECT_RUN_OK(r);
    const Csv p = ReadCsv(dir / "p.csv");
    ASSERT_EQ(p.rows.size(), 8u);
    ExpectPressuresWithin(p, k.lo, k.hi, k.name);
    // Far outside the workspace no model may claim a plain "ok".
    EXPECT_NE(p.Text(7, "status"), "ok") << "target at 1e300 mm";
  }

  // Driving a 0:150 model on a rig limited to 20:180, the loop correcting
  // from the measured tip: only pressures within both limits are commanded.
  r = RunSoftik("drive --model an.json --targets far.csv --out run.csv --limits 20:180 --closed-loop",
                dir.path());
  EXPECT_RUN_OK(r);
  const Csv run = ReadCsv(dir / "run.csv");
  ASSERT_EQ(run.rows.size(), 8u);
  ExpectPressuresWithin(run, 20, 150, "closed-loop drive");
}

// --threads 1 and --threads 2 give byte-identical files (train with
// restarts, the hidden sweep, predict with an NLopt inversion).
TEST(AcceptanceDeterminism, ThreadCountNeverChangesAnOutputFile) {
  ScratchDir dir;
  WriteText(dir / "s.csv", GridCsv({0, 100, 200}, 1));
  WriteText(dir / "far.csv", FarTargetsCsv());
  for (const char* n : {"1", "2"}) {
    const std::string t = std::string(" --threads ") + n;
    auto r = RunSoftik("train --data s.csv --out bp" + std::string(n) +
                           ".json --restarts 3 --epochs 20 --seed 9" + t,
                       dir.path());
    EXPECT_RUN_OK(r);
    r = RunSoftik("sweep hidden --data s.csv --out sw" + std::string(n) +
                      " --from 3 --to 4 --repeats 2 --epochs 10 --trainers lm,gd --seed 9 --json" + t,
                  dir.path());
    EXPECT_RUN_OK(r);
    if (std::string(n) == "1") {
      // CLI.md's sweep keys.
      const auto j = ParseJson(r.out);
      ASSERT_TRUE(j["runs"].is_array());
      EXPECT_EQ(j["runs"].size(), 2u * 2u * 2u);
      for (const auto& run : j["runs"]) {
        for (const char* k : {"hidden", "lr", "trainer", "seed", "r2", "test_loss", "iterations"}) {
          EXPECT_TRUE(run.contains(k)) << k;
        }
        EXPECT_GE(run["hidden"].get<int>(), 3);
        EXPECT_LE(run["hidden"].get<int>(), 4);
      }
      EXPECT_TRUE(j.contains("best"));
      r = RunSoftik("train --data s.csv --model inversion --out inv.json --epochs 30 --seed 9", dir.path());
      EXPECT_RUN_OK(r);
    }
    r = RunSoftik("predict --model inv.json --targets far.csv --out p" + std::string(n) + ".csv" + t,
                  dir.path());
    EXPECT_RUN_OK(r);
  }
  EXPECT_EQ(ReadText(dir / "bp1.json"), ReadText(dir / "bp2.json"));
  EXPECT_EQ(ReadText(dir / "p1.csv"), ReadText(dir / "p2.csv"));
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "sw1")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(ReadText(e.path().string()), ReadText(dir / ("sw2/" + name))) << name;
    ++files;
  }
  EXPECT_GE(files, 2u);

  // sweep lr: CLI.md's keys, one run per learning rate.
  const auto r = RunSoftik("sweep lr --data s.csv --out lr --lrs 0.01,0.1 --hidden 3 --epochs 10 --json",
                           dir.path());
  EXPECT_RUN_OK(r);
  const auto j = ParseJson(r.out);
  ASSERT_TRUE(j["runs"].is_array());
  std::set<double> lrs;
  for (const auto& run : j["runs"]) {
    if (run["trainer"] == "gd") lrs.insert(run["lr"].get<double>());
  }
  EXPECT_EQ(lrs, (std::set<double>{0.01, 0.1}));
  EXPECT_TRUE(j.contains("best"));
}

}  // namespace
}  // namespace softik::acceptance
