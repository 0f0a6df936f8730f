// The NLopt inversion model: recovers the pressures of targets made by its own
// forward model (analytical and a BP network), warm-started paths, multi-start,
// the unreachable verdict, the limits, options and the model file.
#include "models/inversion_model.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/model_file.h"
#include "test_util.h"

namespace softik {
namespace {

const PressureLimits kLimits{0.0, 200.0};

std::unique_ptr<AnalyticalForwardModel> Analytical(double cap_mm = 0.0) {
  AnalyticalParameters p;
  p.cap_mm = cap_mm;
  p.l0_mm = 210.0 - cap_mm;
  return std::make_unique<AnalyticalForwardModel>(p);
}

InversionOptions Precise() {
  InversionOptions o;
  o.early_exit_mm = 1e-9;
  return o;
}

std::vector<Vec3> RandomPressures(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 200.0);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  // The corners and faces of the box, and equal pressures (theta = 0).
  out.emplace_back(0, 0, 0);
  out.emplace_back(200, 200, 200);
  out.emplace_back(200, 0, 0);
  out.emplace_back(0, 200, 200);
  out.emplace_back(100, 100, 100);
  out.emplace_back(0, 37, 150);
  return out;
}

TEST(InversionModel, RecoversThePressuresOfItsAnalyticalForwardModel) {
  for (auto algorithm : {InversionOptions::Algorithm::kSlsqp, InversionOptions::Algorithm::kLbfgs}) {
    for (double cap : {0.0, 20.0}) {
      InversionOptions o = Precise();
      o.algorithm = algorithm;
      InversionModel inv(Analytical(cap), o, kLimits);
      for (const Vec3& p : RandomPressures(40, 11)) {
        const Vec3 tip = inv.forward().Tip(p);
        const InversionModel::Solution s = inv.Solve(tip);
        EXPECT_LT(s.residual_mm, 1e-6) << ToString(algorithm) << " " << p.transpose();
        EXPECT_LT((s.pressures_kpa - p).cwiseAbs().maxCoeff(), 1e-3)
            << ToString(algorithm) << " " << p.transpose();
        EXPECT_TRUE(kLimits.Contains(s.pressures_kpa));
        const Prediction pr = inv.Predict(tip);
        EXPECT_EQ(pr.status, PredictionStatus::kOk);
      }
    }
  }
}

// A BP forward network with fixed, smooth weights: a stand-in for a trained one.
std::unique_ptr<BpForwardModel> SmallBpForward() {
  Standardisation in, out;
  in.mean = Vec3::Constant(100.0);
  in.stddev = Vec3::Constant(60.0);
  out.mean = Vec3(0, 0, 215);
  out.stddev = Vec3(15, 15, 5);
  BpNetwork net(4, in, out);
  std::vector<double> w(net.num_parameters());
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.6);
  for (double& v : w) v = g(rng);
  net.set_parameters(w);
  return std::make_unique<BpForwardModel>(std::move(net));
}

TEST(InversionModel, ReachesTargetsMadeByABpForwardNetwork) {
  InversionModel inv(SmallBpForward(), Precise(), kLimits);
  for (const Vec3& p : RandomPressures(40, 12)) {
    const Vec3 tip = inv.forward().Tip(p);
    const InversionModel::Solution s = inv.Solve(tip);
    // The network need not be injective: judge in task space.
    EXPECT_LT(s.residual_mm, 1e-5) << p.transpose();
    EXPECT_TRUE(kLimits.Contains(s.pressures_kpa));
  }
}

TEST(InversionModel, WarmStartedPathAgreesWithColdStartsAndIsCheaper) {
  InversionModel inv(Analytical(), Precise(), kLimits);
  std::vector<Vec3> path;
  std::vector<Vec3> truth;
  for (int i = 0; i <= 40; ++i) {
    const double t = 2 * M_PI * i / 40;
    const Vec3 p(100 + 60 * std::sin(t), 100 + 60 * std::sin(t + 2.1), 100 + 60 * std::sin(2 * t));
    truth.push_back(p);
    path.push_back(inv.forward().Tip(p));
  }
  const auto warm = inv.PredictPath(path);
  const auto cold = inv.PredictBatch(path);
  int warm_evals = 0, cold_evals = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    EXPECT_EQ(warm[i].status, PredictionStatus::kOk);
    EXPECT_LT((warm[i].pressures_kpa - truth[i]).norm(), 1e-3);
    EXPECT_LT((cold[i].pressures_kpa - truth[i]).norm(), 1e-3);
    if (i > 0) {
      warm_evals += inv.Solve(path[i], &truth[i - 1]).evaluations;
      cold_evals += inv.Solve(path[i]).evaluations;
    }
  }
  EXPECT_LT(warm_evals, cold_evals);
}

TEST(InversionModel, UnreachableTargetsGetTheBestPressuresWithinTheLimits) {
  InversionOptions o;
  o.tolerance_mm = 1.0;
  InversionModel inv(Analytical(), o, kLimits);
  for (const Vec3& t : {Vec3(0, 0, 400), Vec3(0, 0, 100), Vec3(150, 0, 100), Vec3(0, -80, 230)}) {
    const Prediction p = inv.Predict(t);
    EXPECT_EQ(p.status, PredictionStatus::kUnreachable) << t.transpose();
    EXPECT_TRUE(kLimits.Contains(p.pressures_kpa));
  }
  // Straight up beyond reach: the best is every chamber at the upper limit.
  EXPECT_LT((inv.Solve(Vec3(0, 0, 400)).pressures_kpa - Vec3::Constant(200)).norm(), 1e-3);
  // Non-finite targets too.
  const Prediction nan = inv.Predict(Vec3(NAN, 0, 200));
  EXPECT_EQ(nan.status, PredictionStatus::kUnreachable);
  EXPECT_TRUE(kLimits.Contains(nan.pressures_kpa));
  // Every prediction within the limits, along a path too.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> xy(-100, 100), z(0, 400);
  std::vector<Vec3> targets;
  for (int i = 0; i < 100; ++i) targets.emplace_back(xy(rng), xy(rng), z(rng));
  for (const auto& pr : inv.PredictPath(targets)) EXPECT_TRUE(kLimits.Contains(pr.pressures_kpa));
}

TEST(InversionModel, RespectsNarrowLimits) {
  const PressureLimits narrow{20.0, 120.0};
  InversionModel inv(Analytical(), {}, narrow);
  const Vec3 reachable = inv.forward().Tip(Vec3(30, 110, 60));
  EXPECT_EQ(inv.Predict(reachable).status, PredictionStatus::kOk);
  const Vec3 beyond = inv.forward().Tip(Vec3(0, 200, 0));
  const Prediction p = inv.Predict(beyond);
  EXPECT_EQ(p.status, PredictionStatus::kUnreachable);
  EXPECT_TRUE(narrow.Contains(p.pressures_kpa));
}

// Speed is measured by bench/inference_bench (warm inversion <= 50 us); here
// only that a warm-started dense path solves every target.
TEST(InversionModel, WarmStartFollowsADensePath) {
  InversionModel inv(Analytical(), {}, kLimits);
  std::vector<Vec3> path;
  for (int i = 0; i <= 400; ++i) {
    const double t = 2 * M_PI * i / 400;
    path.push_back(inv.forward().Tip(
        Vec3(100 + 60 * std::sin(t), 100 + 60 * std::sin(t + 2.1), 100 + 60 * std::sin(2 * t))));
  }
  const auto out = inv.PredictPath(path);
  for (const auto& p : out) EXPECT_EQ(p.status, PredictionStatus::kOk);
}

TEST(InversionOptions, ValidationAndJson) {
  std::string why;
  EXPECT_TRUE(InversionOptions{}.IsValid(&why)) << why;
  InversionOptions o;
  o.tolerance_mm = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("tolerance_mm"), std::string::npos);
  o = {};
  o.starts = 18;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.early_exit_mm = 2.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.max_evaluations = 0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(InversionModel(nullptr, {}, kLimits), Error);
  EXPECT_THROW(InversionModel(Analytical(), o, kLimits), Error);

  o = {};
  o.algorithm = InversionOptions::Algorithm::kLbfgs;
  o.tolerance_mm = 0.5;
  o.starts = 17;
  nlohmann::json j;
  o.ToJson(&j);
  const InversionOptions back = InversionOptions::FromJson(j, "f.json");
  EXPECT_EQ(back.algorithm, o.algorithm);
  EXPECT_EQ(back.tolerance_mm, 0.5);
  EXPECT_EQ(back.starts, 17);
  j["starts"] = "many";
  EXPECT_THROW(InversionOptions::FromJson(j, "f.json"), Error);
  j["starts"] = 3;
  j["algorithm"] = "newton";
  EXPECT_THROW(InversionOptions::FromJson(j, "f.json"), Error);
  EXPECT_THROW(ParseInversionAlgorithm("x"), Error);
}

TEST(InversionModelFile, SavesAndLoadsWithItsForwardModel) {
  testing::ScratchDir dir;
  InversionOptions o;
  o.tolerance_mm = 0.7;
  for (int which = 0; which < 2; ++which) {
    std::unique_ptr<ForwardModel> fwd;
    if (which == 0) {
      fwd = Analytical(20.0);
    } else {
      fwd = SmallBpForward();
    }
    InversionModel inv(std::move(fwd), o, PressureLimits{0, 150});
    const std::string path = dir / ("inv" + std::to_string(which) + ".json");
    SaveModel(path, inv, Provenance{});
    const LoadedModel loaded = LoadModel(path);
    ASSERT_EQ(loaded.model->kind(), "inversion");
    const auto& back = dynamic_cast<const InversionModel&>(*loaded.model);
    EXPECT_EQ(back.forward().kind(), which == 0 ? "analytical" : "bp");
    EXPECT_EQ(back.options().tolerance_mm, 0.7);
    EXPECT_EQ(back.limits().max_kpa, 150);
    const Vec3 t = inv.forward().Tip(Vec3(10, 90, 40));
    EXPECT_EQ(back.Predict(t).pressures_kpa, inv.Predict(t).pressures_kpa);
  }
  // An unknown forward kind is refused, naming the file.
  std::string text = testing::ReadText(dir / "inv0.json");
  const auto pos = text.find("\"forward_kind\": \"analytical\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 28, "\"forward_kind\": \"mystery\"   ");
  testing::WriteText(dir / "bad.json", text);
  try {
    LoadModel(dir / "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("mystery"), std::string::npos);
  }
}

}  // namespace
}  // namespace softik
