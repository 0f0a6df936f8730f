// SurrogateRig, the offline rig of a study on recorded data, on samples from
// a known actuator: a smooth tip map behind one play operator per chamber
// (4 kPa valve hysteresis) and Gaussian camera noise. The surrogate must
// recover the tip map, the hysteresis and the noise, refuse data that cannot
// determine it, and fit the same for any thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "studies/surrogate_rig.h"

namespace softik {
namespace {

constexpr double kPlayKpa = 4.0;   // the known valves' half-width
constexpr double kNoiseMm = 0.4;   // the known camera's sd per axis

// The known actuator's tip for realised pressures, mm: smooth and
// nonlinear, 15-20 mm of travel over 0-200 kPa.
Vec3 KnownTip(const Vec3& m) {
  const double a = m[0] / 200.0, b = m[1] / 200.0, c = m[2] / 200.0;
  return Vec3(14.0 * (a - 0.5 * (b + c)) * (1.0 - 0.2 * (a + b + c)), 12.0 * (b - c) * (1.0 - 0.15 * a),
              120.0 + 6.0 * (a + b + c) - 3.0 * (a * a + b * b + c * c));
}

struct Options {
  bool sensed = true;   // write m1..m3
  bool rep = true;      // write rep
  double play_kpa = kPlayKpa;
  double noise_mm = kNoiseMm;
  int repeats = 3;
  std::vector<double> p1_levels = {0, 40, 80, 120, 160, 200};
};

// A 6x6x6 grid collected `repeats` times, p3 fastest, vented between passes.
SampleFile Collect(const Options& o, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<double> levels = {0, 40, 80, 120, 160, 200};
  SampleFile f;
  f.path = "rig7.csv";
  double t = 0.0;
  for (int rep = 1; rep <= o.repeats; ++rep) {
    Vec3 z = Vec3::Zero();  // each chamber's play operator, vented
    for (double a : o.p1_levels) {
      for (double b : levels) {
        for (double c : levels) {
          SampleRow r;
          r.pressures_kpa = Vec3(a, b, c);
          for (int i = 0; i < 3; ++i)
            z[i] = std::max(r.pressures_kpa[i] - o.play_kpa, std::min(r.pressures_kpa[i] + o.play_kpa, z[i]));
          r.tip_mm = KnownTip(z);
          for (int k = 0; k < 3; ++k) r.tip_mm[k] += o.noise_mm * noise(rng);
          if (o.rep) r.rep = rep;
          if (o.sensed) r.measured_kpa = z;
          r.t_s = t += 2.0;
          f.rows.push_back(r);
          f.lines.push_back(static_cast<int>(f.rows.size()) + 1);
        }
      }
    }
  }
  return f;
}

std::vector<bool> RowsOfReps(const SampleFile& f, std::initializer_list<long> reps) {
  std::vector<bool> use(f.rows.size());
  for (std::size_t n = 0; n < f.rows.size(); ++n)
    use[n] = f.rows[n].rep && std::find(reps.begin(), reps.end(), *f.rows[n].rep) != reps.end();
  return use;
}

const PressureLimits kLimits{0.0, 200.0};

TEST(SurrogateRig, RecoversTheTipMapTheHysteresisAndTheNoise) {
  const SampleFile f = Collect(Options{});
  const auto rig = SurrogateRig::Fit(f, RowsOfReps(f, {1, 2}), kLimits, SurrogateOptions{});
  const SurrogateFit& fit = rig->fit();
  EXPECT_EQ(fit.form, "play + spline");
  EXPECT_EQ(fit.rows, 432u);
  // The operators explain the sensed pressures: the 4 kPa play leaves about
  // 4 kPa RMS between sensed and commanded, the operators well under 1.
  EXPECT_GT(fit.plain_rms_kpa, 2.0);
  EXPECT_LT(fit.play_rms_kpa, 0.5);
  // The noise from the repetitions: 216 commands x 1 degree of freedom puts
  // the sd estimate's own error near 5 %; 15 % is three of those.
  EXPECT_EQ(fit.noise_points, 216u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(fit.noise_sd_mm[k], kNoiseMm, 0.15 * kNoiseMm) << k;

  // The held-out third pass: its tips differ from the surrogate's by the
  // camera's noise (sqrt(3) sd in 3D) and little else.
  const SurrogateAccuracy held = SurrogateAccuracyOn(*rig, f, RowsOfReps(f, {3}));
  EXPECT_EQ(held.rows, 216u);
  const double noise_rms = std::sqrt(3.0) * kNoiseMm;
  EXPECT_LT(held.rms_mm, 1.15 * noise_rms);
  EXPECT_GT(held.rms_mm, 0.85 * noise_rms);

  // Noise-free, the surrogate is the known actuator along a path with
  // reversals, hysteresis included, closer than one measurement's noise
  // per axis (the spline smooths 432 noisy tips; 0.1-0.3 mm here).
  rig->Vent();
  const std::vector<Vec3> path = {{100, 100, 100}, {150, 20, 60}, {90, 140, 30}, {100, 100, 100}};
  Vec3 z = Vec3::Zero();
  double worst = 0.0;
  for (const Vec3& p : path) {
    rig->SetPressures(p);
    for (int i = 0; i < 3; ++i) z[i] = std::max(p[i] - kPlayKpa, std::min(p[i] + kPlayKpa, z[i]));
    worst = std::max(worst, (*rig->TrueTip() - KnownTip(z)).norm());
  }
  EXPECT_LT(worst, kNoiseMm);
  // SteadyTip: operators settled at the command, no history.
  EXPECT_LT((rig->SteadyTip(Vec3(60, 120, 180)) - KnownTip(Vec3(60, 120, 180))).norm(), kNoiseMm);
}

TEST(SurrogateRig, MeasureTipAddsTheRepetitionsNoiseFromItsSeed) {
  const SampleFile f = Collect(Options{});
  SurrogateOptions o;
  o.seed = 3;
  const auto rig = SurrogateRig::Fit(f, RowsOfReps(f, {1, 2, 3}), kLimits, o);
  rig->SetPressures(Vec3(80, 40, 120));
  const Vec3 truth = *rig->TrueTip();
  Vec3 ss = Vec3::Zero();
  const int n = 4000;
  std::vector<Vec3> draws;
  for (int i = 0; i < n; ++i) {
    draws.push_back(rig->MeasureTip());
    ss += (draws.back() - truth).cwiseAbs2();
  }
  // 4000 draws: the sample sd within about 1.1 % (1 sd); 5 % is well outside chance.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::sqrt(ss[k] / n), rig->fit().noise_sd_mm[k], 0.05 * kNoiseMm) << k;
  // The same seed repeats the stream; another seed does not.
  const auto again = SurrogateRig::Fit(f, RowsOfReps(f, {1, 2, 3}), kLimits, o);
  o.seed = 4;
  const auto other = SurrogateRig::Fit(f, RowsOfReps(f, {1, 2, 3}), kLimits, o);
  again->SetPressures(Vec3(80, 40, 120));
  other->SetPressures(Vec3(80, 40, 120));
  EXPECT_EQ(again->MeasureTip(), draws.front());
  EXPECT_NE(other->MeasureTip(), draws.front());
  EXPECT_NE(rig->Describe().find("offline surrogate (play + spline)"), std::string::npos) << rig->Describe();
}

TEST(SurrogateRig, WithoutSensedPressuresOrRepsASplineWithoutNoise) {
  Options o;
  o.sensed = false;
  o.rep = false;
  o.play_kpa = 0.0;
  o.noise_mm = 0.0;
  o.repeats = 1;
  const SampleFile f = Collect(o);
  const auto rig = SurrogateRig::Fit(f, std::vector<bool>(f.rows.size(), true), kLimits, SurrogateOptions{});
  EXPECT_EQ(rig->fit().form, "spline");
  EXPECT_EQ(rig->fit().noise_points, 0u);
  EXPECT_EQ(rig->fit().noise_sd_mm, Vec3::Zero());
  rig->SetPressures(Vec3(70, 130, 10));
  EXPECT_EQ(rig->MeasureTip(), *rig->TrueTip());
  // Between the grid's points, the smooth map within 0.1 mm.
  EXPECT_LT((*rig->TrueTip() - KnownTip(Vec3(70, 130, 10))).norm(), 0.1);
  EXPECT_EQ(rig->ReadPressures(), Vec3(70, 130, 10));
}

TEST(SurrogateRig, SameFitForAnyThreadCount) {
  const SampleFile f = Collect(Options{});
  const std::vector<bool> use = RowsOfReps(f, {1, 3});
  SurrogateOptions one, two;
  two.threads = 2;
  const auto a = SurrogateRig::Fit(f, use, kLimits, one);
  const auto b = SurrogateRig::Fit(f, use, kLimits, two);
  EXPECT_EQ(a->Describe(), b->Describe());
  EXPECT_EQ(a->fit().smoothing, b->fit().smoothing);
  EXPECT_EQ(a->RowTips(f), b->RowTips(f));
}

TEST(SurrogateRig, RefusesRowsThatCannotDetermineItNamingTheFile) {
  Options o;
  o.p1_levels = {80};
  const SampleFile f = Collect(o);
  try {
    SurrogateRig::Fit(f, std::vector<bool>(f.rows.size(), true), kLimits, SurrogateOptions{});
    FAIL() << "a single p1 level was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("rig7.csv"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SurrogateRig::Fit(f, std::vector<bool>(3, true), kLimits, SurrogateOptions{}), Error);
}

}  // namespace
}  // namespace softik
