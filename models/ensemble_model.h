// EnsembleModel (kind "ensemble"): K BP inverse networks (different seeds;
// by default every member on every training pair, optionally on bootstrap
// samples of them, solvers/train_beyond.h) whose mean is the prediction and
// whose spread is a per-chamber uncertainty in kPa.
// Targets whose uncertainty exceeds the largest seen on the training tips are
// flagged: the ensemble is extrapolating there.
//
//   EnsembleModel& e = ...;                       // LoadModel or TrainEnsemble
//   EnsemblePrediction u = e.PredictWithUncertainty(tip_mm);
//   if (u.high_uncertainty) ...                    // u.uncertainty_kpa per chamber
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/dataset.h"
#include "models/bp_network.h"
#include "models/inverse_model.h"

namespace softik {

struct EnsemblePrediction {
  Prediction prediction;               // mean of the members, through the limits policy
  Vec3 uncertainty_kpa = Vec3::Zero();  // sample standard deviation of the members per chamber
  bool high_uncertainty = false;       // max chamber uncertainty > flag_threshold_kpa()
};

class EnsembleModel final : public InverseModel {
 public:
  // `members`: at least two networks tip (mm) -> pressures (kPa);
  // `flag_threshold_kpa` >= 0. Throws an input Error otherwise.
  EnsembleModel(std::vector<BpNetwork> members, double flag_threshold_kpa,
                const PressureLimits& limits);

  std::string_view kind() const override { return "ensemble"; }
  std::string name() const override;  // "ensemble 5 x BP 3-13-3"
  const std::vector<BpNetwork>& members() const { return members_; }
  double flag_threshold_kpa() const { return flag_threshold_kpa_; }

  // Mean prediction with its spread. The spread is of the raw member outputs
  // (before the limits); the prediction obeys limits().
  EnsemblePrediction PredictWithUncertainty(const Vec3& tip_mm) const;
  // Spread only: sample standard deviation of the members' pressures, kPa.
  Vec3 Uncertainty(const Vec3& tip_mm) const;

  // Body: {"flag_threshold_kpa", "members": [BpNetwork::ToJson, ...]}.
  void SaveBody(nlohmann::json* body) const override;
  static std::unique_ptr<EnsembleModel> FromBody(const nlohmann::json& body,
                                                 const PressureLimits& limits,
                                                 const std::string& path);

 protected:
  Raw PredictRaw(const Vec3& tip_mm) const override;

 private:
  // Mean and sample standard deviation of the members' outputs.
  void Moments(const Vec3& tip_mm, Vec3* mean, Vec3* stddev) const;

  std::vector<BpNetwork> members_;
  double flag_threshold_kpa_;
};

// Writes `softik predict`'s pressures.csv (DATA.md) for an ensemble with two
// extra columns: uncertainty_kpa (the largest chamber's spread) and flag
// ("high-uncertainty" or "ok"); status keeps DATA.md's values. A t_s column
// is kept when every target has one. Atomic.
void WriteEnsemblePredictions(const std::string& path, const EnsembleModel& model,
                              const std::vector<Target>& targets,
                              const std::vector<std::string>& comments);
// The text WriteEnsemblePredictions writes.
std::string FormatEnsemblePredictions(const EnsembleModel& model, const std::vector<Target>& targets,
                                      const std::vector<std::string>& comments);

}  // namespace softik
