#include "models/inverse_model.h"

namespace softik {

Prediction InverseModel::Predict(const Vec3& tip_mm) const {
  const Raw raw = PredictRaw(tip_mm);
  return ApplyLimits(limits_, raw.pressures_kpa, raw.reachable);
}

std::vector<Prediction> InverseModel::PredictBatch(const std::vector<Vec3>& tips_mm) const {
  std::vector<Prediction> out;
  out.reserve(tips_mm.size());
  for (const auto& t : tips_mm) out.push_back(Predict(t));
  return out;
}

std::vector<Prediction> InverseModel::PredictPath(const std::vector<Vec3>& tips_mm) const {
  std::vector<Prediction> out;
  out.reserve(tips_mm.size());
  Vec3 previous = Vec3::Zero();
  for (std::size_t i = 0; i < tips_mm.size(); ++i) {
    const Raw raw = i == 0 ? PredictRaw(tips_mm[i]) : PredictRawFrom(tips_mm[i], previous);
    const Prediction p = ApplyLimits(limits_, raw.pressures_kpa, raw.reachable);
    previous = p.pressures_kpa;
    out.push_back(p);
  }
  return out;
}

InverseModel::Raw InverseModel::PredictRawFrom(const Vec3& tip_mm, const Vec3&) const {
  return PredictRaw(tip_mm);
}

}  // namespace softik
