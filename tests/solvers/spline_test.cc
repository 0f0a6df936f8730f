// The spline forward model (models/spline_model.h) and its fit
// (solvers/spline_fit.h): the basis, the Jacobian, the model file, what the
// fit reproduces, the cross-validated smoothing and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/analytical_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "models/spline_model.h"
#include "solvers/spline_fit.h"
#include "test_util.h"

namespace softik {
namespace {

// Rows on the grid `levels`^3, `reps` repetitions each, tip f(p) plus
// Gaussian noise of `noise_mm` per axis.
template <typename F>
std::vector<SampleRow> GridRows(const std::vector<double>& levels, int reps, double noise_mm, F f,
                                unsigned seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<SampleRow> rows;
  for (int r = 0; r < reps; ++r) {
    for (double a : levels) {
      for (double b : levels) {
        for (double c : levels) {
          SampleRow row;
          row.pressures_kpa = Vec3(a, b, c);
          row.tip_mm = f(row.pressures_kpa) + noise_mm * Vec3(n(rng), n(rng), n(rng));
          row.rep = r;
          rows.push_back(row);
        }
      }
    }
  }
  return rows;
}

const std::vector<double> kLevels = {0, 40, 80, 120, 160, 200};

Vec3 Analytical(const Vec3& p) { return AnalyticalTipMm(AnalyticalParameters{}, p); }

TEST(SplineBasis, PartitionOfUnityAndItsDerivative) {
  for (double x : {0.0, 13.0, 40.0, 99.9, 160.0, 200.0}) {
    const SplineAxisBasis b = EvaluateSplineAxis(x, 0.0, 200.0, 5);
    double sum = 0.0, dsum = 0.0;
    for (int k = 0; k < 4; ++k) {
      sum += b.value[k];
      dsum += b.derivative[k];
      EXPECT_GE(b.value[k], 0.0);
    }
    EXPECT_NEAR(sum, 1.0, 1e-14) << x;
    EXPECT_NEAR(dsum, 0.0, 1e-14) << x;
    EXPECT_GE(b.first, 0);
    EXPECT_LE(b.first, 4);
  }
  // Beyond the box the spline is constant: clamped value, zero slope.
  const SplineAxisBasis out = EvaluateSplineAxis(250.0, 0.0, 200.0, 5);
  const SplineAxisBasis edge = EvaluateSplineAxis(200.0, 0.0, 200.0, 5);
  EXPECT_EQ(out.value, edge.value);
  for (double d : out.derivative) EXPECT_EQ(d, 0.0);
}

TEST(SplineModel, JacobianMatchesCentralDifferences) {
  SplineBox box;
  box.intervals = 4;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::array<std::vector<double>, 3> c;
  for (auto& axis : c) {
    for (int i = 0; i < box.coefficients(); ++i) axis.push_back(u(rng));
  }
  const SplineForwardModel f(box, c);
  for (const Vec3& p : {Vec3(10, 20, 30), Vec3(77, 151, 3), Vec3(199, 0.5, 120)}) {
    Mat3 j;
    f.Tip(p, &j);
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-4;
      Vec3 lo = p, hi = p;
      lo[k] -= h;
      hi[k] += h;
      const Vec3 d = (f.Tip(hi) - f.Tip(lo)) / (2 * h);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(j(a, k), d[a], 1e-6 * (1 + std::abs(d[a]))) << k << a;
    }
  }
}

TEST(SplineFit, ReproducesAFunctionLinearInEachChamberExactly) {
  // The second-difference penalty leaves such functions alone, and cubic
  // B-splines hold them: any smoothing reproduces them, between the levels too.
  const auto f = [](const Vec3& p) {
    return Vec3(1 + 0.1 * p[0] - 0.05 * p[1], 0.02 * p[2] + 1e-4 * p[0] * p[1], 200 + 0.01 * p[0]);
  };
  const auto rows = GridRows(kLevels, 1, 0.0, f);
  SplineFitReport report;
  const auto model = FitSplineForward(rows, PressureLimits{}, SplineFitOptions{}, &report);
  EXPECT_EQ(report.box.intervals, 5);
  EXPECT_EQ(report.points, 216u);
  EXPECT_EQ(report.cross_validation, "5 folds of the distinct pressures");
  for (const Vec3& p : {Vec3(13, 177, 64), Vec3(200, 0, 200), Vec3(55, 55, 55)}) {
    EXPECT_LT((model->Tip(p) - f(p)).norm(), 1e-6) << p.transpose();
  }
}

TEST(SplineFit, FollowsTheAnalyticalActuatorBetweenTheGridLevels) {
  const auto rows = GridRows(kLevels, 1, 0.0, Analytical);
  SplineFitReport report;
  const auto model = FitSplineForward(rows, PressureLimits{}, SplineFitOptions{}, &report);
  std::string cv;
  for (double c : report.cv_rms_mm) cv += std::to_string(c) + " ";
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 200.0);
  double worst = 0.0, sum = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double e = (model->Tip(p) - Analytical(p)).norm();
    worst = std::max(worst, e);
    sum += e;
  }
  // The tip moves about 100 mm across the box; between levels 40 kPa apart
  // the spline stays within a fraction of a millimetre of it (measured: mean
  // 0.23 mm, worst 1.2 mm, the least smoothing chosen for exact data).
  EXPECT_EQ(report.smoothing, SplineFitOptions{}.smoothing.front());
  EXPECT_LT(sum / n, 0.3) << "smoothing " << report.smoothing << " cv " << cv << " worst " << worst;
  EXPECT_LT(worst, 1.5);
}

TEST(SplineFit, NoisierRepetitionsGetMoreSmoothing) {
  SplineFitReport clean, noisy;
  FitSplineForward(GridRows(kLevels, 4, 0.01, Analytical, 2), PressureLimits{}, SplineFitOptions{}, &clean);
  FitSplineForward(GridRows(kLevels, 4, 3.0, Analytical, 2), PressureLimits{}, SplineFitOptions{}, &noisy);
  EXPECT_EQ(clean.cross_validation, "repetitions (4 folds)");
  EXPECT_GT(noisy.smoothing, clean.smoothing);
  // Smoothing pays: the noisy fit is closer to the truth than its data.
  const auto model = FitSplineForward(GridRows(kLevels, 4, 3.0, Analytical, 2), PressureLimits{}, {});
  double sum = 0.0;
  for (double a : {20.0, 100.0, 180.0}) {
    for (double b : {20.0, 100.0, 180.0}) sum += (model->Tip(Vec3(a, b, 60)) - Analytical(Vec3(a, b, 60))).norm();
  }
  EXPECT_LT(sum / 9, 3.0 * std::sqrt(3.0) / 2);
}

TEST(SplineFit, ScatteredPressuresWithoutAGrid) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 200.0);
  std::vector<SampleRow> rows;
  for (int i = 0; i < 400; ++i) {
    SampleRow r;
    r.pressures_kpa = Vec3(u(rng), u(rng), u(rng));
    r.tip_mm = Analytical(r.pressures_kpa);
    rows.push_back(r);
  }
  SplineFitReport report;
  const auto model = FitSplineForward(rows, PressureLimits{}, SplineFitOptions{}, &report);
  EXPECT_EQ(report.box.intervals, 6);  // many distinct levels: the most spans by default
  double sum = 0.0;
  for (int i = 0; i < 100; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    sum += (model->Tip(p) - Analytical(p)).norm();
  }
  EXPECT_LT(sum / 100, 0.5);
}

TEST(SplineFit, SameCoefficientsForAnyThreadCount) {
  const auto rows = GridRows(kLevels, 3, 0.5, Analytical, 4);
  SplineFitOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const auto a = FitSplineForward(rows, PressureLimits{}, one);
  const auto b = FitSplineForward(rows, PressureLimits{}, two);
  EXPECT_EQ(a->coefficients(), b->coefficients());
}

TEST(SplineFit, RefusesRowsThatCannotDetermineIt) {
  const auto flat = [](const Vec3&) { return Vec3(0, 0, 200); };
  try {
    FitSplineForward(GridRows({0, 100}, 1, 0.0, flat), PressureLimits{}, {});  // 8 points: enough
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
  std::vector<SampleRow> one_level = GridRows(kLevels, 1, 0.0, flat);
  for (auto& r : one_level) r.pressures_kpa[1] = 40;
  try {
    FitSplineForward(one_level, PressureLimits{}, {});
    FAIL() << "fitted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("chamber 2 has one commanded level"), std::string::npos) << e.what();
  }
  std::vector<SampleRow> few = GridRows({0, 100}, 1, 0.0, flat);
  few.pop_back();
  EXPECT_THROW(FitSplineForward(few, PressureLimits{}, {}), Error);
  SplineFitOptions bad;
  bad.smoothing = {0.0};
  EXPECT_THROW(FitSplineForward(GridRows(kLevels, 1, 0.0, flat), PressureLimits{}, bad), Error);
}

TEST(SplineModel, TheModelFileRoundTripsAndRefusesBadBodies) {
  const auto rows = GridRows(kLevels, 1, 0.0, Analytical);
  const InversionModel inv(FitSplineForward(rows, PressureLimits{}, {}), InversionOptions{}, PressureLimits{});
  EXPECT_NE(inv.name().find("spline"), std::string::npos) << inv.name();
  testing::ScratchDir dir;
  SaveModel(dir / "s.json", inv, Provenance{});
  const LoadedModel back = LoadModel(dir / "s.json");
  EXPECT_EQ(FormatModel(*back.model, back.provenance), testing::ReadText(dir / "s.json"));
  const Vec3 target = Analytical(Vec3(60, 20, 140));
  const Prediction p = back.model->Predict(target);
  EXPECT_EQ(p.status, PredictionStatus::kOk);
  EXPECT_EQ(p.pressures_kpa, inv.Predict(target).pressures_kpa);
  EXPECT_LT((Analytical(p.pressures_kpa) - target).norm(), 1.0);

  const std::string text = testing::ReadText(dir / "s.json");
  auto j = nlohmann::json::parse(text);
  const auto refuse = [&](const nlohmann::json& bad, const std::string& expect) {
    testing::WriteText(dir / "bad.json", bad.dump());
    try {
      LoadModel(dir / "bad.json");
      ADD_FAILURE() << "loaded: " << expect;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  };
  auto big = j;
  big["model"]["forward"]["coefficients"][1][7] = 1e300;
  refuse(big, "/model/forward/coefficients/1/7");
  auto short_axis = j;
  short_axis["model"]["forward"]["coefficients"][2].erase(0);
  refuse(short_axis, "/model/forward/coefficients/2");
  auto intervals = j;
  intervals["model"]["forward"]["intervals"] = 0;
  refuse(intervals, "/model/forward/intervals");
  auto box = j;
  box["model"]["forward"]["box_max_kpa"][0] = -5;
  refuse(box, "box");
}

}  // namespace
}  // namespace softik
