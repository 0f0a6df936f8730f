// The collection protocols on the simulated rig: order, file contents,
// magnitudes, hysteresis in the data and byte-identical reproducibility.
#include "hw/collect.h"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "hw/sim_rig.h"
#include "test_util.h"

namespace softik {
namespace {

const std::vector<double> kPaperLevels = {0, 40, 80, 120, 160, 200};

TEST(CollectTest, SerpentineVisitsEveryPointOnceOneStepAtATime) {
  const std::vector<Vec3> order = SerpentineGrid(kPaperLevels);
  ASSERT_EQ(order.size(), 216u);
  std::set<std::tuple<double, double, double>> seen;
  for (const Vec3& p : order) seen.insert({p[0], p[1], p[2]});
  EXPECT_EQ(seen.size(), 216u);
  EXPECT_EQ(order.front(), Vec3::Zero());
  for (std::size_t i = 1; i < order.size(); ++i) {
    const Vec3 d = (order[i] - order[i - 1]).cwiseAbs();
    EXPECT_EQ(d.sum(), 40.0) << i;
    EXPECT_EQ(d.maxCoeff(), 40.0) << i;
  }
}

TEST(CollectTest, ParsesLevels) {
  EXPECT_EQ(ParseLevels("0:200:40"), kPaperLevels);
  EXPECT_EQ(ParseLevels("0:100:30"), (std::vector<double>{0, 30, 60, 90}));
  EXPECT_EQ(ParseLevels("0, 50,100"), (std::vector<double>{0, 50, 100}));
  for (const char* bad : {"", "0:200", "0:200:0", "200:0:40", "a:b:c", "0,0", "0,x", "0:1e9:1"}) {
    try {
      ParseLevels(bad);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2) << bad;
      EXPECT_EQ(std::string(e.what()).substr(0, 9), "--levels:") << bad;
    }
  }
  EXPECT_EQ(ElongationLevels(PressureLimits{}, ElongationProtocol{}).size(), 11u);
  EXPECT_EQ(ElongationLevels(PressureLimits{0, 190}, ElongationProtocol{}).back(), 190.0);
}

// Levels computed as MIN + k * STEP are written as the decimal they stand
// for (1.6, not 1.6000000000000014), on vacuum and asymmetric limits too;
// the paper's levels are unchanged.
TEST(CollectTest, ComputedLevelsAreRoundedToANanoKpa) {
  const PressureLimits vacuum{-20, 34};
  EXPECT_EQ(GridLevels(vacuum), (std::vector<double>{-20, -9.2, 1.6, 12.4, 23.2, 34}));
  EXPECT_EQ(GridLevels(vacuum, 4), (std::vector<double>{-20, -2, 16, 34}));
  EXPECT_EQ(ParseLevels("-20:34:10.8"), (std::vector<double>{-20, -9.2, 1.6, 12.4, 23.2, 34}));
  EXPECT_EQ(ParseLevels("0.1:0.5:0.1"), (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5}));
  ElongationProtocol tenth;
  tenth.step_kpa = vacuum.span_kpa() / 10.0;  // as the study's elongation run
  EXPECT_EQ(ElongationLevels(vacuum, tenth),
            (std::vector<double>{-20, -14.6, -9.2, -3.8, 1.6, 7, 12.4, 17.8, 23.2, 28.6, 34}));
  EXPECT_EQ(ElongationLevels(vacuum, ElongationProtocol{}), (std::vector<double>{-20, 0, 20, 34}));
  // The given minimum is never rounded, so the first level stays within the limits.
  const PressureLimits fine{0.1234567891234, 100};
  EXPECT_EQ(GridLevels(fine).front(), fine.min_kpa);
  EXPECT_EQ(ElongationLevels(fine, ElongationProtocol{}).front(), fine.min_kpa);
  EXPECT_EQ(ParseLevels("0.1234567891234:1:0.5").front(), 0.1234567891234);
  // The paper's levels and the 0..200 step 20 elongation run, exactly as before.
  EXPECT_EQ(GridLevels(PressureLimits{}), kPaperLevels);
  std::vector<double> paper_elongation;
  for (int p = 0; p <= 200; p += 20) paper_elongation.push_back(p);
  EXPECT_EQ(ElongationLevels(PressureLimits{}, ElongationProtocol{}), paper_elongation);
}

TEST(CollectTest, ElongationRunLengthensTheBodyTenToFifteenPercent) {
  SimRig rig(RigConfig{}, SimRigOptions{});
  const SampleFile f = CollectElongation(rig, ElongationProtocol{});
  ASSERT_EQ(f.rows.size(), 55u);
  std::map<double, double> z;  // mean z per level
  for (const SampleRow& r : f.rows) {
    EXPECT_EQ(r.pressures_kpa[0], r.pressures_kpa[1]);
    EXPECT_EQ(r.pressures_kpa[0], r.pressures_kpa[2]);
    z[r.pressures_kpa[0]] += r.tip_mm.z() / 5.0;
  }
  const double elongation = (z[200] - z[0]) / 190.0;
  EXPECT_GT(elongation, 0.10);
  EXPECT_LT(elongation, 0.15);
  double prev = 0;
  for (const auto& [p, zp] : z) {
    EXPECT_GT(zp, prev) << p;
    prev = zp;
  }
  EXPECT_EQ(f.comments.front().substr(0, 12), "source: sim ");
}

TEST(CollectTest, GridFileIsReadableAndShowsHysteresis) {
  testing::ScratchDir dir;
  SimRigOptions o;
  o.seed = 5;
  SimRig rig(RigConfig{}, o);
  GridProtocol protocol;
  protocol.repeats = 2;
  const SampleFile f = CollectGrid(rig, protocol);
  ASSERT_EQ(f.rows.size(), 432u);
  WriteSamples(dir / "grid.csv", f);
  const SampleFile back = ReadSamples(dir / "grid.csv");
  ASSERT_EQ(back.rows.size(), 432u);
  ASSERT_TRUE(back.rows[7].measured_kpa.has_value());
  ASSERT_TRUE(back.rows[7].t_s.has_value());
  EXPECT_EQ(back.rows[300].rep, 2);
  EXPECT_GT(*back.rows[431].t_s, *back.rows[430].t_s);
  // Hysteresis in the recorded sensor pressures: approached from below a
  // chamber reads low, from above it reads high.
  double up = 0, down = 0;
  int n_up = 0, n_down = 0;
  for (std::size_t i = 1; i < f.rows.size(); ++i) {
    const double dp = f.rows[i].pressures_kpa[2] - f.rows[i - 1].pressures_kpa[2];
    const double lag = (*f.rows[i].measured_kpa)[2] - f.rows[i].pressures_kpa[2];
    if (dp > 0) up += lag, ++n_up;
    if (dp < 0) down += lag, ++n_down;
  }
  ASSERT_GT(n_up, 50);
  ASSERT_GT(n_down, 50);
  EXPECT_LT(up / n_up, -1.5);
  EXPECT_GT(down / n_down, 1.5);
  // And in the tips: every pass's mean tip differs from the noise-free oracle at
  // the commanded pressures by more than the camera noise would explain.
  double err = 0;
  for (std::size_t i = 0; i < 216; ++i) {
    err += (f.rows[i].tip_mm - rig.EquilibriumTip(f.rows[i].pressures_kpa)).norm() / 216;
  }
  EXPECT_GT(err, 1.0);
}

TEST(CollectTest, SameSeedGivesByteIdenticalFiles) {
  auto run = [](std::uint64_t seed) {
    SimRigOptions o;
    o.seed = seed;
    SimRig rig(RigConfig{}, o);
    GridProtocol protocol;
    protocol.levels_kpa = {0, 100, 200};
    protocol.repeats = 3;
    return FormatSamples(CollectGrid(rig, protocol));
  };
  const std::string a = run(42);
  EXPECT_EQ(a, run(42));
  EXPECT_NE(a, run(43));
}

TEST(CollectTest, RefusesLevelsBeyondTheRigsLimits) {
  SimRigOptions o;
  o.limits = PressureLimits{0, 150};
  SimRig rig(RigConfig{}, o);
  GridProtocol protocol;
  protocol.levels_kpa = {0, 40, 80, 120, 160, 200};
  EXPECT_THROW(CollectGrid(rig, protocol), Error);
  protocol.repeats = 0;
  EXPECT_THROW(CollectGrid(rig, protocol), Error);
  ElongationProtocol e;
  e.step_kpa = 50;
  const SampleFile f = CollectElongation(rig, e);
  EXPECT_EQ(f.rows.back().pressures_kpa, Vec3::Constant(150));
}

TEST(CollectTest, DefaultGridLevelsFollowTheRigsLimits) {
  EXPECT_EQ(GridLevels(PressureLimits{}), (std::vector<double>{0, 40, 80, 120, 160, 200}));
  EXPECT_EQ(GridLevels(PressureLimits{20, 180}, 5), (std::vector<double>{20, 60, 100, 140, 180}));
  EXPECT_THROW(GridLevels(PressureLimits{}, 1), Error);
  for (const PressureLimits limits : {PressureLimits{0, 150}, PressureLimits{20, 180}, PressureLimits{0, 300}}) {
    SimRigOptions o;
    o.limits = limits;
    o.ideal = true;
    SimRig rig(RigConfig{}, o);
    GridProtocol protocol;
    protocol.repeats = 1;
    protocol.level_count = 3;
    const SampleFile f = CollectGrid(rig, protocol);
    ASSERT_EQ(f.rows.size(), 27u) << limits.ToString();
    double lo = 1e9, hi = -1e9;
    for (const auto& r : f.rows) {
      lo = std::min(lo, r.pressures_kpa.minCoeff());
      hi = std::max(hi, r.pressures_kpa.maxCoeff());
    }
    EXPECT_EQ(lo, limits.min_kpa) << limits.ToString();
    EXPECT_EQ(hi, limits.max_kpa) << limits.ToString();
  }
}

}  // namespace
}  // namespace softik
