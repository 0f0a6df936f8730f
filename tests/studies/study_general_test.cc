// `softik study paper` on rigs other than the default simulated one: other
// actuators through --rig-config, other --limits, a different simulator
// through --rig exec:, other seeds. Each study is small (a second or so);
// what is checked is that nothing assumes the default rig: the grid follows
// the limits, the figure-8 follows the workspace, the analytical model's
// geometry follows the rig, the report names the rig.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/rig_config.h"
#include "studies/analytical_geometry.h"
#include "test_util.h"

namespace softik {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using softik::testing::ReadText;
using softik::testing::RunSoftik;
using softik::testing::ScratchDir;
using softik::testing::WriteText;

const std::string kSmall = softik::testing::kSmallStudy;

std::string Adapter() { return std::string(SOFTIK_SOURCE_DIR) + "/hw/examples/rig_adapter.py"; }

json Metrics(const ScratchDir& dir, const std::string& study) {
  return json::parse(ReadText(dir / (study + "/metrics.json")));
}

// Table 1's column `col` for `model`.
double Table1(const ScratchDir& dir, const std::string& study, const std::string& model, int col = 1) {
  const CsvTable t = CsvTable::Parse("table1.csv", ReadText(dir / (study + "/table1.csv")));
  for (const auto& r : t.rows()) {
    if (r.fields[0] == model) return t.Number(r, col);
  }
  ADD_FAILURE() << "no " << model << " in " << study << "/table1.csv";
  return NAN;
}

TEST(StudyGeneral, GridLevelsAndCommandsFollowTheLimits) {
  ScratchDir dir;
  const auto r = RunSoftik(std::string("study paper --out s --limits 20:150 --seed 3 ") + kSmall, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const SampleFile samples = ReadSamples(dir / "s/data/samples.csv");
  std::set<double> levels;
  for (const auto& row : samples.rows) levels.insert(row.pressures_kpa[0]);
  EXPECT_EQ(levels, (std::set<double>{20, 46, 72, 98, 124, 150}));
  // The elongation run: eleven levels across the limits, as the paper's 0..200 step 20.
  std::set<double> elongation;
  for (const auto& row : ReadElongation(dir / "s/data/elongation.csv").rows) elongation.insert(row.pressures_kpa[0]);
  ASSERT_EQ(elongation.size(), 11u);
  EXPECT_EQ(*elongation.begin(), 20.0);
  EXPECT_EQ(*elongation.rbegin(), 150.0);
  for (const char* model : {"bp", "analytical", "inversion-bp", "inversion-analytical"}) {
    const CsvTable run = CsvTable::Parse("run", ReadText(dir / (std::string("s/runs/") + model + ".csv")));
    for (const auto& row : run.rows()) {
      for (int c = 3; c < 6; ++c) {
        EXPECT_GE(run.Number(row, c), 20.0) << model;
        EXPECT_LE(run.Number(row, c), 150.0) << model;
      }
    }
  }
  EXPECT_EQ(Metrics(dir, "s")["options"]["limits_kpa"], "20:150");
}

TEST(StudyGeneral, SimGeometryComesFromTheRigConfigAsInCalibrate) {
  ScratchDir dir;
  // Other chambers and body: d, A and A' differ from the default rig's.
  WriteText(dir / "rig.json",
            R"({"geometry": {"chamber_offset_mm": 11.5, "chamber_radius_mm": 3.5, "body_radius_mm": 17}})");
  const auto r = RunSoftik(std::string("study paper --out s --rig-config rig.json --seed 4 ") + kSmall, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const json cal = Metrics(dir, "s")["calibration"];
  const RigConfig config = LoadRigConfig(dir / "rig.json");
  EXPECT_DOUBLE_EQ(cal["d_mm"].get<double>(), 11.5);
  EXPECT_DOUBLE_EQ(cal["chamber_area_mm2"].get<double>(), config.geometry.chamber_area_mm2());
  EXPECT_DOUBLE_EQ(cal["projected_area_mm2"].get<double>(), config.geometry.body_area_mm2());
  EXPECT_NEAR(cal["mu0_mpa"].get<double>(),
              config.geometry.chamber_area_mm2() / (cal["k_per_mpa"].get<double>() * config.geometry.body_area_mm2()),
              1e-9);
  // `softik calibrate` on the same run with the same configuration: the same model.
  const auto c = RunSoftik("calibrate --data s/data/elongation.csv --out a.json --rig-config rig.json --json",
                           dir.path());
  ASSERT_EQ(c.status, 0) << c.err;
  const json j = json::parse(c.out);
  for (const char* key : {"d_mm", "chamber_area_mm2", "projected_area_mm2", "k_per_mpa", "l0_mm", "mu0_mpa"}) {
    EXPECT_DOUBLE_EQ(j[key].get<double>(), cal[key].get<double>()) << key;
  }
  // The report and metrics hold the rig's parameters as used.
  EXPECT_EQ(Metrics(dir, "s")["rig_config"]["geometry"]["chamber_offset_mm"].get<double>(), 11.5);
  EXPECT_EQ(Metrics(dir, "s")["rig_config"]["geometry"]["body_length_mm"].get<double>(),
            RigConfig{}.geometry.body_length_mm);
  const json model = json::parse(ReadText(dir / "s/models/analytical.json"));
  EXPECT_NE(model.dump().find("\"d_mm\":11.5"), std::string::npos) << model.dump();
  EXPECT_NE(ReadText(dir / "s/report.md").find("rig.json"), std::string::npos);
}

TEST(StudyGeneral, ResolvesGeometryBySimOrOtherRig) {
  ScratchDir dir;
  WriteText(dir / "adapter.json", R"({"d_mm": 15})");  // an exec rig's own format
  const AnalyticalGeometry exec = ResolveAnalyticalGeometry("exec:sim.py", dir / "adapter.json", 0.0);
  EXPECT_TRUE(exec.fit_d);
  EXPECT_TRUE(std::isnan(exec.parameters.mu0_mpa()));  // areas unknown
  const AnalyticalGeometry sim = ResolveAnalyticalGeometry("sim", "", 20.0);
  EXPECT_FALSE(sim.fit_d);
  EXPECT_EQ(sim.parameters.d_mm, RigConfig{}.geometry.chamber_offset_mm);
  EXPECT_EQ(sim.parameters.l0_mm, RigConfig{}.geometry.length_at_rest_mm() - 20.0);
  EXPECT_GT(sim.parameters.mu0_mpa(), 0.0);
  EXPECT_THROW(ResolveAnalyticalGeometry("sim", dir / "adapter.json", 0.0), Error);  // not a RigConfig
  EXPECT_EQ(sim.source.find("NOTE"), std::string::npos);
  EXPECT_EQ(sim.parameters.rotation_deg, 0.0);
  // Chambers 120 deg apart but turned: modelled with that rotation, no note.
  WriteText(dir / "turned.json", R"({"geometry": {"chamber_angles_deg": [0, 120, 240]}})");
  const AnalyticalGeometry turned = ResolveAnalyticalGeometry("sim", dir / "turned.json", 0.0);
  EXPECT_NEAR(turned.parameters.rotation_deg, -90.0, 1e-9);
  EXPECT_EQ(turned.source.find("NOTE"), std::string::npos) << turned.source;
  WriteText(dir / "wrapped.json", R"({"geometry": {"chamber_angles_deg": [100, 220, -20]}})");
  EXPECT_NEAR(ResolveAnalyticalGeometry("sim", dir / "wrapped.json", 0.0).parameters.rotation_deg, 10.0, 1e-9);
  // Not 120 deg apart: the nearest turned placement, and the report says so.
  WriteText(dir / "uneven.json", R"({"geometry": {"chamber_angles_deg": [90, 200, 330]}})");
  const AnalyticalGeometry uneven = ResolveAnalyticalGeometry("sim", dir / "uneven.json", 0.0);
  EXPECT_NE(uneven.source.find("not 120 deg apart"), std::string::npos) << uneven.source;
  EXPECT_NEAR(uneven.parameters.rotation_deg, -10.0 / 3.0, 0.01);  // the offsets' circular mean
}

// The example adapter is a constant-curvature simulator with its own d: the
// analytical model must find that d in the data, not take the default rig's.
TEST(StudyGeneral, ExecRigAnalyticalModelFitsTheSimulatorsGeometry) {
  ScratchDir dir;
  // Its own pressure limit too, below --limits' 200 kPa: the study keeps to
  // the rig's.
  WriteText(dir / "adapter.json", R"({"d_mm": 15, "noise_mm": 0.1, "max_kpa": 150})");
  const auto r = RunSoftik("study paper --out s --seed 6 --rig-config adapter.json --rig exec:\"python3 " +
                               Adapter() + "\" " + kSmall,
                           dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const json cal = Metrics(dir, "s")["calibration"];
  EXPECT_TRUE(cal["d_fitted"].get<bool>());
  EXPECT_NEAR(cal["d_mm"].get<double>(), 15.0, 0.3);
  EXPECT_TRUE(cal["mu0_mpa"].is_null());
  EXPECT_EQ(Metrics(dir, "s")["options"]["limits_kpa"], "0:150");
  double top = 0.0;
  for (const auto& row : ReadSamples(dir / "s/data/samples.csv").rows) top = std::max(top, row.pressures_kpa.maxCoeff());
  EXPECT_EQ(top, 150.0);
  // The simulator is the analytical model itself: it drives within the noise.
  EXPECT_LT(Table1(dir, "s", "analytical"), 1.0);
  const std::string md = ReadText(dir / "s/report.md");
  EXPECT_NE(md.find("mu0 not derived"), std::string::npos);
  EXPECT_NE(md.find("exec:python3"), std::string::npos);
}

// Other actuators through --rig-config: each study runs, its figure-8 is
// sized to that actuator's workspace (a short body bends its tip through a
// smaller region than a long one), stays inside the pressure band, and the
// report names the configuration.
TEST(StudyGeneral, OtherActuatorsGetTheirOwnWorkspace) {
  ScratchDir dir;
  const std::vector<std::pair<std::string, std::string>> rigs = {
      {"short", R"({"geometry": {"body_length_mm": 100}})"},  // 120 mm with the cap
      {"long", R"({"geometry": {"body_length_mm": 280}, "material": {"gravity_m_s2": 0}})"},
      {"heavy", R"({"material": {"gravity_m_s2": 30, "yeoh_c1_mpa": 0.09},
                   "pressure": {"play_widths_kpa": [4, 8, 12], "sensor_noise_kpa": 1.0, "ripple_kpa": 4},
                   "camera": {"noise_mm": 1.0}})"},
  };
  std::map<std::string, double> half_width;
  for (const auto& [name, config] : rigs) {
    WriteText(dir / (name + ".json"), config);
    const auto r = RunSoftik("study paper --out " + name + " --rig-config " + name + ".json --seed 8 " + kSmall,
                             dir.path());
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
    const json m = Metrics(dir, name);
    const json f8 = m["figure8"];
    EXPECT_TRUE(f8["sized_from_workspace"].get<bool>()) << name;
    half_width[name] = f8["half_width_x_mm"].get<double>();
    EXPECT_GE(f8["min_pressure_kpa"].get<double>(), 20.0 - 1e-9) << name;
    EXPECT_LE(f8["max_pressure_kpa"].get<double>(), 180.0 + 1e-9) << name;
    const double length = m["length_at_rest_mm"].get<double>();
    // The targets are where the rig's tip can go: z about the actuator's length.
    for (const Target& t : ReadTargets(dir / (name + "/data/figure8.csv"))) {
      EXPECT_GT(t.tip_mm[2], 0.5 * length) << name;
      EXPECT_LT(t.tip_mm[2], 1.3 * length) << name;
    }
    // Every model drives the path to within a fifth of the actuator's length.
    for (const char* model : {"bp", "analytical", "inversion-bp", "inversion-analytical"}) {
      EXPECT_LT(Table1(dir, name, model, 4), 20.0) << name << " " << model;
    }
    const std::string md = ReadText(dir / (name + "/report.md"));
    EXPECT_NE(md.find("config=" + name + ".json"), std::string::npos) << name;
    EXPECT_NE(md.find(Sha256OfFile(dir / (name + ".json"))), std::string::npos) << name;
  }
  EXPECT_LT(half_width["short"], 0.6 * half_width["long"]);
}

// A body turned about its axis (chambers at 0, 120, 240 deg): the analytical
// model turns with it and drives the figure-8 as well as on the default body.
TEST(StudyGeneral, ATurnedBodyKeepsTheAnalyticalModelOnTarget) {
  ScratchDir dir;
  WriteText(dir / "turned.json", R"({"geometry": {"chamber_angles_deg": [0, 120, 240]}})");
  WriteText(dir / "plain.json", "{}");
  for (const char* name : {"plain", "turned"}) {
    const auto r = RunSoftik(std::string("study paper --out ") + name + " --rig-config " + name +
                                 ".json --seed 8 " + kSmall,
                             dir.path());
    ASSERT_EQ(r.status, 0) << name << ": " << r.err;
  }
  EXPECT_NEAR(Metrics(dir, "turned")["calibration"]["rotation_deg"].get<double>(), -90.0, 1e-9);
  for (const char* model : {"analytical", "inversion-analytical"}) {
    EXPECT_LT(Table1(dir, "turned", model), 1.2 * Table1(dir, "plain", model) + 1.0) << model;
  }
  EXPECT_NE(ReadText(dir / "turned/report.md").find("turned by -90"), std::string::npos);
}

// The example adapter as it comes (its own d, no configuration) through the
// whole study, and a second seed: nothing rests on one lucky seed.
TEST(StudyGeneral, ExecAdapterStudyEndToEndOnTwoSeeds) {
  ScratchDir dir;
  for (const int seed : {2, 9}) {
    const std::string out = "s" + std::to_string(seed);
    const auto r = RunSoftik("study paper --out " + out + " --seed " + std::to_string(seed) +
                                 " --rig exec:\"python3 " + Adapter() + " --noise-mm 0.2\" " + kSmall,
                             dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    const json m = Metrics(dir, out);
    EXPECT_NEAR(m["calibration"]["d_mm"].get<double>(), 20.0, 0.5);  // the adapter's D
    EXPECT_EQ(m["figure8"]["checked_on"], "the calibrated analytical forward model");
    // The simulator is the analytical model: within its noise; the others
    // (short trainings here) within a sixth of the length.
    EXPECT_LT(Table1(dir, out, "analytical", 4), 0.5) << seed;
    EXPECT_LT(Table1(dir, out, "inversion-analytical", 4), 0.5) << seed;
    for (const char* model : {"bp", "inversion-bp"}) {
      EXPECT_LT(Table1(dir, out, model, 4), 15.0) << seed << " " << model;
    }
    EXPECT_TRUE(fs::exists(dir / (out + "/best.json")));
  }
}

// The default simulated rig on other seeds: the paper's finding (the BP
// network ahead of the analytical model, whose constant-curvature assumption
// the rod breaks) holds on each, not on one seed only.
TEST(StudyGeneral, DefaultRigOnOtherSeeds) {
  ScratchDir dir;
  for (const int seed : {21, 22}) {
    const std::string out = "s" + std::to_string(seed);
    const auto r = RunSoftik("study paper --out " + out + " --seed " + std::to_string(seed) + " " + kSmall,
                             dir.path());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(Metrics(dir, out)["bp_ahead_of_analytical"].get<bool>()) << seed;
    EXPECT_LT(Table1(dir, out, "bp"), Table1(dir, out, "analytical")) << seed;
  }
}

// --fit-d on the simulated rig: d from the grid data, the areas (and so mu0)
// still from the configuration.
TEST(StudyGeneral, FitDOnTheSimulatedRigKeepsTheConfiguredAreas) {
  ScratchDir dir;
  const auto r = RunSoftik(std::string("study paper --out s --fit-d --seed 5 ") + kSmall, dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const json cal = Metrics(dir, "s")["calibration"];
  EXPECT_TRUE(cal["d_fitted"].get<bool>());
  EXPECT_TRUE(cal["mu0_mpa"].is_number());
  EXPECT_DOUBLE_EQ(cal["chamber_area_mm2"].get<double>(), RigConfig{}.geometry.chamber_area_mm2());
  EXPECT_NE(cal["d_mm"].get<double>(), RigConfig{}.geometry.chamber_offset_mm);
  EXPECT_TRUE(Metrics(dir, "s")["options"]["fit_chamber_offset"].get<bool>());
}

}  // namespace
}  // namespace softik
