// Shared fixtures of the studies tests: synthetic pairs from the analytical
// forward model and a deterministic in-memory rig.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "hw/rig.h"
#include "models/analytical_model.h"

namespace softik::testing {

// The paper's 6x6x6 grid (0..200 kPa step 40) with tips from the analytical
// forward model of `params`.
inline Pairs AnalyticalGridPairs(const AnalyticalParameters& params = {}) {
  Pairs pairs;
  for (int a = 0; a <= 200; a += 40) {
    for (int b = 0; b <= 200; b += 40) {
      for (int c = 0; c <= 200; c += 40) {
        const Vec3 p(a, b, c);
        pairs.pressures_kpa.push_back(p);
        pairs.tips_mm.push_back(AnalyticalTipMm(params, p));
        pairs.repetitions.push_back(1);
      }
    }
  }
  return pairs;
}

// A rig whose tip is the analytical forward model's, plus a fixed offset; it
// records every command.
class AnalyticalRig final : public Rig {
 public:
  explicit AnalyticalRig(PressureLimits limits = {}, Vec3 offset_mm = Vec3::Zero())
      : limits_(limits), offset_mm_(offset_mm) {}
  const PressureLimits& limits() const override { return limits_; }
  double length_at_rest_mm() const override { return 210.0; }
  std::string Describe() const override { return "analytical-test-rig"; }
  Vec3 ReadPressures() override { return p_; }
  Vec3 MeasureTip() override { return AnalyticalTipMm(params_, p_) + offset_mm_; }
  void Vent() override { p_ = Vec3::Constant(limits_.safe_kpa()); ++vents_; }
  const std::vector<Vec3>& commands() const { return commands_; }
  int vents() const { return vents_; }

 protected:
  void DoSetPressures(const Vec3& p_kpa) override {
    p_ = p_kpa;
    commands_.push_back(p_kpa);
  }

 private:
  PressureLimits limits_;
  Vec3 offset_mm_;
  AnalyticalParameters params_;
  Vec3 p_ = Vec3::Zero();
  std::vector<Vec3> commands_;
  int vents_ = 0;
};

}  // namespace softik::testing
