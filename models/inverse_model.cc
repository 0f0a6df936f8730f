#include "models/inverse_model.h"

#include <optional>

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

// InverseModel's default path: cold, then warm from the previous command.
class InverseModel::WarmStartPath final : public InverseModel::PathState {
 public:
  explicit WarmStartPath(const InverseModel* model) : model_(model) {}
  Raw Next(const Vec3& tip_mm) override {
    return previous_ ? model_->PredictRawFrom(tip_mm, *previous_) : model_->PredictRaw(tip_mm);
  }
  void Commanded(const Vec3& pressures_kpa) override { previous_ = pressures_kpa; }

 private:
  const InverseModel* model_;
  std::optional<Vec3> previous_;
};

std::unique_ptr<InverseModel::PathState> InverseModel::StartPath() const {
  return std::make_unique<WarmStartPath>(this);
}

std::vector<Prediction> InverseModel::PredictPath(const std::vector<Vec3>& tips_mm) const {
  std::vector<Prediction> out;
  out.reserve(tips_mm.size());
  const std::unique_ptr<PathState> state = StartPath();
  for (const Vec3& tip : tips_mm) {
    const Raw raw = state->Next(tip);
    const Prediction p = ApplyLimits(limits_, raw.pressures_kpa, raw.reachable);
    state->Commanded(p.pressures_kpa);
    out.push_back(p);
  }
  return out;
}

std::optional<Mat3> InverseModel::Jacobian(const Vec3&) const { return std::nullopt; }

InverseModel::Raw InverseModel::PredictRawFrom(const Vec3& tip_mm, const Vec3&) const {
  return PredictRaw(tip_mm);
}

}  // namespace softik
