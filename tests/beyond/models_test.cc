// The model kinds beyond the paper (ensemble, bp-hysteresis), their training,
// and global-search initialisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "beyond/test_rig.h"
#include "core/dataset.h"
#include "core/error.h"
#include "hw/hysteresis.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "models/model_file.h"
#include "solvers/global_init.h"
#include "solvers/train_beyond.h"
#include "solvers/train_bp.h"
#include "studies/drive.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::KnownTip;
using testing::TestRig;

Pairs GridPairs(const std::vector<double>& levels) {
  Pairs p;
  for (double a : levels) {
    for (double b : levels) {
      for (double c : levels) {
        p.pressures_kpa.push_back(Vec3(a, b, c));
        p.tips_mm.push_back(KnownTip(Vec3(a, b, c)));
        p.repetitions.push_back(1);
      }
    }
  }
  return p;
}

TrainerOptions FastLm(int hidden, int iterations = 150) {
  TrainerOptions o;
  o.hidden = hidden;
  o.max_iterations = iterations;
  o.goal_mse = 0.0;
  o.seed = 3;
  return o;
}

// A network whose output is the constant `p_kpa` (all weights zero).
BpNetwork ConstantNetwork(const Vec3& p_kpa) {
  Standardisation out;
  out.mean = p_kpa;
  return BpNetwork(1, Standardisation{}, out);
}

std::vector<Vec3> LoopTargets(int n) {
  std::vector<Vec3> t;
  for (int k = 0; k < n; ++k) {
    const double s = 2 * std::numbers::pi * k / n;
    Vec3 p;
    for (int i = 0; i < 3; ++i) p[i] = 100.0 + 45.0 * std::cos(s + 2 * std::numbers::pi * i / 3);
    t.push_back(KnownTip(p));
  }
  return t;
}

double MeanError(const std::vector<RunRow>& run) {
  double s = 0.0;
  for (const auto& r : run) s += r.error_mm;
  return s / run.size();
}

// `file` in `dir` with its member `key` renamed is refused by LoadModel with
// an input Error naming the file.
void ExpectRefusedWithout(const testing::ScratchDir& dir, const std::string& file, const std::string& key) {
  std::string text = testing::ReadText(dir / file);
  const std::string quoted = "\"" + key + "\"";
  ASSERT_NE(text.find(quoted), std::string::npos) << key;
  text.replace(text.find(quoted), quoted.size(), "\"" + std::string(key.size(), 'x') + "\"");
  testing::WriteText(dir / "bad.json", text);
  try {
    LoadModel(dir / "bad.json");
    ADD_FAILURE() << "a " << file << " without '" << key << "' loaded";
  } catch (const Error& err) {
    EXPECT_EQ(err.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(err.what()).find("bad.json"), std::string::npos) << err.what();
  }
}

TEST(HysteresisModel, PredictRawFromUsesHistory) {
  const HysteresisModel m(ConstantNetwork(Vec3(100, 80, 60)), Vec3(3, 3, 3), 1.0, PressureLimits{});
  const Vec3 t(0, 0, 210);
  // No history: coming from vented, so every chamber rises.
  EXPECT_NEAR((m.Predict(t).pressures_kpa - Vec3(103, 83, 63)).norm(), 0.0, 1e-6);
  const std::vector<Prediction> path = m.PredictPath({t, t});
  EXPECT_NEAR((path[0].pressures_kpa - Vec3(103, 83, 63)).norm(), 0.0, 1e-6);
  // From above: every chamber falls, the offset changes sign.
  const double down = 3.0 * std::tanh(-3.0);
  EXPECT_NEAR((path[1].pressures_kpa - Vec3(100 + down, 80 + down, 60 + down)).norm(), 0.0, 1e-9);
  EXPECT_EQ(m.kind(), "bp-hysteresis");
  EXPECT_THROW(HysteresisModel(ConstantNetwork(Vec3::Zero()), Vec3::Zero(), 0.0, PressureLimits{}),
               Error);
}

TEST(HysteresisModel, WithHistoryKeepsTheLastDifferentCommand) {
  SampleFile f;
  for (const Vec3& p : {Vec3(0, 40, 0), Vec3(40, 40, 0), Vec3(40, 40, 0), Vec3(0, 80, 0)}) {
    SampleRow r;
    r.pressures_kpa = p;
    f.rows.push_back(r);
  }
  const auto h = WithHistory(f, PressureLimits{});
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0].previous_kpa, Vec3(0, 0, 0));
  EXPECT_EQ(h[1].previous_kpa, Vec3(0, 0, 0));
  EXPECT_EQ(h[2].previous_kpa, Vec3(0, 0, 0));  // a repetition keeps the move before it
  EXPECT_EQ(h[3].previous_kpa, Vec3(40, 40, 0));
}

TEST(HysteresisModel, LearnsThePlayAndBeatsThePlainNetworkAlongAPath) {
  const double play_kpa = 4.0;
  TestRig rig(play_kpa);
  // Excitation: a seeded random walk with steps of both signs and many sizes.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SampleFile file;
  Vec3 p = Vec3::Constant(100.0);
  for (int n = 0; n < 300; ++n) {
    for (int i = 0; i < 3; ++i) {
      const double step = std::copysign(std::pow(30.0, std::abs(u(rng))), u(rng));
      p[i] = std::clamp(p[i] + step, 20.0, 180.0);
    }
    rig.SetPressures(p);
    SampleRow r;
    r.pressures_kpa = p;
    r.tip_mm = rig.MeasureTip();
    file.rows.push_back(r);
  }
  HysteresisSummary hs;
  const auto model =
      TrainHysteresisModel(WithHistory(file, PressureLimits{}), HysteresisOptions{}, FastLm(6),
                           PressureLimits{}, &hs);
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(hs.offset_kpa[i], 0.6 * play_kpa);
    EXPECT_LT(hs.offset_kpa[i], 1.4 * play_kpa);
  }
  EXPECT_LT(hs.residual_rms_kpa, hs.plain_rms_kpa);

  const auto plain = TrainBpInverse(AverageRepetitions(file), FastLm(6), PressureLimits{}, nullptr);
  const std::vector<Vec3> path = LoopTargets(40);
  TestRig a(play_kpa), b(play_kpa);
  const double e_h = MeanError(Drive(*model, a, path, DriveOptions{}));
  const double e_p = MeanError(Drive(*plain, b, path, DriveOptions{}));
  EXPECT_LT(e_h, 0.7 * e_p) << "hysteresis " << e_h << " mm, plain " << e_p << " mm";
}

// A seeded random walk of commands within [20, 180] kPa, steps of both signs
// and sizes from 1 to 30 kPa.
std::vector<Vec3> RandomWalk(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> out;
  Vec3 p = Vec3::Constant(100.0);
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) p[i] = std::clamp(p[i] + std::copysign(std::pow(30.0, std::abs(u(rng))), u(rng)), 20.0, 180.0);
    out.push_back(p);
  }
  return out;
}

TEST(PlayOperators, InvertGivesTheCommandThatRealisesTheTargetFromAnyState) {
  PlayOperators play;
  play.widths_kpa = {0.0, 1.0, 3.0, 6.0};
  play.weights = {std::vector<double>{0.5, 0.2, 0.2, 0.1}, std::vector<double>{0.0, 0.0, 1.0, 0.0},
                  std::vector<double>{0.1, 0.3, 0.0, 0.55}};
  play.intercept_kpa = Vec3(0.5, -1.0, 2.0);
  std::string why;
  ASSERT_TRUE(play.IsValid(&why)) << why;
  PlayOperators::State state = play.Rest(0.0);
  const std::vector<Vec3> walk = RandomWalk(200, 5);
  for (std::size_t k = 0; k < walk.size(); ++k) {
    // A target the operators can realise from here: what some command gives.
    PlayOperators::State probe = state;
    const Vec3 target = play.Apply(walk[(k * 7 + 3) % walk.size()], &probe);
    const Vec3 x = play.Invert(target, state, -50.0, 250.0);
    probe = state;
    EXPECT_NEAR((play.Apply(x, &probe) - target).norm(), 0.0, 1e-9) << "step " << k;
    play.Apply(walk[k], &state);
  }
  // Beyond what the range realises: the nearer end.
  EXPECT_EQ(play.Invert(Vec3::Constant(1e4), state, 0.0, 200.0), Vec3::Constant(200.0));
  EXPECT_EQ(play.Invert(Vec3::Constant(-1e4), state, 0.0, 200.0), Vec3::Constant(0.0));
  // Refused: a negative weight, a weight count that does not match the widths.
  PlayOperators bad = play;
  bad.weights[1][2] = -0.1;
  EXPECT_FALSE(bad.IsValid(&why));
  bad = play;
  bad.weights[0].pop_back();
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THROW(HysteresisModel(ConstantNetwork(Vec3::Zero()), bad, PressureLimits{}), Error);
}

// Rows commanded along `walk`, measured through each chamber's valve.
SampleFile ThroughValves(const std::vector<Vec3>& walk, std::array<PlayHysteresis, 3> valves) {
  SampleFile file;
  for (const Vec3& p : walk) {
    SampleRow r;
    r.pressures_kpa = p;
    r.tip_mm = KnownTip(p);
    r.measured_kpa = Vec3(valves[0].Apply(p[0]), valves[1].Apply(p[1]), valves[2].Apply(p[2]));
    file.rows.push_back(r);
  }
  return file;
}

TEST(PlayOperators, TheFitReproducesEachValveOnARunItDidNotSee) {
  // Chamber 1: widths on the fit's grid; 2: one width between grid points; 3: no play.
  const std::array<PlayHysteresis, 3> valves = {PlayHysteresis({1.0, 2.0, 4.0}, {0.3, 0.4, 0.3}, 0.0),
                                                PlayHysteresis({2.5}, {1.0}, 0.0),
                                                PlayHysteresis({}, {}, 0.0)};
  const SampleFile fit = ThroughValves(RandomWalk(400, 1), valves);
  double rms = 0.0, plain = 0.0;
  const PlayOperators play = FitPlayOperators(fit, std::vector<bool>(fit.rows.size(), true), PressureLimits{}, &rms, &plain);
  EXPECT_LT(rms, 0.1 * plain) << rms << " kPa left of " << plain;
  const SampleFile check = ThroughValves(RandomWalk(300, 2), valves);
  PlayOperators::State state = play.Rest(PressureLimits{}.safe_kpa());
  Vec3 worst = Vec3::Zero(), worst_plain = Vec3::Zero();
  for (const SampleRow& r : check.rows) {
    const Vec3 y = play.Apply(r.pressures_kpa, &state);
    worst = worst.cwiseMax((y - *r.measured_kpa).cwiseAbs());
    worst_plain = worst_plain.cwiseMax((r.pressures_kpa - *r.measured_kpa).cwiseAbs());
  }
  EXPECT_LT(worst[0], 1e-3);  // exactly representable
  EXPECT_LT(worst[1], 0.2 * worst_plain[1]) << worst[1] << " of " << worst_plain[1];
  EXPECT_LT(worst[2], 1e-3);
  // Rows not used still move the operators: fitting half the rows gives the same model.
  std::vector<bool> half(fit.rows.size());
  for (std::size_t n = 0; n < half.size(); ++n) half[n] = n % 2 == 0;
  const PlayOperators p2 = FitPlayOperators(fit, half, PressureLimits{}, nullptr, nullptr);
  for (std::size_t j = 0; j < play.widths_kpa.size(); ++j) EXPECT_NEAR(p2.weights[0][j], play.weights[0][j], 1e-3);
  SampleFile unmeasured = fit;
  unmeasured.rows[7].measured_kpa.reset();
  EXPECT_THROW(FitPlayOperators(unmeasured, half, PressureLimits{}, nullptr, nullptr), Error);
}

TEST(HysteresisModel, ThePlayFormDrivesCloserThanThePlainNetworkAndRoundTrips) {
  const double play_kpa = 4.0;
  TestRig rig(play_kpa);
  SampleFile file;
  for (const Vec3& p : RandomWalk(300, 11)) {
    rig.SetPressures(p);
    SampleRow r;
    r.pressures_kpa = p;
    r.measured_kpa = rig.ReadPressures();
    r.tip_mm = rig.MeasureTip();
    file.rows.push_back(r);
  }
  PlayHysteresisSummary s;
  const auto model = TrainPlayHysteresisModel(file, std::vector<bool>(file.rows.size(), true), FastLm(6),
                                              PressureLimits{}, &s);
  ASSERT_NE(model->play(), nullptr);
  EXPECT_LT(s.play_rms_kpa, 0.1 * s.plain_rms_kpa);
  const auto plain = TrainBpInverse(AverageRepetitions(file), FastLm(6), PressureLimits{}, nullptr);
  const std::vector<Vec3> path = LoopTargets(40);
  TestRig a(play_kpa), b(play_kpa);
  const double e_h = MeanError(Drive(*model, a, path, DriveOptions{}));
  const double e_p = MeanError(Drive(*plain, b, path, DriveOptions{}));
  EXPECT_LT(e_h, 0.5 * e_p) << "play form " << e_h << " mm, plain " << e_p << " mm";
  for (const Vec3& c : a.commands()) EXPECT_TRUE(PressureLimits{}.Contains(c));

  testing::ScratchDir dir;
  SaveModel(dir / "p.json", *model, Provenance{});
  const LoadedModel back = LoadModel(dir / "p.json");
  const auto x = model->PredictPath(path), y = back.model->PredictPath(path);
  for (std::size_t i = 0; i < path.size(); ++i) EXPECT_EQ(x[i].pressures_kpa, y[i].pressures_kpa);
  ExpectRefusedWithout(dir, "p.json", "widths_kpa");
}

TEST(Ensemble, UncertaintyGrowsOffTheTrainingData) {
  const Pairs train = GridPairs({0, 50, 100, 150, 200});
  EnsembleSummary s;
  EnsembleOptions eo;
  eo.members = 4;
  const auto e = TrainEnsemble(train, eo, FastLm(5, 80), PressureLimits{}, &s);
  EXPECT_EQ(e->members().size(), 4u);
  EXPECT_GT(s.flag_threshold_kpa, 0.0);
  double near = 0.0;
  for (const Vec3& t : train.tips_mm) {
    const EnsemblePrediction u = e->PredictWithUncertainty(t);
    EXPECT_FALSE(u.high_uncertainty);
    near += u.uncertainty_kpa.maxCoeff();
  }
  near /= train.size();
  const std::vector<Vec3> far = {Vec3(120, 0, 200), Vec3(-90, -90, 240), Vec3(0, 0, 320)};
  for (const Vec3& t : far) {
    const EnsemblePrediction u = e->PredictWithUncertainty(t);
    EXPECT_TRUE(u.high_uncertainty) << t.transpose();
    EXPECT_GT(u.uncertainty_kpa.maxCoeff(), 3.0 * near);
    EXPECT_TRUE(PressureLimits{}.Contains(u.prediction.pressures_kpa));
  }
  // Deterministic in the seed.
  const auto again = TrainEnsemble(train, eo, FastLm(5, 80), PressureLimits{}, nullptr);
  EXPECT_EQ(again->members()[2].parameters(), e->members()[2].parameters());
}

// RMS over `pairs` and chambers of the network's pressures against the pairs', kPa.
double RmsKpa(const BpNetwork& net, const Pairs& pairs) {
  double ss = 0.0;
  for (std::size_t n = 0; n < pairs.size(); ++n) {
    ss += (net.Evaluate(pairs.tips_mm[n]) - pairs.pressures_kpa[n]).squaredNorm();
  }
  return std::sqrt(ss / (3.0 * static_cast<double>(pairs.size())));
}

double RmsKpa(const EnsembleModel& e, const Pairs& pairs) {
  double ss = 0.0;
  for (std::size_t n = 0; n < pairs.size(); ++n) {
    ss += (e.Predict(pairs.tips_mm[n]).pressures_kpa - pairs.pressures_kpa[n]).squaredNorm();
  }
  return std::sqrt(ss / (3.0 * static_cast<double>(pairs.size())));
}

// By default every member trains on every pair; the members differ by their
// initialisations (bench/ensemble-vs-bp). A bootstrap member leaves about
// 37 % of the distinct pairs out, and misses them. On the 4^3 grid of
// KnownTip, for seeds 1-5 (3-8-3, decay 1e-4, 100 LM iterations), the worst
// member's RMS on the training pairs was 0.62-0.69x the bootstrap
// ensemble's, and between the grid's levels 0.65-0.85x; the ensembles'
// means between the levels were 0.91-1.09x the bootstrap one's. The bounds
// below leave room for other platforms' rounding, and a default that went
// back to bootstrap samples (a ratio of 1) fails the first two.
TEST(Ensemble, EveryMemberTrainsOnEveryPairByDefault) {
  EXPECT_FALSE(EnsembleOptions{}.bootstrap);
  const Pairs train = GridPairs({0, 200.0 / 3, 400.0 / 3, 200});
  const Pairs between = GridPairs({100.0 / 3, 100, 500.0 / 3});
  EnsembleOptions boot;
  boot.bootstrap = true;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    TrainerOptions o = FastLm(8, 100);
    o.seed = seed;
    o.input_decay = 1e-4;
    const auto e = TrainEnsemble(train, EnsembleOptions{}, o, PressureLimits{}, nullptr);
    const auto b = TrainEnsemble(train, boot, o, PressureLimits{}, nullptr);
    double fit = 0.0, fit_boot = 0.0, mid = 0.0, mid_boot = 0.0;
    for (std::size_t k = 0; k < e->members().size(); ++k) {
      fit = std::max(fit, RmsKpa(e->members()[k], train));
      fit_boot = std::max(fit_boot, RmsKpa(b->members()[k], train));
      mid = std::max(mid, RmsKpa(e->members()[k], between));
      mid_boot = std::max(mid_boot, RmsKpa(b->members()[k], between));
    }
    EXPECT_LE(fit, 0.8 * fit_boot);
    EXPECT_LE(mid, 0.95 * mid_boot);
    EXPECT_LE(RmsKpa(*e, between), 1.15 * RmsKpa(*b, between));
    // The members differ: the spread is not zero where the data are.
    EXPECT_GT(e->flag_threshold_kpa(), 0.0);
  }
}

TEST(Ensemble, PredictionsFileHasUncertaintyAndFlag) {
  const Pairs train = GridPairs({0, 100, 200});
  EnsembleOptions eo;
  eo.members = 3;
  const auto e = TrainEnsemble(train, eo, FastLm(3, 40), PressureLimits{}, nullptr);
  testing::ScratchDir dir;
  std::vector<Target> targets(2);
  targets[0].tip_mm = train.tips_mm[5];
  targets[1].tip_mm = Vec3(0, 0, 400);
  WriteEnsemblePredictions(dir / "p.csv", *e, targets, {"test"});
  const std::vector<PredictionRow> rows = ReadPredictions(dir / "p.csv");  // DATA.md reader
  ASSERT_EQ(rows.size(), 2u);
  const std::string text = testing::ReadText(dir / "p.csv");
  EXPECT_NE(text.find("uncertainty_kpa,flag"), std::string::npos);
  EXPECT_NE(text.find("high-uncertainty"), std::string::npos);
}

TEST(BeyondModels, FilesRoundTrip) {
  testing::ScratchDir dir;
  const Pairs train = GridPairs({0, 100, 200});
  EnsembleOptions eo;
  eo.members = 2;
  const auto e = TrainEnsemble(train, eo, FastLm(3, 30), PressureLimits{0, 210}, nullptr);
  SaveModel(dir / "e.json", *e, Provenance{});
  const LoadedModel le = LoadModel(dir / "e.json");
  EXPECT_EQ(le.model->kind(), "ensemble");
  EXPECT_EQ(le.model->name(), e->name());
  const auto* e2 = dynamic_cast<const EnsembleModel*>(le.model.get());
  ASSERT_NE(e2, nullptr);
  EXPECT_EQ(e2->flag_threshold_kpa(), e->flag_threshold_kpa());
  EXPECT_EQ(e2->limits().max_kpa, 210.0);

  const HysteresisModel h(TrainBpNetwork(train.tips_mm, train.pressures_kpa, FastLm(3, 30), nullptr),
                          Vec3(1.5, -0.5, 2.0), 2.0, PressureLimits{});
  SaveModel(dir / "h.json", h, Provenance{});
  const LoadedModel lh = LoadModel(dir / "h.json");
  EXPECT_EQ(lh.model->kind(), "bp-hysteresis");
  const std::vector<Vec3> tips = {train.tips_mm[3], train.tips_mm[20], Vec3(5, -5, 215)};
  const auto a = h.PredictPath(tips), b = lh.model->PredictPath(tips);
  const auto c = e->PredictPath(tips), d = le.model->PredictPath(tips);
  for (std::size_t i = 0; i < tips.size(); ++i) {
    EXPECT_EQ(a[i].pressures_kpa, b[i].pressures_kpa);
    EXPECT_EQ(c[i].pressures_kpa, d[i].pressures_kpa);
  }
  // A malformed body is refused with an input Error naming the file.
  ExpectRefusedWithout(dir, "h.json", "delta_kpa");
}

TEST(GlobalInit, SearchThenLmReachesALoss) {
  const Pairs train = GridPairs({0, 66, 133, 200});
  GlobalInitOptions g;
  g.max_evaluations = 400;
  GlobalInitSummary s;
  const BpNetwork net = TrainBpGlobal(train.tips_mm, train.pressures_kpa, g, FastLm(4, 100), &s);
  EXPECT_EQ(s.evaluations, 401);  // the start, then the budget
  EXPECT_TRUE(std::isfinite(s.global_mse));
  EXPECT_LT(s.refine.final_mse, 0.01);
  EXPECT_LE(s.refine.final_mse, s.global_mse);
  EXPECT_LT(StandardisedMse(net, train.tips_mm, train.pressures_kpa), 0.01);
  for (const char* a : {"crs2", "isres"}) {
    g.algorithm = a;
    GlobalInitSummary sa;
    TrainBpGlobal(train.tips_mm, train.pressures_kpa, g, FastLm(3, 50), &sa);
    EXPECT_LT(sa.refine.final_mse, sa.global_mse) << a;
  }
  g.algorithm = "genetic";
  std::string why;
  EXPECT_FALSE(g.IsValid(&why));
  EXPECT_THROW(TrainBpGlobal(train.tips_mm, train.pressures_kpa, g, FastLm(3), nullptr), Error);
}

TEST(GlobalInit, ComparisonReportsBothMethods) {
  const Pairs all = GridPairs({0, 50, 100, 150, 200});
  Pairs fit, val;
  for (std::size_t i = 0; i < all.size(); ++i) {
    Pairs& dst = i % 5 == 0 ? val : fit;
    dst.pressures_kpa.push_back(all.pressures_kpa[i]);
    dst.tips_mm.push_back(all.tips_mm[i]);
    dst.repetitions.push_back(1);
  }
  InitComparisonOptions o;
  o.from = 2;
  o.to = 3;
  o.lm_restarts = 2;
  o.lm = FastLm(2, 30);
  o.global.max_evaluations = 300;
  const InitComparison c = CompareInitialisation(fit, val, o, PressureLimits{});
  ASSERT_EQ(c.multistart.size(), 2u);
  ASSERT_EQ(c.global.size(), 2u);
  EXPECT_EQ(c.global[1].hidden, 3);
  EXPECT_TRUE(std::isfinite(c.best_r2));
  EXPECT_GT(c.best_r2, 0.5);
  EXPECT_DOUBLE_EQ(c.best_r2, std::max(c.multistart_best_r2, c.global_best_r2));
  // At least one method reaches the best R^2 by construction.
  EXPECT_TRUE(std::isfinite(c.multistart_seconds_to_target) ||
              std::isfinite(c.global_seconds_to_target));
  EXPECT_GE(c.multistart[1].cumulative_seconds, c.multistart[0].cumulative_seconds);
  o.lm_restarts = 1;
  EXPECT_THROW(CompareInitialisation(fit, val, o, PressureLimits{}), Error);
}

}  // namespace
}  // namespace softik
