// `softik calibrate` and `softik train --model inversion` as a user runs them:
// a generated elongation run calibrates to the law that made it, the model
// file loads in predict, and bad input exits 2 naming file:line:col while
// writing nothing.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "models/analytical_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::RunSoftik;
using testing::ScratchDir;
using testing::WriteText;

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

// An elongation run by the paper's law (k = 2.128 MPa^-1), the marker `cap_mm`
// beyond the chambers' ends.
std::string ElongationCsv(double l0_mm, double cap_mm) {
  AnalyticalParameters law;
  law.l0_mm = l0_mm;
  std::string s = "# source: test law k=2.128\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep\n";
  for (int rep = 0; rep < 2; ++rep) {
    for (int p = 0; p <= 200; p += 20) {
      const double z = AnalyticalLengthMm(law, p) + cap_mm;
      s += Num(p) + "," + Num(p) + "," + Num(p) + ",0,0," + Num(z) + "," + std::to_string(rep) +
           "\n";
    }
  }
  return s;
}

TEST(CalibrateCli, RecoversTheLawAndWritesALoadableModel) {
  ScratchDir dir;
  WriteText(dir / "elong.csv", ElongationCsv(210.0, 0.0));
  const auto r = RunSoftik("calibrate --data elong.csv --out a.json --json --curve fig9.csv",
                           dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"k_per_mpa", "k_stderr", "l0_mm", "l0_stderr", "mu0_mpa", "rms_residual_kpa", "n"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_NEAR(j["k_per_mpa"].get<double>(), 2.128, 2.128e-3);
  EXPECT_NEAR(j["l0_mm"].get<double>(), 210.0, 0.21);
  EXPECT_EQ(j["n"].get<int>(), 22);
  EXPECT_LT(j["rms_residual_kpa"].get<double>(), 1e-3);
  // mu0 by eq. (22) with the rig's areas A and A'.
  const double a = j["chamber_area_mm2"].get<double>(), a_proj = j["projected_area_mm2"].get<double>();
  EXPECT_GT(a, 0.0);
  EXPECT_GT(a_proj, a);
  EXPECT_NEAR(j["mu0_mpa"].get<double>(), a / (j["k_per_mpa"].get<double>() * a_proj), 1e-9);

  const LoadedModel m = LoadModel(dir / "a.json");
  EXPECT_EQ(m.model->kind(), "analytical");
  const std::string fig9 = testing::ReadText(dir / "fig9.csv");
  EXPECT_NE(fig9.find("series,pressure_kpa,length_mm"), std::string::npos);
  EXPECT_NE(fig9.find("fit,"), std::string::npos);

  // predict loads it through the one interface.
  WriteText(dir / "t.csv", "x_mm,y_mm,z_mm\n0,-10,215\n0,0,400\n");
  const auto p = RunSoftik("predict --model a.json --targets t.csv --out p.csv", dir.path());
  ASSERT_EQ(p.status, 0) << p.err;
  const auto rows = ReadPredictions(dir / "p.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].prediction.status, PredictionStatus::kOk);
  EXPECT_EQ(rows[1].prediction.status, PredictionStatus::kClamped);
}

// An elongation run by the paper's law at `pressures` (each twice), with or
// without a rep column.
std::string LawRunCsv(const std::vector<double>& pressures, bool with_rep) {
  AnalyticalParameters law;
  std::string s = std::string("p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm") + (with_rep ? ",rep" : "") + "\n";
  for (int rep = 1; rep <= 2; ++rep) {
    for (double p : pressures) {
      s += Num(p) + "," + Num(p) + "," + Num(p) + ",0,0," + Num(AnalyticalLengthMm(law, p));
      s += (with_rep ? "," + std::to_string(rep) : std::string()) + "\n";
    }
  }
  return s;
}

// Runs that do not hold 0 kPa calibrate from what they hold: a vacuum run
// from -20 kPa on -20:34, and a run from 20 kPa (l0 is then extrapolated);
// neither needs a rep column.
TEST(CalibrateCli, RunsFromVacuumOrWithoutZeroCalibrateFromWhatTheyHold) {
  ScratchDir dir;
  WriteText(dir / "vacuum.csv", LawRunCsv({-20, -14.6, -9.2, -3.8, 1.6, 7, 12.4, 17.8, 23.2, 28.6, 34}, false));
  WriteText(dir / "from20.csv", LawRunCsv({20, 40, 60, 80, 100, 120, 140, 160, 180, 200}, true));
  for (const char* run : {"vacuum.csv --limits -20:34", "from20.csv --limits 20:200"}) {
    const auto r = RunSoftik(std::string("calibrate --json --out a.json --data ") + run, dir.path());
    ASSERT_EQ(r.status, 0) << run << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["k_per_mpa"].get<double>(), AnalyticalParameters{}.k_per_mpa, 1e-6) << run;
    EXPECT_NEAR(j["l0_mm"].get<double>(), AnalyticalParameters{}.l0_mm, 1e-6) << run;
    EXPECT_LT(j["rms_residual_kpa"].get<double>(), 1e-6) << run;
    const LoadedModel m = LoadModel(dir / "a.json");
    EXPECT_EQ(m.model->limits().min_kpa, std::string(run).find("-20:34") != std::string::npos ? -20.0 : 20.0);
  }
}

TEST(CalibrateCli, HumanReadableWithStandardErrorsAndTheCap) {
  ScratchDir dir;
  WriteText(dir / "elong.csv", ElongationCsv(190.0, 20.0));
  const auto r = RunSoftik("calibrate --data elong.csv --out a.json --cap-mm 20", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("k   = 2.128"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("+-"), std::string::npos);
  EXPECT_NE(r.out.find("rms residual"), std::string::npos);
  const LoadedModel m = LoadModel(dir / "a.json");
  const auto& a = dynamic_cast<const AnalyticalInverseModel&>(*m.model);
  EXPECT_NEAR(a.parameters().l0_mm, 190.0, 1e-3);
  EXPECT_EQ(a.parameters().cap_mm, 20.0);
}

TEST(CalibrateCli, BadInputExitsTwoNamingTheFileAndWritesNothing) {
  ScratchDir dir;
  std::string text = ElongationCsv(210.0, 0.0);
  // Line 4 (after the comment and the header, the 2nd data row): column 6 not a number.
  const auto line4 = text.find('\n', text.find('\n', text.find('\n') + 1) + 1) + 1;
  const auto z = text.find(",0,0,", line4) + 5;
  text.replace(z, text.find(',', z) - z, "abc");
  WriteText(dir / "bad.csv", text);
  const std::size_t before = dir.FileCount();
  auto r = RunSoftik("calibrate --data bad.csv --out a.json", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("softik: error: bad.csv:4:"), std::string::npos) << r.err;
  EXPECT_EQ(dir.FileCount(), before);

  // Not an elongation run: chamber pressures differ.
  WriteText(dir / "grid.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n40,0,0,0,-5,211\n");
  r = RunSoftik("calibrate --data grid.csv --out a.json", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("grid.csv:3"), std::string::npos) << r.err;

  // Too few rows, a missing file, bad options.
  WriteText(dir / "short.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n20,20,20,0,0,212\n");
  EXPECT_EQ(RunSoftik("calibrate --data short.csv --out a.json", dir.path()).status, 2);
  EXPECT_EQ(RunSoftik("calibrate --data none.csv --out a.json", dir.path()).status, 2);
  WriteText(dir / "elong.csv", ElongationCsv(210.0, 0.0));
  EXPECT_EQ(RunSoftik("calibrate --data elong.csv --out a.json --loss l7", dir.path()).status, 2);
  EXPECT_EQ(RunSoftik("calibrate --data elong.csv --out a.json --limits 5:1", dir.path()).status, 2);
  EXPECT_EQ(RunSoftik("calibrate --data elong.csv --out a.json --cap-mm -1", dir.path()).status, 2);
  EXPECT_EQ(RunSoftik("calibrate --data elong.csv", dir.path()).status, 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.json"));
}

TEST(CalibrateCli, DataThatCannotIdentifyTheParametersExitsTwoNamingTheFile) {
  ScratchDir dir;
  // Every length the same: k and l0 cannot both be fitted.
  WriteText(dir / "flat.csv",
            "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,215\n20,20,20,0,0,215\n"
            "40,40,40,0,0,215\n60,60,60,0,0,215\n");
  auto r = RunSoftik("calibrate --data flat.csv --out a.json", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("softik: error: flat.csv: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("length"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  // Every pressure the same.
  WriteText(dir / "still.csv",
            "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n50,50,50,0,0,215\n50,50,50,0,0,216\n"
            "50,50,50,0,0,217\n");
  r = RunSoftik("calibrate --data still.csv --out a.json", dir.path());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("softik: error: still.csv: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pressure"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "a.json"));
}

// Samples pressures -> tip from the analytical law on a 0..200 step 40 grid.
std::string GridCsv() {
  AnalyticalParameters law;
  std::string s = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n";
  for (int a = 0; a <= 200; a += 40)
    for (int b = 0; b <= 200; b += 40)
      for (int c = 0; c <= 200; c += 40) {
        const Vec3 tip = AnalyticalTipMm(law, Vec3(a, b, c));
        s += std::to_string(a) + "," + std::to_string(b) + "," + std::to_string(c) + "," +
             Num(tip.x()) + "," + Num(tip.y()) + "," + Num(tip.z()) + "\n";
      }
  return s;
}

TEST(TrainInversionCli, AnalyticalForwardFromACalibration) {
  ScratchDir dir;
  WriteText(dir / "elong.csv", ElongationCsv(210.0, 0.0));
  WriteText(dir / "grid.csv", GridCsv());
  ASSERT_EQ(RunSoftik("calibrate --data elong.csv --out a.json", dir.path()).status, 0);
  const auto r = RunSoftik(
      "train --data grid.csv --model inversion --forward analytical --calibration a.json "
      "--out inv.json --json",
      dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "inversion");
  for (const char* key : {"iterations", "train_loss", "seconds", "termination"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_LT(j["forward_rms_test_mm"].get<double>(), 1e-3);
  const auto e = RunSoftik("evaluate --model inv.json --data grid.csv --json", dir.path());
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_LT(ej["rmse_kpa"].get<double>(), 0.01);

  // --forward analytical needs a calibration of kind analytical.
  EXPECT_EQ(RunSoftik("train --data grid.csv --model inversion --forward analytical --out x.json",
                      dir.path())
                .status,
            2);
  const auto wrong = RunSoftik(
      "train --data grid.csv --model inversion --forward analytical --calibration inv.json "
      "--out x.json",
      dir.path());
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.err.find("inv.json"), std::string::npos);
  EXPECT_EQ(RunSoftik("train --data grid.csv --model inversion --forward nn --out x.json",
                      dir.path())
                .status,
            2);
  // --tolerance-mm sets the distance within which a target counts as reached;
  // it must be > 0, and means nothing for a BP network.
  const auto tol = RunSoftik(
      "train --data grid.csv --model inversion --forward analytical --calibration a.json "
      "--tolerance-mm 2.5 --out tol.json --json",
      dir.path());
  ASSERT_EQ(tol.status, 0) << tol.err;
  EXPECT_EQ(nlohmann::json::parse(tol.out)["tolerance_mm"], 2.5);
  const LoadedModel loaded = LoadModel(dir / "tol.json");
  const auto* inversion = dynamic_cast<const InversionModel*>(loaded.model.get());
  ASSERT_NE(inversion, nullptr);
  EXPECT_EQ(inversion->options().tolerance_mm, 2.5);
  for (const char* bad : {"0", "-1", "nan"}) {
    const auto r2 = RunSoftik(
        std::string("train --data grid.csv --model inversion --forward analytical --calibration "
                    "a.json --out x.json --tolerance-mm ") + bad,
        dir.path());
    EXPECT_EQ(r2.status, 2) << bad << ": " << r2.err;
  }
  EXPECT_EQ(RunSoftik("train --data grid.csv --model bp --tolerance-mm 2 --out x.json", dir.path()).status,
            2);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
}

// A rig whose chamber offset softik does not know: --grid fits d to the grid's
// training rows, as `study paper` does for such rigs; without it, d is the
// configuration's (the default simulated rig's).
TEST(CalibrateCli, GridFitsTheChamberOffset) {
  ScratchDir dir;
  AnalyticalParameters law;
  law.d_mm = 17.0;
  WriteText(dir / "elong.csv", ElongationCsv(law.l0_mm, 0.0));
  std::string grid = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n";
  for (int a = 0; a <= 200; a += 50) {
    for (int b = 0; b <= 200; b += 50) {
      for (int c = 0; c <= 200; c += 50) {
        const Vec3 tip = AnalyticalTipMm(law, Vec3(a, b, c));
        grid += Num(a) + "," + Num(b) + "," + Num(c) + "," + Num(tip[0]) + "," + Num(tip[1]) + "," +
                Num(tip[2]) + "\n";
      }
    }
  }
  WriteText(dir / "grid.csv", grid);
  auto r = RunSoftik("calibrate --data elong.csv --grid grid.csv --out a.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["d_mm"].get<double>(), 17.0, 0.05);
  EXPECT_TRUE(j["d_fitted"].get<bool>());
  r = RunSoftik("calibrate --data elong.csv --out b.json --json", dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["d_fitted"].get<bool>());
  EXPECT_EQ(j["d_mm"].get<double>(), 10.0);  // the default simulated rig's d
  // A grid that never bends the actuator cannot give d: exit 2 naming the file.
  WriteText(dir / "flat.csv", "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm\n0,0,0,0,0,210\n100,100,100,0,0,220\n"
                              "200,200,200,0,0,230\n");
  r = RunSoftik("calibrate --data elong.csv --grid flat.csv --out c.json", dir.path());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("flat.csv"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace softik
