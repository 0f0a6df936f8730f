#include "studies/sweep.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "studies/bp_training.h"
#include "study_test_util.h"

namespace softik {
namespace {

TEST(Sweep, DerivedSeedsDifferAndRepeat) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 1000; ++i) seen.insert(DeriveSeed(7, i));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(DeriveSeed(7, 3), DeriveSeed(7, 3));
  EXPECT_NE(DeriveSeed(7, 3), DeriveSeed(8, 3));
}

TEST(Sweep, ValidationRowsComeFromTheTrainingRowsOnly) {
  const Pairs pairs = testing::AnalyticalGridPairs();
  const SweepData d = MakeSweepData(pairs, SplitKind::kPaper, 0.2, 5, {});
  const Split s = MakeSplit(pairs, SplitKind::kPaper);
  EXPECT_EQ(d.fit.size() + d.validation.size(), s.train.size());
  EXPECT_EQ(d.test.size(), s.test.size());
  EXPECT_EQ(d.validation.size(), 22u);  // 20 % of 108
  std::set<std::vector<double>> train_p, test_p;
  for (std::size_t i : s.train) {
    const Vec3& p = pairs.pressures_kpa[i];
    train_p.insert({p[0], p[1], p[2]});
  }
  for (std::size_t i : s.test) {
    const Vec3& p = pairs.pressures_kpa[i];
    test_p.insert({p[0], p[1], p[2]});
  }
  std::set<std::vector<double>> fit_p;
  for (const Vec3& p : d.fit.pressures_kpa) fit_p.insert({p[0], p[1], p[2]});
  for (const Vec3& p : d.validation.pressures_kpa) {
    EXPECT_TRUE(train_p.count({p[0], p[1], p[2]}));
    EXPECT_FALSE(test_p.count({p[0], p[1], p[2]}));
    EXPECT_FALSE(fit_p.count({p[0], p[1], p[2]}));
  }
  // Seeded: the same seed draws the same rows, another seed others.
  const SweepData again = MakeSweepData(pairs, SplitKind::kPaper, 0.2, 5, {});
  EXPECT_EQ(again.validation.pressures_kpa, d.validation.pressures_kpa);
  const SweepData other = MakeSweepData(pairs, SplitKind::kPaper, 0.2, 6, {});
  EXPECT_NE(other.validation.pressures_kpa, d.validation.pressures_kpa);
  EXPECT_THROW(MakeSweepData(pairs, SplitKind::kPaper, 0.9, 5, {}), Error);
}

TEST(Sweep, SpecsEnumerateEverySetting) {
  HiddenSweepOptions h;
  h.from = 3;
  h.to = 5;
  h.repeats = 2;
  const auto specs = HiddenSweepSpecs(h, 1);
  ASSERT_EQ(specs.size(), 3u * 2u * 2u);
  EXPECT_EQ(specs[0].hidden, 3);
  EXPECT_EQ(specs[0].trainer, "lm");
  EXPECT_EQ(specs[2].trainer, "gd");
  EXPECT_EQ(specs.back().hidden, 5);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(specs[i].index, i);
    EXPECT_EQ(specs[i].seed, DeriveSeed(1, i));
  }
  LrSweepOptions l;
  l.lrs = {0.01, 0.1};
  const auto lr = LrSweepSpecs(l, 1);
  ASSERT_EQ(lr.size(), 3u);  // gd x 2 learning rates, lm once
  EXPECT_EQ(lr[2].trainer, "lm");
  h.trainers = {"adam"};
  EXPECT_THROW(HiddenSweepSpecs(h, 1), Error);
  l.lrs = {-1};
  EXPECT_THROW(LrSweepSpecs(l, 1), Error);
}

TEST(Sweep, Summarise) {
  const Summary5 s = Summarise({5, 1, 4, 2, 3, std::nan("")});
  EXPECT_EQ(s.n, 5);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.q1, 2);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.q3, 4);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(Summarise({1, 2}).median, 1.5);
  EXPECT_EQ(Summarise({}).n, 0);
}

SweepRunResult Fake(const std::string& trainer, int hidden, double val_r2, double test_r2,
                    std::size_t index) {
  SweepRunResult r;
  r.spec.trainer = trainer;
  r.spec.hidden = hidden;
  r.spec.index = index;
  r.validation.r2 = val_r2;
  r.test.r2 = test_r2;
  return r;
}

TEST(Sweep, ChoiceUsesValidationNeverTest) {
  std::vector<SweepRunResult> rs = {
      Fake("lm", 3, 0.90, 0.99, 0), Fake("lm", 3, 0.91, 0.99, 1),
      Fake("lm", 5, 0.95, 0.50, 2), Fake("lm", 5, 0.97, 0.40, 3),
      Fake("gd", 5, 0.80, 1.00, 4), Fake("gd", 5, 0.85, 1.00, 5),
  };
  const HiddenChoice c = ChooseHidden(rs);
  EXPECT_EQ(c.trainer, "lm");
  EXPECT_EQ(c.hidden, 5);
  EXPECT_EQ(c.run, 3u);
  EXPECT_DOUBLE_EQ(c.median_validation_r2, 0.96);
  for (auto& r : rs) r.test.r2 = -r.test.r2;  // whatever the test rows say
  EXPECT_EQ(ChooseHidden(rs).run, 3u);
}

TEST(Sweep, LearningRateChoiceSkipsDivergedRuns) {
  std::vector<SweepRunResult> rs(3);
  const double lrs[] = {0.001, 0.01, 1.0};
  const double loss[] = {0.5, 0.05, std::nan("")};
  for (int i = 0; i < 3; ++i) {
    rs[i].spec.trainer = "gd";
    rs[i].spec.lr = lrs[i];
    rs[i].validation_loss = loss[i];
  }
  const LrChoice c = ChooseLr(rs, "gd");
  EXPECT_DOUBLE_EQ(c.lr, 0.01);
  EXPECT_EQ(c.run, 1u);
  EXPECT_THROW(ChooseLr(rs, "lm"), Error);
}

// A real sweep of real trainings: byte-identical files for 1 and 2 threads.
TEST(Sweep, OutputsAreIdenticalForAnyThreadCount) {
  const Pairs pairs = testing::AnalyticalGridPairs();
  const SweepData data = MakeSweepData(pairs, SplitKind::kPaper, 0.2, 3, {});
  BpTrainSettings settings;
  settings.max_iterations = 60;
  const TrainCallback train = MakeBpTrainCallback(settings, {});
  HiddenSweepOptions h;
  h.from = 4;
  h.to = 6;
  h.repeats = 2;
  const auto specs = HiddenSweepSpecs(h, 11);
  const auto one = RunSweep(specs, data, train, 1);
  const auto two = RunSweep(specs, data, train, 2);
  const auto best = nlohmann::ordered_json{{"run", ChooseHidden(one).run}};
  EXPECT_EQ(SweepJson("hidden", one, best, false).dump(), SweepJson("hidden", two, best, false).dump());
  EXPECT_EQ(SweepRunsCsv(one), SweepRunsCsv(two));
  EXPECT_EQ(SweepLossesCsv(one), SweepLossesCsv(two));
  EXPECT_EQ(ChooseHidden(one).run, ChooseHidden(two).run);
  // The trainings learnt something: the LM networks fit the smooth grid.
  for (const auto& r : one) {
    if (r.spec.trainer == "lm") {
      EXPECT_GT(r.validation.r2, 0.9) << r.spec.index;
    }
    EXPECT_FALSE(r.trained.loss_history.empty());
  }
  // Wall times only with_seconds.
  EXPECT_EQ(SweepJson("hidden", one, best, false).dump().find("seconds"), std::string::npos);
  EXPECT_NE(SweepJson("hidden", one, best, true).dump().find("seconds"), std::string::npos);
}

}  // namespace
}  // namespace softik
