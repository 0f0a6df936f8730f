// A small rig with a known map for the beyond-the-paper tests: realised
// pressures follow the commands through one play operator per chamber
// (half-width play_kpa), the tip is a smooth known function of the realised
// pressures, and every command is recorded so tests can check the limits.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "hw/rig.h"
#include "models/inverse_model.h"

namespace softik::testing {

// Tip (mm) for realised pressures (kPa): bending away from each chamber,
// lengthening with the mean pressure, stiffening slightly with pressure.
inline Vec3 KnownTip(const Vec3& p_kpa) {
  const double a[3] = {std::numbers::pi / 2, 7 * std::numbers::pi / 6, 11 * std::numbers::pi / 6};
  Vec3 tip(0.0, 0.0, 200.0);
  const double stiffen = 1.0 / (1.0 + 0.002 * p_kpa.sum());
  for (int i = 0; i < 3; ++i) {
    tip[0] -= 0.25 * stiffen * p_kpa[i] * std::cos(a[i]);
    tip[1] -= 0.25 * stiffen * p_kpa[i] * std::sin(a[i]);
  }
  tip[2] += 0.04 * p_kpa.sum() - 0.0002 * (p_kpa - Vec3::Constant(p_kpa.mean())).squaredNorm();
  return tip;
}

class TestRig final : public Rig {
 public:
  explicit TestRig(double play_kpa = 0.0, double noise_mm = 0.0, PressureLimits limits = {})
      : limits_(limits), play_kpa_(play_kpa), noise_mm_(noise_mm), rng_(7) {}
  const PressureLimits& limits() const override { return limits_; }
  double length_at_rest_mm() const override { return 200.0; }
  std::string Describe() const override { return "test rig"; }
  Vec3 ReadPressures() override { return realised_; }
  Vec3 MeasureTip() override {
    std::normal_distribution<double> n(0.0, 1.0);
    Vec3 tip = KnownTip(realised_);
    if (noise_mm_ > 0.0) tip += noise_mm_ * Vec3(n(rng_), n(rng_), n(rng_));
    return tip;
  }
  void Vent() override { DoSetPressures(Vec3::Constant(limits_.safe_kpa())); }

  const std::vector<Vec3>& commands() const { return commands_; }
  const Vec3& realised() const { return realised_; }

 protected:
  void DoSetPressures(const Vec3& p_kpa) override {
    commands_.push_back(p_kpa);
    for (int i = 0; i < 3; ++i) {
      realised_[i] = std::clamp(realised_[i], p_kpa[i] - play_kpa_, p_kpa[i] + play_kpa_);
    }
  }

 private:
  PressureLimits limits_;
  double play_kpa_;
  double noise_mm_;
  std::mt19937_64 rng_;
  Vec3 realised_ = Vec3::Zero();
  std::vector<Vec3> commands_;
};

// An inverse model that knows only the linear part of KnownTip: biased by the
// stiffening, as a learnt model is by what it missed.
class LinearInverse final : public InverseModel {
 public:
  LinearInverse() : InverseModel(PressureLimits{}) {
    for (int c = 0; c < 3; ++c) {
      Vec3 e = Vec3::Zero();
      e[c] = 1.0;
      a_.col(c) = LinearPart(e) - LinearPart(Vec3::Zero());
    }
  }
  std::string_view kind() const override { return "test-linear"; }
  std::string name() const override { return "linear"; }
  void SaveBody(nlohmann::json*) const override {}

 protected:
  Raw PredictRaw(const Vec3& tip_mm) const override {
    Raw r;
    r.pressures_kpa = a_.fullPivLu().solve(tip_mm - LinearPart(Vec3::Zero()));
    return r;
  }

 private:
  static Vec3 LinearPart(const Vec3& p) {
    const double a[3] = {std::numbers::pi / 2, 7 * std::numbers::pi / 6,
                         11 * std::numbers::pi / 6};
    Vec3 tip(0.0, 0.0, 200.0);
    for (int i = 0; i < 3; ++i) {
      tip[0] -= 0.25 * p[i] * std::cos(a[i]);
      tip[1] -= 0.25 * p[i] * std::sin(a[i]);
    }
    tip[2] += 0.04 * p.sum();
    return tip;
  }
  Mat3 a_;
};

}  // namespace softik::testing
