// The contract every model kind keeps (models/inverse_model.h): predictions
// within the limits whatever the target, the model file round trip byte for
// byte, Predict and PredictPath agreeing cold, and a broken file refused
// naming it. A new kind gets these tests by adding its maker to KindMakers
// (and its name to KindName).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "beyond/test_rig.h"
#include "core/dataset.h"
#include "core/error.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "solvers/spline_fit.h"
#include "solvers/train_beyond.h"
#include "solvers/train_bp.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::KnownTip;

constexpr double kMaxKpa = 200.0;

// The 5^3 grid of KnownTip, commanded in serpentine order, with the sensors'
// pressures (a play of 2 kPa) and one repetition.
SampleFile GridSamples() {
  SampleFile f;
  double realised[3] = {0, 0, 0};
  for (double a = 0; a <= kMaxKpa; a += 50) {
    for (double b = 0; b <= kMaxKpa; b += 50) {
      for (double c = 0; c <= kMaxKpa; c += 50) {
        const Vec3 p(a, b, c);
        for (int i = 0; i < 3; ++i) realised[i] = std::clamp(realised[i], p[i] - 2.0, p[i] + 2.0);
        SampleRow r;
        r.pressures_kpa = p;
        r.tip_mm = KnownTip(Vec3(realised[0], realised[1], realised[2]));
        r.measured_kpa = Vec3(realised[0], realised[1], realised[2]);
        r.rep = 1;
        f.rows.push_back(r);
      }
    }
  }
  return f;
}

TrainerOptions Small() {
  TrainerOptions o;
  o.hidden = 5;
  o.max_iterations = 60;
  o.goal_mse = 0.0;
  o.seed = 4;
  return o;
}

const PressureLimits kLimits{0.0, kMaxKpa};

struct Bp {
  static std::unique_ptr<InverseModel> Make() {
    return TrainBpInverse(AverageRepetitions(GridSamples()), Small(), kLimits, nullptr);
  }
};
struct Analytical {
  static std::unique_ptr<InverseModel> Make() {
    return std::make_unique<AnalyticalInverseModel>(AnalyticalParameters{}, kLimits);
  }
};
struct InversionOfBp {
  static std::unique_ptr<InverseModel> Make() {
    return std::make_unique<InversionModel>(TrainBpForward(AverageRepetitions(GridSamples()), Small(), nullptr),
                                            InversionOptions{}, kLimits);
  }
};
struct InversionOfSpline {
  static std::unique_ptr<InverseModel> Make() {
    return std::make_unique<InversionModel>(FitSplineForward(GridSamples().rows, kLimits, SplineFitOptions{}),
                                            InversionOptions{}, kLimits);
  }
};
struct HysteresisOffset {
  static std::unique_ptr<InverseModel> Make() {
    return TrainHysteresisModel(WithHistory(GridSamples(), kLimits), HysteresisOptions{}, Small(), kLimits, nullptr);
  }
};
struct HysteresisPlay {
  static std::unique_ptr<InverseModel> Make() {
    const SampleFile f = GridSamples();
    return TrainPlayHysteresisModel(f, std::vector<bool>(f.rows.size(), true), Small(), kLimits, nullptr);
  }
};
struct Ensemble {
  static std::unique_ptr<InverseModel> Make() {
    EnsembleOptions eo;
    eo.members = 2;
    return TrainEnsemble(AverageRepetitions(GridSamples()), eo, Small(), kLimits, nullptr);
  }
};

template <typename Maker>
class ModelContract : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = Maker::Make().release(); }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static const InverseModel& model() { return *model_; }
  // Inside the workspace, at its edge, far outside it, and not a number.
  static std::vector<Vec3> Targets() {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {KnownTip(Vec3(60, 90, 120)), KnownTip(Vec3(0, 0, 0)), KnownTip(Vec3(200, 200, 0)),
            Vec3(0, 0, 1e6),             Vec3(-1e300, 1e300, 0), Vec3(nan, 0, 210)};
  }

 private:
  static inline InverseModel* model_ = nullptr;
};

using KindMakers = ::testing::Types<Bp, Analytical, InversionOfBp, InversionOfSpline, HysteresisOffset,
                                    HysteresisPlay, Ensemble>;
// Test names by kind (ModelContract/HysteresisPlay.…), not by index.
struct KindName {
  template <typename T>
  static std::string GetName(int) {
    if constexpr (std::is_same_v<T, Bp>) return "Bp";
    if constexpr (std::is_same_v<T, Analytical>) return "Analytical";
    if constexpr (std::is_same_v<T, InversionOfBp>) return "InversionOfBp";
    if constexpr (std::is_same_v<T, InversionOfSpline>) return "InversionOfSpline";
    if constexpr (std::is_same_v<T, HysteresisOffset>) return "HysteresisOffset";
    if constexpr (std::is_same_v<T, HysteresisPlay>) return "HysteresisPlay";
    if constexpr (std::is_same_v<T, Ensemble>) return "Ensemble";
    return "Unnamed";
  }
};
TYPED_TEST_SUITE(ModelContract, KindMakers, KindName);

TYPED_TEST(ModelContract, NoPredictionLeavesTheLimits) {
  const InverseModel& m = this->model();
  const std::vector<Vec3> targets = this->Targets();
  std::vector<Prediction> all = m.PredictBatch(targets);
  for (const Prediction& p : m.PredictPath(targets)) all.push_back(p);
  for (const Vec3& t : targets) all.push_back(m.Predict(t));
  for (const Prediction& p : all) {
    EXPECT_TRUE(p.pressures_kpa.allFinite()) << m.kind();
    EXPECT_TRUE(kLimits.Contains(p.pressures_kpa)) << m.kind() << ": " << p.pressures_kpa.transpose();
  }
  // Far outside the workspace and NaN are never "ok".
  EXPECT_NE(m.Predict(targets[3]).status, PredictionStatus::kOk) << m.kind();
  EXPECT_NE(m.Predict(targets[5]).status, PredictionStatus::kOk) << m.kind();
}

TYPED_TEST(ModelContract, TheModelFileRoundTripsByteForByte) {
  const InverseModel& m = this->model();
  testing::ScratchDir dir;
  SaveModel(dir / "m.json", m, Provenance{});
  const LoadedModel back = LoadModel(dir / "m.json");
  EXPECT_EQ(back.model->kind(), m.kind());
  EXPECT_EQ(back.model->name(), m.name());
  EXPECT_EQ(FormatModel(*back.model, back.provenance), testing::ReadText(dir / "m.json"));
  const std::vector<Vec3> targets = this->Targets();
  const std::vector<Prediction> a = m.PredictPath(targets), b = back.model->PredictPath(targets);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(a[i].pressures_kpa, b[i].pressures_kpa) << m.kind() << " target " << i;
    EXPECT_EQ(a[i].status, b[i].status) << m.kind() << " target " << i;
  }
}

TYPED_TEST(ModelContract, PredictAndPredictPathAgreeCold) {
  const InverseModel& m = this->model();
  for (const Vec3& t : this->Targets()) {
    const Prediction one = m.Predict(t);
    const Prediction path = m.PredictPath({t}).front();
    EXPECT_EQ(one.pressures_kpa, path.pressures_kpa) << m.kind() << ": " << t.transpose();
    EXPECT_EQ(one.status, path.status) << m.kind();
  }
}

// Where a kind has a closed-form Jacobian, it is the derivative of its own
// answer: central differences of Predict at tips inside the workspace, away
// from the limits (the network's sigmoids are smooth: h = 1e-3 mm leaves a
// truncation error of order h^2 and a rounding error near 1e-13 / h).
TYPED_TEST(ModelContract, TheJacobianIsTheDerivativeOfTheAnswer) {
  const InverseModel& m = this->model();
  const Vec3 tip = KnownTip(Vec3(60, 90, 120));
  const std::optional<Mat3> j = m.Jacobian(tip);
  if (!j) GTEST_SKIP() << m.kind() << " has no closed-form Jacobian; closed loops difference Predict";
  const double h = 1e-3;
  Mat3 numeric;
  for (int c = 0; c < 3; ++c) {
    Vec3 plus = tip, minus = tip;
    plus[c] += h;
    minus[c] -= h;
    numeric.col(c) = (m.Predict(plus).pressures_kpa - m.Predict(minus).pressures_kpa) / (2.0 * h);
  }
  EXPECT_LT((*j - numeric).norm(), 1e-6 * std::max(1.0, numeric.norm())) << m.kind() << "\n" << *j << "\n" << numeric;
}

TYPED_TEST(ModelContract, ABrokenFileIsRefusedNamingIt) {
  const InverseModel& m = this->model();
  testing::ScratchDir dir;
  SaveModel(dir / "m.json", m, Provenance{});
  const std::string text = testing::ReadText(dir / "m.json");
  const std::string body = text.substr(0, text.find("\"model\""));
  const std::vector<std::string> broken = {
      text.substr(0, text.size() / 2),                         // torn
      body + "\"model\": {}\n}\n",                             // an empty body
      body + "\"model\": {\"network\": [1, 2]}\n}\n",          // a body of the wrong shape
  };
  for (std::size_t i = 0; i < broken.size(); ++i) {
    testing::WriteText(dir / "bad.json", broken[i]);
    try {
      LoadModel(dir / "bad.json");
      ADD_FAILURE() << m.kind() << ": broken file " << i << " loaded";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput) << m.kind() << " " << i;
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << m.kind() << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace softik
