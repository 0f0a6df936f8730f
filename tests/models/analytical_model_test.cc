// The analytical model (paper eqs. 11-22, NOTES.md errata): its material law,
// the constant-curvature kinematics near theta = 0 and along the axis, the
// exact forward model's Jacobian against finite differences and
// ceres::GradientChecker, forward/inverse round trips, the limits policy, and
// the model file.
#include "models/analytical_model.h"

#include <ceres/ceres.h>
#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "models/cc_kinematics.h"
#include "models/model_file.h"
#include "test_util.h"

namespace softik {
namespace {

constexpr double kRoundTripMm = 1e-9;

AnalyticalParameters Params(double cap_mm) {
  AnalyticalParameters p;
  p.k_per_mpa = 2.128;
  p.l0_mm = cap_mm > 0 ? 190.0 : 210.0;
  p.cap_mm = cap_mm;
  return p;
}

TEST(MaterialLaw, StretchInvertsEqs19To21) {
  for (double k : {0.5, 2.128, 10.0}) {
    for (double p_mpa = -2.0; p_mpa <= 2.0; p_mpa += 0.01) {
      const double lambda = cc::StretchFromPressureMpa(p_mpa, k);
      ASSERT_GT(lambda, 0.0);
      EXPECT_NEAR(cc::PressureMpaFromStretch(lambda, k), p_mpa, 1e-13) << k << " " << p_mpa;
    }
  }
  EXPECT_DOUBLE_EQ(cc::StretchFromPressureMpa(0.0, 2.128), 1.0);
}

TEST(MaterialLaw, JetDerivativeOfNewtonSolveIsImplicitDerivative) {
  using J = ceres::Jet<double, 1>;
  for (double p_mpa : {-0.5, 0.0, 0.1, 0.2, 1.0}) {
    const J lambda = cc::StretchFromPressureMpa(J(p_mpa, 0), J(2.128));
    const double l = lambda.a;
    EXPECT_NEAR(lambda.v[0], 2.128 / (1.0 + 3.0 / std::pow(l, 4)), 1e-12);
  }
}

TEST(MaterialLaw, LengthAndPressureInKpa) {
  const AnalyticalParameters p = Params(0);
  // 200 kPa = 0.2 MPa: l/l0 - (l0/l)^3 = 0.4256.
  const double l = AnalyticalLengthMm(p, 200.0);
  const double lambda = l / p.l0_mm;
  EXPECT_NEAR(lambda - std::pow(lambda, -3), 2.128 * 0.2, 1e-12);
  EXPECT_NEAR(AnalyticalPressureKpa(p, l), 200.0, 1e-9);
  EXPECT_TRUE(std::isnan(AnalyticalPressureKpa(p, 0.0)));
  double dl_dp = 0;
  AnalyticalLengthMm(p, 100.0, &dl_dp);
  const double h = 1e-4;
  EXPECT_NEAR(dl_dp, (AnalyticalLengthMm(p, 100.0 + h) - AnalyticalLengthMm(p, 100.0 - h)) / (2 * h),
              1e-8);
}

TEST(Kinematics, SeriesAndClosedFormsAgreeAtTheSwitch) {
  const double s = cc::kSeriesBelowThetaSq;
  const double t = std::sqrt(s);
  EXPECT_NEAR(cc::internal::Horner(cc::internal::kSinc, s), std::sin(t) / t, 1e-15);
  EXPECT_NEAR(cc::internal::Horner(cc::internal::kVers, s), (1 - std::cos(t)) / s, 1e-15);
  EXPECT_NEAR(cc::SinOverThetaDs(s * (1 - 1e-12)), cc::SinOverThetaDs(s * (1 + 1e-12)), 1e-13);
  EXPECT_NEAR(cc::VersOverThetaSqDs(s * (1 - 1e-12)), cc::VersOverThetaSqDs(s * (1 + 1e-12)),
              1e-13);
  EXPECT_DOUBLE_EQ(cc::SinOverTheta(0.0), 1.0);
  EXPECT_DOUBLE_EQ(cc::VersOverThetaSq(0.0), 0.5);
}

TEST(Kinematics, ChamberOneAloneBendsTowardsMinusY) {
  const Vec3 tip = AnalyticalTipMm(Params(0), Vec3(100, 0, 0));
  EXPECT_NEAR(tip.x(), 0.0, 1e-9);
  EXPECT_LT(tip.y(), -1.0);
  const Vec3 tip2 = AnalyticalTipMm(Params(0), Vec3(0, 100, 0));  // a_2 = 210 deg
  EXPECT_NEAR(std::atan2(tip2.y(), tip2.x()), std::atan2(0.5, 0.8660254037844386), 1e-9);
}

TEST(Kinematics, EqualPressuresElongateAlongTheAxis) {
  for (double cap : {0.0, 20.0}) {
    const AnalyticalParameters p = Params(cap);
    const Vec3 tip = AnalyticalTipMm(p, Vec3(120, 120, 120));
    EXPECT_NEAR(tip.x(), 0.0, 1e-12);
    EXPECT_NEAR(tip.y(), 0.0, 1e-12);
    EXPECT_NEAR(tip.z(), AnalyticalLengthMm(p, 120) + cap, 1e-9);
  }
}

TEST(Kinematics, CorrectedEq18GivesTheBendingRadius) {
  const double l[3] = {230.0, 215.0, 221.0};
  const double d = 10.0;
  const double sum = l[0] + l[1] + l[2];
  const double r_eq18 =
      d * sum /
      (2.0 * std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2] - l[0] * l[1] - l[1] * l[2] -
                       l[0] * l[2]));
  double tip[3];
  cc::TipFromLengths(l, d, 0.0, tip);
  // Chord geometry: for an arc of radius R through the origin tangent to z,
  // R = (r^2 + z^2) / (2 r).
  const double r = std::hypot(tip[0], tip[1]);
  EXPECT_NEAR((r * r + tip[2] * tip[2]) / (2.0 * r), r_eq18, 1e-9);
}

TEST(Kinematics, InverseMatchesPaperEqs11To17AwayFromTheAxis) {
  // Away from theta = 0 and x = 0 the paper's own formulas hold.
  const double x = 12.0, y = -25.0, z = 195.0, d = 10.0;
  const double phi = std::atan(y / x);  // eq. (11)
  const double c2 = std::cos(phi) * std::cos(phi);
  const double theta = std::acos((z * z * c2 - x * x) / (z * z * c2 + x * x));  // eq. (12)
  const double l = z * theta / std::sin(theta);                              // eq. (13)
  // The bending plane through (x, y): phi or phi + pi, whichever points at the tip.
  const double phi_tip = std::atan2(y, x);
  const double a[3] = {M_PI / 2, 7 * M_PI / 6, 11 * M_PI / 6};
  const double tip[3] = {x, y, z};
  double lengths[3];
  ASSERT_TRUE(cc::LengthsFromTip(tip, d, 0.0, lengths));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(lengths[i], l - theta * d * std::cos(a[i] - phi_tip), 1e-9);  // eqs. (15)-(17)
  }
  (void)phi;
}

// Pressures over and beyond the limits, including equal pressures (theta = 0)
// and nearly equal ones (theta -> 0).
std::vector<Vec3> PressureSet() {
  std::vector<Vec3> ps;
  const double levels[] = {-40, 0, 1e-9, 1e-6, 0.01, 40, 99.999999, 100, 160, 200, 260};
  for (double a : levels)
    for (double b : levels)
      for (double c : {0.0, 100.0, 200.0, 1e-7}) ps.emplace_back(a, b, c);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 200.0);
  for (int i = 0; i < 300; ++i) ps.emplace_back(u(rng), u(rng), u(rng));
  return ps;
}

class RoundTrip : public ::testing::TestWithParam<double> {};

TEST_P(RoundTrip, ForwardThenInverseThenForward) {
  const AnalyticalParameters p = Params(GetParam());
  double worst_mm = 0.0, worst_kpa = 0.0;
  for (const Vec3& pk : PressureSet()) {
    const Vec3 tip = AnalyticalTipMm(p, pk);
    bool ok = false;
    const Vec3 back = AnalyticalPressuresKpa(p, tip, &ok);
    ASSERT_TRUE(ok) << pk.transpose();
    worst_kpa = std::max(worst_kpa, (back - pk).cwiseAbs().maxCoeff());
    worst_mm = std::max(worst_mm, (AnalyticalTipMm(p, back) - tip).norm());
  }
  EXPECT_LT(worst_mm, kRoundTripMm);
  EXPECT_LT(worst_kpa, 1e-7);
}

TEST_P(RoundTrip, InverseThenForwardOverTheWorkspaceAndAlongTheAxis) {
  const AnalyticalParameters p = Params(GetParam());
  std::vector<Vec3> targets;
  for (double z = 180; z <= 260; z += 20) {
    targets.emplace_back(0, 0, z);          // on the axis
    targets.emplace_back(0, 1e-12, z);      // theta -> 0
    targets.emplace_back(1e-9, -1e-9, z);
    targets.emplace_back(0, -30, z);        // x = 0 (eq. 14's case)
    targets.emplace_back(0, 25, z);
    targets.emplace_back(1e-3, 0, z);
    for (double r : {0.1, 5.0, 20.0, 45.0}) {
      for (int k = 0; k < 12; ++k) {
        const double phi = k * M_PI / 6 + 0.01;
        targets.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
      }
    }
  }
  double worst = 0;
  for (const Vec3& t : targets) {
    bool ok = false;
    const Vec3 pk = AnalyticalPressuresKpa(p, t, &ok);
    ASSERT_TRUE(ok) << t.transpose();
    worst = std::max(worst, (AnalyticalTipMm(p, pk) - t).norm());
  }
  EXPECT_LT(worst, kRoundTripMm);
}

INSTANTIATE_TEST_SUITE_P(Cap, RoundTrip, ::testing::Values(0.0, 20.0));

class ForwardJacobian : public ::testing::TestWithParam<double> {};

TEST_P(ForwardJacobian, MatchesCentralDifferences) {
  const AnalyticalParameters p = Params(GetParam());
  for (const Vec3& pk : PressureSet()) {
    Mat3 j;
    AnalyticalTipMm(p, pk, &j);
    const double h = 1e-3;
    for (int c = 0; c < 3; ++c) {
      Vec3 a = pk, b = pk;
      a[c] += h;
      b[c] -= h;
      const Vec3 fd = (AnalyticalTipMm(p, a) - AnalyticalTipMm(p, b)) / (2 * h);
      EXPECT_LT((j.col(c) - fd).norm(), 1e-7 + 1e-6 * fd.norm()) << pk.transpose() << " col " << c;
    }
  }
}

// The templated kinematics under ceres::Jet agree with the analytic Jacobian.
struct TemplatedForward {
  AnalyticalParameters p;
  template <typename T>
  bool operator()(const T* pk, T* tip) const {
    T l[3];
    for (int i = 0; i < 3; ++i) {
      l[i] = T(p.l0_mm) * cc::StretchFromPressureMpa(pk[i] / T(1000.0), T(p.k_per_mpa));
    }
    cc::TipFromLengths(l, T(p.d_mm), T(p.cap_mm), tip);
    return true;
  }
};

TEST_P(ForwardJacobian, MatchesJetAutodiff) {
  const AnalyticalParameters p = Params(GetParam());
  ceres::AutoDiffCostFunction<TemplatedForward, 3, 3> cost(new TemplatedForward{p});
  for (const Vec3& pk : PressureSet()) {
    const double* params[] = {pk.data()};
    double res[3], jac[9];
    double* jacs[] = {jac};
    ASSERT_TRUE(cost.Evaluate(params, res, jacs));
    Mat3 j;
    const Vec3 tip = AnalyticalTipMm(p, pk, &j);
    EXPECT_LT((Vec3(res[0], res[1], res[2]) - tip).norm(), 1e-12);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(jac[r * 3 + c], j(r, c), 1e-10) << pk.transpose();
  }
}

// The analytic Jacobian as a Ceres cost, for ceres::GradientChecker.
class AnalyticForwardCost : public ceres::SizedCostFunction<3, 3> {
 public:
  explicit AnalyticForwardCost(const AnalyticalParameters& p) : p_(p) {}
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    Mat3 j;
    const Vec3 tip = AnalyticalTipMm(p_, Vec3(x[0][0], x[0][1], x[0][2]), &j);
    for (int i = 0; i < 3; ++i) residuals[i] = tip[i];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) jacobians[0][r * 3 + c] = j(r, c);
    }
    return true;
  }

 private:
  AnalyticalParameters p_;
};

TEST_P(ForwardJacobian, PassesCeresGradientChecker) {
  const AnalyticalParameters p = Params(GetParam());
  AnalyticForwardCost cost(p);
  ceres::NumericDiffOptions nd;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(&cost, no_manifolds, nd);
  for (const Vec3& pk : {Vec3(0, 0, 0), Vec3(50, 50, 50), Vec3(200, 0, 0), Vec3(10, 120, 190),
                         Vec3(200, 200, 0), Vec3(100, 100.001, 100)}) {
    const double* params[] = {pk.data()};
    // No ProbeResults here: it holds Eigen matrices allocated inside Ceres,
    // which an AddressSanitizer build of this file would free with Eigen's
    // handmade aligned free (Eigen disables glibc's aligned malloc under ASan).
    EXPECT_TRUE(checker.Probe(params, 1e-6, nullptr)) << pk.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(Cap, ForwardJacobian, ::testing::Values(0.0, 20.0));

TEST(AnalyticalInverseModel, ObeysTheLimits) {
  const PressureLimits limits{0.0, 200.0};
  for (double cap : {0.0, 20.0}) {
    AnalyticalInverseModel model(Params(cap), limits);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> xy(-150, 150), z(-300, 500);
    for (int i = 0; i < 2000; ++i) {
      const Prediction pr = model.Predict(Vec3(xy(rng), xy(rng), z(rng)));
      EXPECT_TRUE(limits.Contains(pr.pressures_kpa));
    }
    // Far beyond reach along the axis: needs more than 200 kPa, clamped.
    Prediction far = model.Predict(Vec3(0, 0, 400));
    EXPECT_EQ(far.status, PredictionStatus::kClamped);
    EXPECT_EQ(far.pressures_kpa, Vec3::Constant(200.0));
    // Shorter than at rest: needs vacuum, clamped to 0 kPa.
    Prediction shorter = model.Predict(Vec3(0, 0, 150));
    EXPECT_EQ(shorter.status, PredictionStatus::kClamped);
    EXPECT_EQ(shorter.pressures_kpa, Vec3::Zero());
    // Behind the base (theta >= pi) or not finite: unreachable, vented.
    EXPECT_EQ(model.Predict(Vec3(0, 0, -50)).status, PredictionStatus::kUnreachable);
    EXPECT_EQ(model.Predict(Vec3(NAN, 0, 200)).status, PredictionStatus::kUnreachable);
    EXPECT_EQ(model.Predict(Vec3(0, 0, -50)).pressures_kpa, Vec3::Zero());
    // A target the model reaches inside the limits is ok and exact.
    const Vec3 p_true(40, 120, 80);
    const Prediction ok = model.Predict(AnalyticalTipMm(Params(cap), p_true));
    EXPECT_EQ(ok.status, PredictionStatus::kOk);
    EXPECT_LT((ok.pressures_kpa - p_true).norm(), 1e-8);
  }
}

TEST(AnalyticalInverseModel, ChambersThatWouldVanishGetTheLowerLimit) {
  // Close to the base and far off the axis: chamber 1 would need a negative
  // length (theta d > l).
  const PressureLimits limits{-50.0, 200.0};
  AnalyticalInverseModel model(Params(0), limits);
  const Prediction p = model.Predict(Vec3(0, 5, 1));
  EXPECT_EQ(p.status, PredictionStatus::kUnreachable);
  EXPECT_TRUE(limits.Contains(p.pressures_kpa));
  EXPECT_DOUBLE_EQ(p.pressures_kpa.minCoeff(), -50.0);
}

TEST(AnalyticalParameters, Validation) {
  std::string why;
  EXPECT_TRUE(AnalyticalParameters{}.IsValid(&why)) << why;
  AnalyticalParameters p;
  p.k_per_mpa = 0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_NE(why.find("k_per_mpa"), std::string::npos);
  p = {};
  p.cap_mm = -1;
  EXPECT_FALSE(p.IsValid(&why));
  p = {};
  p.l0_mm = NAN;
  EXPECT_FALSE(p.IsValid(&why));
  p = {};
  EXPECT_TRUE(p.IsValid(&why));
  EXPECT_TRUE(std::isnan(p.mu0_mpa()));  // areas unknown by default: no rig's values assumed
  p.chamber_area_mm2 = 60;
  EXPECT_FALSE(p.IsValid(&why));  // one area without the other
  p.projected_area_mm2 = 500;
  EXPECT_TRUE(p.IsValid(&why));
  EXPECT_NEAR(p.mu0_mpa(), 60.0 / (p.k_per_mpa * 500.0), 1e-12);
  EXPECT_THROW(AnalyticalInverseModel(AnalyticalParameters{0, 1, 1}, PressureLimits{}), Error);
}

TEST(AnalyticalParameters, Mu0ByEq22) {
  AnalyticalParameters p;
  p.k_per_mpa = 2.128;
  p.chamber_area_mm2 = 2.547;
  p.projected_area_mm2 = 1.0;
  EXPECT_NEAR(p.mu0_mpa(), 1.197, 1e-3);  // NOTES.md erratum 6
}

TEST(AnalyticalModelFile, SavesAndLoads) {
  testing::ScratchDir dir;
  const PressureLimits limits{0.0, 180.0};
  AnalyticalInverseModel model(Params(20.0), limits);
  SaveModel(dir / "a.json", model, Provenance{});
  const LoadedModel loaded = LoadModel(dir / "a.json");
  ASSERT_EQ(loaded.model->kind(), "analytical");
  EXPECT_EQ(loaded.model->limits().max_kpa, 180.0);
  const auto& back = dynamic_cast<const AnalyticalInverseModel&>(*loaded.model);
  EXPECT_EQ(back.parameters().cap_mm, 20.0);
  EXPECT_EQ(back.parameters().l0_mm, 190.0);
  const Vec3 t(3, -20, 205);
  EXPECT_EQ(loaded.model->Predict(t).pressures_kpa, model.Predict(t).pressures_kpa);

  // A body with a bad member is refused with the file's name.
  std::string text = testing::ReadText(dir / "a.json");
  const auto pos = text.find("\"k_per_mpa\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 11, "\"k_per_mpX\"");
  testing::WriteText(dir / "bad.json", text);
  try {
    LoadModel(dir / "bad.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("k_per_mpa"), std::string::npos);
  }
}

// Envelope members of the wrong type (found by fuzz_model_file: "format" an
// object made nlohmann throw a type_error past LoadModel) are input errors
// naming the file, and the member where it has a JSON pointer.
TEST(AnalyticalModelFile, EnvelopeMembersOfTheWrongTypeAreInputErrors) {
  testing::ScratchDir dir;
  SaveModel(dir / "a.json", AnalyticalInverseModel(Params(0.0), PressureLimits{}), Provenance{});
  const nlohmann::json good = nlohmann::json::parse(testing::ReadText(dir / "a.json"));
  const auto refused = [&](nlohmann::json j, const std::string& needle) {
    testing::WriteText(dir / "bad.json", j.dump());
    try {
      LoadModel(dir / "bad.json");
      ADD_FAILURE() << "loaded: " << j.dump();
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  nlohmann::json j = good;
  j["format"] = {{"min_kpa", 0.0}};
  refused(j, "not a softik model file");
  j = good;
  j["format"] = 7;
  refused(j, "not a softik model file");
  for (const char* key : {"data_path", "data_sha256", "softik_version", "git_revision"}) {
    j = good;
    j["provenance"][key] = {{"x", 1}};
    refused(j, std::string("/provenance/") + key);
  }
  j = good;
  j["provenance"]["seed"] = "seven";
  refused(j, "/provenance/seed");
  j = good;
  j["provenance"]["seed"] = -1;
  refused(j, "/provenance/seed");
}

// A body turned about its axis: the tips turn with it, the inverse undoes
// the turn, the Jacobian turns too, and the model file keeps the angle.
TEST(AnalyticalRotation, TurnsTheTipsAndTheirInverse) {
  const AnalyticalParameters plain = Params(0.0);
  AnalyticalParameters turned = plain;
  turned.rotation_deg = 30.0;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  double worst_kpa = 0.0;
  for (const Vec3& pk : PressureSet()) {
    const Vec3 a = AnalyticalTipMm(plain, pk);
    Mat3 j;
    const Vec3 b = AnalyticalTipMm(turned, pk, &j);
    EXPECT_LT((b - Vec3(c * a.x() - s * a.y(), s * a.x() + c * a.y(), a.z())).norm(), 1e-9);
    bool ok = false;
    const Vec3 back = AnalyticalPressuresKpa(turned, b, &ok);
    ASSERT_TRUE(ok) << pk.transpose();
    worst_kpa = std::max(worst_kpa, (back - pk).cwiseAbs().maxCoeff());
    const double h = 1e-3;
    for (int k = 0; k < 3; ++k) {
      Vec3 lo = pk, hi = pk;
      lo[k] -= h;
      hi[k] += h;
      const Vec3 fd = (AnalyticalTipMm(turned, hi) - AnalyticalTipMm(turned, lo)) / (2 * h);
      EXPECT_LT((j.col(k) - fd).norm(), 1e-7 + 1e-6 * fd.norm()) << pk.transpose() << " col " << k;
    }
  }
  EXPECT_LT(worst_kpa, 1e-7);
  // Chamber 1 alone bends the tip away from it: towards -y on DATA.md's
  // placement, towards 270 + 30 deg here.
  const Vec3 bent = AnalyticalTipMm(turned, Vec3(150, 0, 0));
  EXPECT_NEAR(std::atan2(bent.y(), bent.x()) * 180 / M_PI, -60.0, 1e-6);

  std::string why;
  turned.rotation_deg = 400;
  EXPECT_FALSE(turned.IsValid(&why));
  EXPECT_NE(why.find("rotation_deg"), std::string::npos);
  turned.rotation_deg = NAN;
  EXPECT_FALSE(turned.IsValid(&why));

  testing::ScratchDir dir;
  turned.rotation_deg = -90.0;
  SaveModel(dir / "r.json", AnalyticalInverseModel(turned, PressureLimits{}), Provenance{});
  const LoadedModel loaded = LoadModel(dir / "r.json");
  const auto& back = dynamic_cast<const AnalyticalInverseModel&>(*loaded.model);
  EXPECT_EQ(back.parameters().rotation_deg, -90.0);
  EXPECT_NE(back.name().find("rotation=-90 deg"), std::string::npos) << back.name();
  // An unturned body's file has no rotation member (files from before it load alike).
  SaveModel(dir / "p.json", AnalyticalInverseModel(plain, PressureLimits{}), Provenance{});
  EXPECT_EQ(testing::ReadText(dir / "p.json").find("rotation_deg"), std::string::npos);
  EXPECT_EQ(dynamic_cast<const AnalyticalInverseModel&>(*LoadModel(dir / "p.json").model).parameters().rotation_deg,
            0.0);
}

TEST(AnalyticalForwardModel, SavesAndLoadsItsBody) {
  AnalyticalForwardModel fwd(Params(0));
  nlohmann::json body;
  fwd.SaveBody(&body);
  auto back = LoadForwardModel("analytical", body, "x.json");
  EXPECT_EQ(back->kind(), "analytical");
  EXPECT_EQ(back->Tip(Vec3(10, 20, 30)), fwd.Tip(Vec3(10, 20, 30)));
  EXPECT_THROW(LoadForwardModel("nonsense", body, "x.json"), Error);
}

}  // namespace
}  // namespace softik
