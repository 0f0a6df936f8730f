// The BP trainers: options validation, the analytic cost Jacobian against
// Ceres autodiff (templated forward pass on Jets) and GradientChecker, seeded
// determinism, LM reaching the paper's goal, GD lowering the loss.
#include "solvers/trainer.h"

#include <gtest/gtest.h>

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "core/error.h"
#include "solvers/internal/bp_cost_function.h"
#include "solvers/recipe.h"
#include "solvers/train_bp.h"
#include "tests/models/bp_test_data.h"

namespace softik {
namespace {

// Training rows of the paper split of the synthetic grid (p1 = 0, 80, 160).
Pairs PaperTrain(const Pairs& grid) {
  return Subset(grid, MakeSplit(grid, SplitKind::kPaper).train);
}
Pairs PaperTest(const Pairs& grid) { return Subset(grid, MakeSplit(grid, SplitKind::kPaper).test); }

// The training rows as TrainBpInverse standardises them.
StandardisedData StandardisedTrain(const Pairs& train) {
  const Standardisation in = Standardisation::Of(train.tips_mm);
  const Standardisation out = Standardisation::Of(train.pressures_kpa);
  StandardisedData d;
  for (std::size_t n = 0; n < train.size(); ++n) {
    d.inputs.push_back(in.Apply(train.tips_mm[n]));
    d.targets.push_back(out.Apply(train.pressures_kpa[n]));
  }
  return d;
}

StandardisedData SmallData(int rows, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  StandardisedData d;
  for (int n = 0; n < rows; ++n) {
    d.inputs.emplace_back(u(rng), u(rng), u(rng));
    d.targets.emplace_back(u(rng), u(rng), u(rng));
  }
  return d;
}

std::string Rejection(const TrainerOptions& o) {
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  return why;
}

TEST(TrainerOptions, DefaultsAreThePapersAndValid) {
  const TrainerOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.hidden, 13);
  EXPECT_EQ(o.learning_rate, 0.01);
  EXPECT_EQ(o.max_iterations, 500);
  EXPECT_EQ(o.goal_mse, 0.01);
  EXPECT_EQ(o.solver, TrainerKind::kLevenbergMarquardt);
  EXPECT_EQ(o.input_decay, 0.0);  // the paper's training is unregularised
}

TEST(TrainerOptions, RejectsBadValuesNamingTheConstraint) {
  TrainerOptions o;
  o.hidden = 0;
  EXPECT_NE(Rejection(o).find("hidden"), std::string::npos);
  o = {};
  o.learning_rate = -0.1;
  EXPECT_NE(Rejection(o).find("learning rate"), std::string::npos);
  o.learning_rate = NAN;
  EXPECT_NE(Rejection(o).find("learning rate"), std::string::npos);
  o = {};
  o.max_iterations = 0;
  EXPECT_NE(Rejection(o).find("iterations"), std::string::npos);
  o = {};
  o.goal_mse = -1;
  EXPECT_NE(Rejection(o).find("goal"), std::string::npos);
  o = {};
  o.restarts = 0;
  EXPECT_NE(Rejection(o).find("restarts"), std::string::npos);
  o = {};
  o.init_scale = 0;
  EXPECT_NE(Rejection(o).find("init scale"), std::string::npos);
  o = {};
  o.function_tolerance = INFINITY;
  EXPECT_NE(Rejection(o).find("function tolerance"), std::string::npos);
  o = {};
  o.input_decay = -1e-6;
  EXPECT_NE(Rejection(o).find("input decay"), std::string::npos);
  o.input_decay = NAN;
  EXPECT_NE(Rejection(o).find("input decay"), std::string::npos);
  o = {};
  o.num_threads = -2;
  EXPECT_NE(Rejection(o).find("threads"), std::string::npos);
  o = {};
  o.hidden = -3;
  try {
    MakeTrainer(o);
    ADD_FAILURE() << "MakeTrainer accepted hidden = -3";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
}

TEST(TrainerOptions, ParsesNames) {
  TrainerKind k;
  GdMode m;
  InitKind i;
  EXPECT_TRUE(ParseTrainerKind("gd", &k));
  EXPECT_EQ(k, TrainerKind::kGradientDescent);
  EXPECT_FALSE(ParseTrainerKind("adam", &k));
  EXPECT_TRUE(ParseGdMode("online", &m));
  EXPECT_EQ(m, GdMode::kOnline);
  EXPECT_FALSE(ParseGdMode("minibatch", &m));
  EXPECT_TRUE(ParseInitKind("uniform", &i));
  EXPECT_FALSE(ParseInitKind("zeros", &i));
  EXPECT_EQ(ToString(TrainerKind::kLevenbergMarquardt), "lm");
}

TEST(BpResidualCost, AnalyticJacobianMatchesAutodiffOnJets) {
  const int hidden = 7;
  const StandardisedData data = SmallData(12, 3);
  TrainerOptions o;
  o.hidden = hidden;
  const std::vector<double> p = InitialParameters(o, 0);
  const int np = BpNumParameters(hidden);
  const int nr = 3 * static_cast<int>(data.size());

  internal::BpResidualCost analytic(&data, hidden);
  ceres::DynamicAutoDiffCostFunction<internal::BpResidualFunctor, 8> autodiff(
      new internal::BpResidualFunctor{&data, hidden});
  autodiff.AddParameterBlock(np);
  autodiff.SetNumResiduals(nr);

  std::vector<double> ra(nr), rb(nr), ja(nr * np), jb(nr * np);
  const double* params[] = {p.data()};
  double* jas[] = {ja.data()};
  double* jbs[] = {jb.data()};
  ASSERT_TRUE(analytic.Evaluate(params, ra.data(), jas));
  ASSERT_TRUE(autodiff.Evaluate(params, rb.data(), jbs));
  for (int k = 0; k < nr; ++k) EXPECT_NEAR(ra[k], rb[k], 1e-14);
  for (int k = 0; k < nr * np; ++k) EXPECT_NEAR(ja[k], jb[k], 1e-13) << "entry " << k;
  // Ceres' cost is E = MSE / 2.
  double cost = 0;
  for (double r : ra) cost += 0.5 * r * r;
  EXPECT_NEAR(2 * cost, StandardisedMse(hidden, p, data), 1e-14);
}

TEST(BpResidualCost, PassesCeresGradientChecker) {
  const int hidden = 4;
  const StandardisedData data = SmallData(6, 8);
  TrainerOptions o;
  o.hidden = hidden;
  const std::vector<double> p = InitialParameters(o, 2);
  internal::BpResidualCost cost(&data, hidden);
  ceres::NumericDiffOptions nd;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, nd);
  const double* params[] = {p.data()};
  // No ProbeResults here: it holds Eigen matrices allocated inside libceres,
  // and under AddressSanitizer Eigen frees them with its own aligned free
  // (EIGEN_MALLOC_ALREADY_ALIGNED is 0 with __SANITIZE_ADDRESS__), which
  // does not match libceres' allocation.
  EXPECT_TRUE(checker.Probe(params, 1e-7, nullptr));
}

TEST(InputDecayCost, IsTheScaledInputWeightsAndPassesCeresGradientChecker) {
  const int hidden = 4;
  TrainerOptions o;
  o.hidden = hidden;
  const std::vector<double> p = InitialParameters(o, 1);
  internal::InputDecayCost cost(hidden, 4e-4);
  ASSERT_EQ(cost.num_residuals(), 3 * hidden);
  std::vector<double> r(3 * hidden);
  const double* params[] = {p.data()};
  ASSERT_TRUE(cost.Evaluate(params, r.data(), nullptr));
  double half_sum = 0.0;
  for (int k = 0; k < 3 * hidden; ++k) {
    EXPECT_DOUBLE_EQ(r[k], 0.02 * p[k]);  // sqrt(4e-4) v, the V block first
    half_sum += 0.5 * r[k] * r[k];
  }
  EXPECT_NEAR(half_sum, 0.5 * 4e-4 * InputWeightSquaredNorm(hidden, p), 1e-15);
  ceres::NumericDiffOptions nd;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, nd);
  EXPECT_TRUE(checker.Probe(params, 1e-7, nullptr));
}

TEST(InitialParameters, SameSeedSameValuesOtherSeedOrRestartOthers) {
  TrainerOptions o;
  const auto a = InitialParameters(o, 0);
  EXPECT_EQ(a, InitialParameters(o, 0));
  EXPECT_NE(a, InitialParameters(o, 1));
  o.seed = 2;
  EXPECT_NE(a, InitialParameters(o, 0));
  o.init = InitKind::kUniform;
  for (double x : InitialParameters(o, 0)) EXPECT_LE(std::abs(x), o.init_scale);
}

TEST(LmTrainer, ReachesThePapersGoalOnTheSyntheticGrid) {
  const Pairs grid = testing::SyntheticGrid();
  const Pairs train = PaperTrain(grid);
  TrainerOptions o;  // the paper's: 3-13-3, goal MSE 0.01, N_T = 500
  TrainingSummary s;
  const auto model = TrainBpInverse(train, o, PressureLimits{}, &s);
  EXPECT_TRUE(s.goal_reached) << s.BriefReport();
  EXPECT_EQ(s.termination, "goal reached");
  EXPECT_LE(s.final_mse, 0.01);
  EXPECT_LT(s.iterations, 500);
  EXPECT_GT(s.initial_mse, s.final_mse);
  EXPECT_EQ(s.num_rows, 108);
  EXPECT_EQ(s.num_parameters, 94);
  ASSERT_FALSE(s.loss_history.empty());
  EXPECT_EQ(s.loss_history.front(), s.initial_mse);
  EXPECT_EQ(s.loss_history.back(), s.final_mse);
  EXPECT_EQ(s.loss_history.size(), static_cast<std::size_t>(s.iterations / 10 + 1 +
                                                            (s.iterations % 10 != 0)));
  // The model's own MSE on its training rows is the summary's.
  EXPECT_NEAR(StandardisedMse(*model, train), s.final_mse, 1e-12);
  EXPECT_FALSE(s.BriefReport().empty());
  // Generalises to the held-out levels of a smooth map.
  EXPECT_LT(StandardisedMse(*model, PaperTest(grid)), 0.05);
}

TEST(LmTrainer, StopsAtMaxIterationsWithoutAGoal) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.goal_mse = 0;
  o.max_iterations = 5;
  TrainingSummary s;
  TrainBpInverse(train, o, PressureLimits{}, &s);
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(s.termination, "max iterations");
  EXPECT_FALSE(s.goal_reached);
}

TEST(Training, StopFlagEndsATrainingWithARuntimeError) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  for (TrainerKind kind : {TrainerKind::kLevenbergMarquardt, TrainerKind::kGradientDescent}) {
    std::atomic<bool> stop{false};
    TrainerOptions o;
    o.solver = kind;
    o.goal_mse = 0;
    o.max_iterations = 100000000;  // hours: only the flag ends it in time
    o.function_tolerance = o.gradient_tolerance = o.parameter_tolerance = 0;
    o.restarts = 2;
    o.stop = &stop;
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      stop = true;
    });
    const auto start = std::chrono::steady_clock::now();
    try {
      TrainBpInverse(train, o, PressureLimits{}, nullptr);
      ADD_FAILURE() << ToString(kind) << ": training ended without an error";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kRuntime);
      EXPECT_STREQ(e.what(), "training interrupted");
    }
    stopper.join();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0)
        << ToString(kind);
    // The flag is no option of the result.
    EXPECT_EQ(o.ToJsonString(), [&] { TrainerOptions p = o; p.stop = nullptr; return p.ToJsonString(); }());
  }
}

TEST(Training, SameSeedGivesBitIdenticalWeightsWhateverTheThreads) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  for (TrainerKind kind : {TrainerKind::kLevenbergMarquardt, TrainerKind::kGradientDescent}) {
    TrainerOptions o;
    o.solver = kind;
    o.hidden = 6;
    o.max_iterations = 20;
    o.gd_mode = GdMode::kOnline;
    o.restarts = 3;
    o.seed = 42;
    const auto a = TrainBpForward(train, o, nullptr);
    o.num_threads = 3;
    const auto b = TrainBpForward(train, o, nullptr);
    EXPECT_EQ(a->network().parameters(), b->network().parameters()) << ToString(kind);
    o.seed = 43;
    const auto c = TrainBpForward(train, o, nullptr);
    EXPECT_NE(a->network().parameters(), c->network().parameters()) << ToString(kind);
  }
}

TEST(Training, RestartsKeepTheBest) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.hidden = 5;
  o.max_iterations = 15;
  o.goal_mse = 0;
  o.restarts = 4;
  TrainingSummary best;
  TrainBpInverse(train, o, PressureLimits{}, &best);
  EXPECT_EQ(best.restarts, 4);
  for (int r = 0; r < 4; ++r) {
    TrainerOptions one = o;
    one.restarts = 1;
    // The single runs, reproduced from their starts.
    auto params = InitialParameters(o, r);
    const TrainingRun run = MakeTrainer(one)->Minimise(StandardisedTrain(train), &params);
    EXPECT_GE(run.final_mse, best.final_mse) << "restart " << r;
    if (r == best.best_restart) {
      EXPECT_EQ(run.final_mse, best.final_mse);
    }
  }
}

TEST(GdTrainer, BatchWithThePapersLearningRateLowersTheLoss) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.learning_rate = 0.01;
  o.max_iterations = 200;
  TrainingSummary s;
  TrainBpInverse(train, o, PressureLimits{}, &s);
  EXPECT_EQ(s.iterations, 200);
  EXPECT_EQ(s.termination, "max iterations");
  EXPECT_LT(s.final_mse, s.initial_mse);
  // A small step on a smooth loss: the recorded loss never rises.
  for (std::size_t k = 1; k < s.loss_history.size(); ++k) {
    EXPECT_LE(s.loss_history[k], s.loss_history[k - 1]) << "record " << k;
  }
  EXPECT_EQ(s.loss_history.size(), 21u);
}

TEST(GdTrainer, OnlineLowersTheLossFasterPerEpoch) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.max_iterations = 50;
  TrainingSummary batch, online;
  TrainBpInverse(train, o, PressureLimits{}, &batch);
  o.gd_mode = GdMode::kOnline;
  TrainBpInverse(train, o, PressureLimits{}, &online);
  EXPECT_EQ(online.initial_mse, batch.initial_mse);  // same start
  EXPECT_LT(online.final_mse, online.initial_mse);
  EXPECT_LT(online.final_mse, batch.final_mse);  // N steps per epoch instead of one
  EXPECT_EQ(online.solver, "gd-online");
}

TEST(GdTrainer, StopsAtTheGoalAndOnDivergence) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.gd_mode = GdMode::kOnline;
  o.learning_rate = 0.1;
  o.max_iterations = 5000;
  o.goal_mse = 0.05;
  TrainingSummary s;
  TrainBpInverse(train, o, PressureLimits{}, &s);
  EXPECT_TRUE(s.goal_reached) << s.BriefReport();
  EXPECT_LE(s.final_mse, 0.05);
  EXPECT_LT(s.iterations, 5000);

  o.gd_mode = GdMode::kBatch;
  o.learning_rate = 1e6;
  o.goal_mse = 0.01;
  o.max_iterations = 50;
  const auto model = TrainBpInverse(train, o, PressureLimits{}, &s);
  EXPECT_EQ(s.termination.rfind("diverged", 0), 0u) << s.BriefReport();
  EXPECT_LT(s.final_mse, 1e6 * std::max(1.0, s.initial_mse));
  for (double x : model->network().parameters()) EXPECT_TRUE(std::isfinite(x));
  EXPECT_TRUE(std::isfinite(s.final_mse));
}

TEST(TrainBp, RejectsEmptyOrMismatchedData) {
  Pairs empty;
  EXPECT_THROW(TrainBpInverse(empty, TrainerOptions{}, PressureLimits{}, nullptr), Error);
  EXPECT_THROW(TrainBpNetwork({Vec3::Zero()}, {}, TrainerOptions{}, nullptr), Error);
  EXPECT_THROW(TrainBpNetwork({Vec3(NAN, 0, 0)}, {Vec3::Zero()}, TrainerOptions{}, nullptr),
               Error);
  EXPECT_THROW(TrainBpInverse(testing::SyntheticGrid(), TrainerOptions{},
                              PressureLimits{5.0, 5.0}, nullptr),
               Error);
}

TEST(TrainBp, ForwardModelLearnsTheTipOffTheGrid) {
  const Pairs grid = testing::SyntheticGrid();
  TrainerOptions o;
  o.goal_mse = 1e-4;
  TrainingSummary s;
  const auto fwd = TrainBpForward(grid, o, &s);
  EXPECT_LE(s.final_mse, 1e-4) << s.BriefReport();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(10, 190);
  for (int n = 0; n < 20; ++n) {
    const Vec3 p(u(rng), u(rng), u(rng));
    Mat3 jac;
    const Vec3 tip = fwd->Tip(p, &jac);
    EXPECT_LT((tip - testing::SyntheticTip(p)).norm(), 2.0) << p.transpose();  // mm
    for (int i = 0; i < 3; ++i) {
      Vec3 a = p, b = p;
      a[i] += 1e-3;
      b[i] -= 1e-3;
      EXPECT_LT((jac.col(i) - (fwd->Tip(a) - fwd->Tip(b)) / 2e-3).norm(), 1e-6);
    }
  }
}

}  // namespace
}  // namespace softik

namespace softik {
namespace {

// With an input decay, LM still stops on (and reports) the data MSE, and
// ends with smaller input weights than without, from the same start.
TEST(InputDecay, LmStopsOnTheDataMseAndShrinksTheInputWeights) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  TrainerOptions o;
  o.goal_mse = 2e-3;
  o.max_iterations = 2000;
  o.input_decay = 1e-5;
  TrainingSummary s;
  const auto model = TrainBpInverse(train, o, PressureLimits{}, &s);
  ASSERT_TRUE(s.goal_reached) << s.BriefReport();
  EXPECT_LE(s.final_mse, o.goal_mse);
  EXPECT_NEAR(StandardisedMse(*model, train), s.final_mse, 1e-12);
  ASSERT_FALSE(s.loss_history.empty());
  // The start's data MSE, not the penalised cost.
  const StandardisedData data = StandardisedTrain(train);
  EXPECT_NEAR(s.initial_mse, StandardisedMse(o.hidden, InitialParameters(o, 0), data), 1e-12);

  // To convergence (no goal) from the same start: the decay's minimum has
  // smaller input weights and a data MSE no lower than the plain one's.
  o.goal_mse = 0.0;
  o.max_iterations = 300;
  std::vector<double> plain = InitialParameters(o, 0), decayed = plain;
  TrainerOptions p = o;
  p.input_decay = 0.0;
  const TrainingRun rp = MakeTrainer(p)->Minimise(data, &plain);
  o.input_decay = 1e-3;
  const TrainingRun rd = MakeTrainer(o)->Minimise(data, &decayed);
  EXPECT_LT(InputWeightSquaredNorm(o.hidden, decayed), 0.8 * InputWeightSquaredNorm(o.hidden, plain));
  EXPECT_GE(rd.final_mse, rp.final_mse);
  EXPECT_NEAR(rd.final_mse, StandardisedMse(o.hidden, decayed, data), 1e-15);
}

// One batch epoch of gradient descent with a decay is the plain epoch less
// eta lambda v on the input weights, and the same step elsewhere.
TEST(InputDecay, GdBatchStepAddsLambdaTimesTheInputWeights) {
  const StandardisedData data = StandardisedTrain(PaperTrain(testing::SyntheticGrid()));
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.hidden = 5;
  o.max_iterations = 1;
  o.goal_mse = 0.0;
  o.learning_rate = 0.5;
  const std::vector<double> start = InitialParameters(o, 0);
  std::vector<double> plain = start, decayed = start;
  MakeTrainer(o)->Minimise(data, &plain);
  o.input_decay = 0.1;
  MakeTrainer(o)->Minimise(data, &decayed);
  for (int k = 0; k < BpNumParameters(o.hidden); ++k) {
    const double expected =
        k < BpOffsetB(o.hidden) ? plain[k] - o.learning_rate * o.input_decay * start[k] : plain[k];
    EXPECT_NEAR(decayed[k], expected, 1e-14) << "parameter " << k;
  }
  // Online mode: an epoch of decay shrinks the input weights too.
  o.gd_mode = GdMode::kOnline;
  o.max_iterations = 50;
  std::vector<double> online_plain = start, online_decayed = start;
  o.input_decay = 0.0;
  MakeTrainer(o)->Minimise(data, &online_plain);
  o.input_decay = 0.5;
  MakeTrainer(o)->Minimise(data, &online_decayed);
  EXPECT_LT(InputWeightSquaredNorm(o.hidden, online_decayed),
            InputWeightSquaredNorm(o.hidden, online_plain));
}

}  // namespace
}  // namespace softik

namespace softik {
namespace {

// Validation rows: a seeded share of the groups, whole groups together, the
// same for the same seed, refused when too few rows would be left to fit.
TEST(RecipeValidationRows, WholeGroupsSeededShare) {
  std::vector<std::size_t> groups;
  for (std::size_t g = 0; g < 20; ++g) {
    for (int r = 0; r < 3; ++r) groups.push_back(g);
  }
  const std::vector<bool> held = ValidationRows(groups.size(), &groups, 0.2, 7);
  ASSERT_EQ(held.size(), 60u);
  std::size_t n_held = 0;
  for (std::size_t i = 0; i < held.size(); ++i) {
    n_held += held[i];
    EXPECT_EQ(held[i], held[3 * (i / 3)]) << i;  // a group is held out whole
  }
  EXPECT_EQ(n_held, 4u * 3u);  // 0.2 of the 20 groups
  EXPECT_EQ(held, ValidationRows(groups.size(), &groups, 0.2, 7));
  EXPECT_NE(held, ValidationRows(groups.size(), &groups, 0.2, 8));
  const std::vector<bool> rows = ValidationRows(50, nullptr, 0.2, 7);
  EXPECT_EQ(std::count(rows.begin(), rows.end(), true), 10);
  EXPECT_THROW(ValidationRows(4, nullptr, 0.2, 7), Error);
  EXPECT_THROW(ValidationRows(50, nullptr, 0.0, 7), Error);
}

// The softik recipe: decays x restarts candidates, the winner the lowest
// validation MSE, each candidate early-stopped at its lowest validation MSE,
// the result independent of the thread count.
TEST(RecipeTraining, ChoosesTheLowestValidationMseWhateverTheThreads) {
  const Pairs train = PaperTrain(testing::SyntheticGrid());
  SoftikRecipe recipe;
  recipe.input_decays = {1e-5, 1e-3};
  recipe.patience = 20;
  TrainerOptions base = SoftikRecipeTrainerOptions();
  base.max_iterations = 150;
  base.restarts = 2;
  base.hidden = 6;
  base.num_threads = 1;
  RecipeChoice c1, c2;
  TrainingSummary s;
  const BpNetwork n1 =
      TrainBpNetworkRecipe(train.tips_mm, train.pressures_kpa, nullptr, recipe, base, &s, &c1);
  base.num_threads = 2;
  const BpNetwork n2 =
      TrainBpNetworkRecipe(train.tips_mm, train.pressures_kpa, nullptr, recipe, base, nullptr, &c2);
  EXPECT_EQ(n1.parameters(), n2.parameters());
  ASSERT_EQ(c1.candidates.size(), 4u);
  EXPECT_EQ(c1.fit_rows + c1.validation_rows, train.size());
  double lowest = c1.candidates[0].validation_mse;
  for (const RecipeCandidate& k : c1.candidates) {
    EXPECT_LE(k.best_iteration, k.iterations);
    EXPECT_LE(k.iterations, 150);
    lowest = std::min(lowest, k.validation_mse);
  }
  EXPECT_EQ(c1.validation_mse, lowest);
  EXPECT_TRUE(c1.input_decay == 1e-5 || c1.input_decay == 1e-3);
  EXPECT_EQ(s.restarts, 4);
  EXPECT_LT(s.final_mse, s.initial_mse);
  // The choice, fixed for another network: its decay and iterations, no goal.
  const TrainerOptions fixed = ChosenOptions(base, c1);
  EXPECT_EQ(fixed.input_decay, c1.input_decay);
  EXPECT_EQ(fixed.max_iterations, c1.iterations);
  EXPECT_EQ(fixed.goal_mse, 0.0);
  EXPECT_EQ(fixed.restarts, 1);
}

}  // namespace
}  // namespace softik
