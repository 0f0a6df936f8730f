// BpNetwork and the BP models: analytic Jacobians against finite
// differences, JSON and model-file round trips, malformed bodies refused,
// predictions always within the limits.
#include "models/bp_network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "core/error.h"
#include "models/bp_model.h"
#include "models/model_file.h"
#include "test_util.h"
#include "tests/models/bp_test_data.h"

namespace softik {
namespace {

std::vector<double> RandomParameters(int hidden, unsigned seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  std::vector<double> p(static_cast<std::size_t>(BpNumParameters(hidden)));
  for (double& x : p) x = u(rng);
  return p;
}

BpNetwork RandomNetwork(int hidden, unsigned seed) {
  const Pairs grid = testing::SyntheticGrid();
  BpNetwork net(hidden, Standardisation::Of(grid.tips_mm),
                Standardisation::Of(grid.pressures_kpa));
  net.set_parameters(RandomParameters(hidden, seed));
  return net;
}

TEST(BpForward, ParameterCountAndLayout) {
  EXPECT_EQ(BpNumParameters(13), 94);  // NOTES.md erratum 7: 78 weights + 16 biases
  // With all weights zero the output is beta.
  std::vector<double> p(BpNumParameters(4), 0.0);
  p[BpOffsetBeta(4) + 0] = 1.5;
  p[BpOffsetBeta(4) + 2] = -2.0;
  const double x[3] = {0.3, -0.1, 2.0};
  double out[3];
  BpForward(4, p.data(), x, out);
  EXPECT_EQ(out[0], 1.5);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], -2.0);
  // One hidden neuron: out_q = w_q sigmoid(v.x + b) + beta_q (eqs. 2-3).
  std::vector<double> q = {0.5, -1.0, 0.25, /*b*/ 0.1, /*w*/ 2.0, -3.0, 4.0, /*beta*/ 1, 2, 3};
  BpForward(1, q.data(), x, out);
  const double y = 1.0 / (1.0 + std::exp(-(0.5 * 0.3 + 0.1 + 0.25 * 2.0 + 0.1)));
  EXPECT_NEAR(out[0], 2.0 * y + 1, 1e-15);
  EXPECT_NEAR(out[1], -3.0 * y + 2, 1e-15);
  EXPECT_NEAR(out[2], 4.0 * y + 3, 1e-15);
}

TEST(BpNetwork, ParameterJacobianMatchesFiniteDifferences) {
  for (int hidden : {1, 5, 13}) {
    const auto p = RandomParameters(hidden, 7 + hidden);
    const int np = BpNumParameters(hidden);
    const double x[3] = {0.7, -1.2, 0.4};
    double out[3];
    std::vector<double> jac(3 * np);
    BpNetwork::EvaluateWithParameterJacobian(hidden, p.data(), x, out, jac.data());
    double plain[3];
    BpForward(hidden, p.data(), x, plain);
    for (int q = 0; q < 3; ++q) EXPECT_EQ(out[q], plain[q]);
    const double h = 1e-6;
    for (int k = 0; k < np; ++k) {
      auto pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      double op[3], om[3];
      BpForward(hidden, pp.data(), x, op);
      BpForward(hidden, pm.data(), x, om);
      for (int q = 0; q < 3; ++q) {
        EXPECT_NEAR(jac[q * np + k], (op[q] - om[q]) / (2 * h), 1e-8)
            << "hidden " << hidden << " output " << q << " parameter " << k;
      }
    }
  }
}

TEST(BpNetwork, GradientMatchesFiniteDifferencesOfTheLoss) {
  const int hidden = 6;
  const auto p = RandomParameters(hidden, 3);
  const double x[3] = {-0.3, 0.9, 1.1}, t[3] = {0.2, -0.5, 1.0};
  const auto loss = [&](const std::vector<double>& params) {
    double out[3];
    BpForward(hidden, params.data(), x, out);
    double s = 0;
    for (int q = 0; q < 3; ++q) s += 0.5 * (out[q] - t[q]) * (out[q] - t[q]);
    return s;
  };
  std::vector<double> grad(p.size(), 0.0);
  const double sq = BpNetwork::AccumulateGradient(hidden, p.data(), x, t, 1.0, grad.data());
  EXPECT_NEAR(sq, 2 * loss(p), 1e-14);
  for (std::size_t k = 0; k < p.size(); ++k) {
    auto pp = p, pm = p;
    pp[k] += 1e-6;
    pm[k] -= 1e-6;
    EXPECT_NEAR(grad[k], (loss(pp) - loss(pm)) / 2e-6, 1e-8) << "parameter " << k;
  }
}

TEST(BpNetwork, InputJacobianMatchesFiniteDifferencesInRawUnits) {
  const BpNetwork net = RandomNetwork(13, 11);
  for (const Vec3& tip : {Vec3(0, 0, 200), Vec3(-20, 35, 215), Vec3(40, -10, 190)}) {
    Mat3 jac;
    const Vec3 p = net.Evaluate(tip, &jac);
    EXPECT_TRUE(p.isApprox(net.Evaluate(tip)));
    for (int i = 0; i < 3; ++i) {
      const double h = 1e-4;  // mm
      Vec3 a = tip, b = tip;
      a[i] += h;
      b[i] -= h;
      const Vec3 fd = (net.Evaluate(a) - net.Evaluate(b)) / (2 * h);
      for (int q = 0; q < 3; ++q) EXPECT_NEAR(jac(q, i), fd[q], 1e-6 * (1 + std::abs(fd[q])));
    }
  }
}

TEST(BpForwardModel, JacobianIsMmPerKpa) {
  const Pairs grid = testing::SyntheticGrid();
  BpNetwork net(5, Standardisation::Of(grid.pressures_kpa), Standardisation::Of(grid.tips_mm));
  net.set_parameters(RandomParameters(5, 5));
  const BpForwardModel fwd(net);
  Mat3 jac;
  const Vec3 p(40, 120, 80);
  const Vec3 tip = fwd.Tip(p, &jac);
  EXPECT_TRUE(tip.isApprox(net.Evaluate(p)));
  for (int i = 0; i < 3; ++i) {
    Vec3 a = p, b = p;
    a[i] += 1e-3;
    b[i] -= 1e-3;
    const Vec3 fd = (fwd.Tip(a) - fwd.Tip(b)) / 2e-3;
    for (int q = 0; q < 3; ++q) EXPECT_NEAR(jac(q, i), fd[q], 1e-7);
  }
}

TEST(Standardisation, UsesPopulationStatisticsAndGuardsConstantColumns) {
  const std::vector<Vec3> rows = {Vec3(1, 5, 7), Vec3(3, 5, 9)};
  const Standardisation s = Standardisation::Of(rows);
  EXPECT_EQ(s.mean, Vec3(2, 5, 8));
  EXPECT_EQ(s.stddev, Vec3(1, 1, 1));  // column 2 is constant: stddev 1
  EXPECT_TRUE(s.Invert(s.Apply(Vec3(4, 6, -1))).isApprox(Vec3(4, 6, -1)));
  EXPECT_THROW(Standardisation::Of({}), Error);
  EXPECT_THROW(BpNetwork(0, s, s), Error);
}

TEST(BpNetwork, JsonRoundTripIsExact) {
  const BpNetwork net = RandomNetwork(13, 21);
  nlohmann::json j;
  net.ToJson(&j);
  const BpNetwork back = BpNetwork::FromJson(nlohmann::json::parse(j.dump()), "net.json");
  EXPECT_EQ(back.parameters(), net.parameters());
  EXPECT_EQ(back.input_standardisation().mean, net.input_standardisation().mean);
  EXPECT_EQ(back.output_standardisation().stddev, net.output_standardisation().stddev);
  const Vec3 tip(3.3, -17.1, 204.0);
  EXPECT_EQ(back.Evaluate(tip), net.Evaluate(tip));
}

TEST(BpNetwork, MalformedJsonIsRefusedWithAnInputError) {
  const BpNetwork net = RandomNetwork(3, 2);
  nlohmann::json good;
  net.ToJson(&good);
  const auto refused = [](const nlohmann::json& j) {
    try {
      BpNetwork::FromJson(j, "m.json");
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
      EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  for (const char* key : {"hidden", "v", "b", "w", "beta", "input_mean", "output_stddev"}) {
    auto j = good;
    j.erase(key);
    EXPECT_TRUE(refused(j)) << key;
  }
  auto j = good;
  j["hidden"] = 4;  // sizes no longer agree
  EXPECT_TRUE(refused(j));
  j = good;
  j["hidden"] = -1;
  EXPECT_TRUE(refused(j));
  j = good;
  j["w"][1][0] = "x";
  EXPECT_TRUE(refused(j));
  j = good;
  j["input_stddev"][0] = 0.0;
  EXPECT_TRUE(refused(j));
  j = good;
  j["activation"] = "relu";
  EXPECT_TRUE(refused(j));
  j = good;
  j["v"] = 3;
  EXPECT_TRUE(refused(j));
}

TEST(BpInverseModel, ModelFileRoundTripGivesIdenticalPredictions) {
  testing::ScratchDir dir;
  const PressureLimits limits{0.0, 200.0};
  const BpInverseModel model(RandomNetwork(13, 4), limits);
  EXPECT_EQ(model.kind(), "bp");
  EXPECT_EQ(model.name(), "BP 3-13-3");
  Provenance prov;
  prov.data_sha256 = std::string(64, 'a');
  prov.options_json = R"({"hidden":13})";
  prov.seed = 9;
  SaveModel(dir / "bp.json", model, prov);
  const LoadedModel loaded = LoadModel(dir / "bp.json");
  ASSERT_NE(loaded.model, nullptr);
  EXPECT_EQ(loaded.model->kind(), "bp");
  EXPECT_EQ(loaded.provenance.seed, 9u);
  EXPECT_EQ(loaded.provenance.data_sha256, prov.data_sha256);
  for (const Vec3& tip : testing::SyntheticGrid().tips_mm) {
    const Prediction a = model.Predict(tip), b = loaded.model->Predict(tip);
    EXPECT_EQ(a.pressures_kpa, b.pressures_kpa);
    EXPECT_EQ(a.status, b.status);
  }
}

TEST(BpInverseModel, WrongDirectionIsRefused) {
  const Pairs grid = testing::SyntheticGrid();
  const BpForwardModel fwd(RandomNetwork(3, 1));
  nlohmann::json body;
  fwd.SaveBody(&body);
  EXPECT_THROW(BpInverseModel::FromBody(body, PressureLimits{}, "f.json"), Error);
  const auto back = BpForwardModel::FromBody(body, "f.json");
  EXPECT_EQ(back->Tip(Vec3(1, 2, 3)), fwd.Tip(Vec3(1, 2, 3)));
}

TEST(BpInverseModel, EveryPredictionIsWithinTheLimits) {
  // Large random weights push the raw answer far outside the limits.
  const PressureLimits limits{10.0, 150.0};
  const BpInverseModel model(RandomNetwork(8, 99), limits);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-500, 500);
  int clamped = 0;
  for (int n = 0; n < 2000; ++n) {
    const Prediction p = model.Predict(Vec3(u(rng), u(rng), 200 + u(rng)));
    EXPECT_TRUE(limits.Contains(p.pressures_kpa)) << p.pressures_kpa.transpose();
    clamped += p.status == PredictionStatus::kClamped;
  }
  EXPECT_GT(clamped, 0);  // the test exercises the policy
  const Prediction nan = model.Predict(Vec3(NAN, 0, 200));
  EXPECT_TRUE(limits.Contains(nan.pressures_kpa));
  EXPECT_EQ(nan.status, PredictionStatus::kUnreachable);
}

TEST(InputRange, BoxOfTheRowsWidenedByTheMargin) {
  const InputRange r = InputRange::Of({Vec3(0, -10, 200), Vec3(20, 10, 240), Vec3(5, 0, 220)});
  EXPECT_EQ(r.min, Vec3(0, -10, 200));
  EXPECT_EQ(r.max, Vec3(20, 10, 240));
  // Margin: 10 % of the box's size on each axis (x: 2 mm, y: 2 mm, z: 4 mm).
  EXPECT_TRUE(r.Contains(Vec3(10, 0, 220)));
  EXPECT_TRUE(r.Contains(Vec3(21.9, -11.9, 243.9)));
  EXPECT_FALSE(r.Contains(Vec3(22.1, 0, 220)));
  EXPECT_FALSE(r.Contains(Vec3(10, 0, 195.9)));
  EXPECT_FALSE(r.Contains(Vec3(NAN, 0, 220)));
}

TEST(BpInverseModel, TargetsOutsideTheTrainingTipsAreUnreachableWithSafePressures) {
  const Pairs grid = testing::SyntheticGrid();
  BpNetwork net = RandomNetwork(5, 3);
  net.set_input_range(InputRange::Of(grid.tips_mm));
  const PressureLimits limits{0.0, 200.0};
  const BpInverseModel model(net, limits);
  for (const Vec3& tip : grid.tips_mm) {
    EXPECT_NE(model.Predict(tip).status, PredictionStatus::kUnreachable) << tip.transpose();
  }
  for (const Vec3& far : {Vec3(1000, 0, 200), Vec3(0, 0, -300), Vec3(0, 1e300, 200)}) {
    const Prediction p = model.Predict(far);
    EXPECT_EQ(p.status, PredictionStatus::kUnreachable) << far.transpose();
    EXPECT_TRUE(limits.Contains(p.pressures_kpa));
  }
  // The range survives the model file; a network without one (older files)
  // vouches for every finite target.
  nlohmann::json j;
  net.ToJson(&j);
  const BpNetwork back = BpNetwork::FromJson(nlohmann::json::parse(j.dump()), "net.json");
  ASSERT_TRUE(back.input_range().has_value());
  EXPECT_EQ(back.input_range()->min, net.input_range()->min);
  EXPECT_EQ(back.input_range()->max, net.input_range()->max);
  j.erase("input_min");
  j.erase("input_max");
  const BpNetwork old = BpNetwork::FromJson(j, "old.json");
  EXPECT_FALSE(old.input_range().has_value());
  EXPECT_TRUE(old.InInputRange(Vec3(1000, 0, 200)));
  j = nlohmann::json();
  net.ToJson(&j);
  j.erase("input_max");
  EXPECT_THROW(BpNetwork::FromJson(j, "half.json"), Error);
  net.ToJson(&j);
  j["input_min"] = {1e9, 1e9, 1e9};
  EXPECT_THROW(BpNetwork::FromJson(j, "inverted.json"), Error);
}

}  // namespace
}  // namespace softik
