// The offline rig of a study on recorded data (`softik study paper --data`
// without --rig): a forward surrogate fitted to recorded samples, behind the
// Rig interface, so that the study's drives, closed loops and scores run as
// on a rig and give offline estimates of what the actuator the data came from
// would show. Nothing is commanded anywhere.
//
// Two forms, chosen by the data:
//  - "play + spline" (every row has the sensors' pressures, m1_kpa ...):
//    Prandtl-Ishlinskii play operators per chamber, commanded -> sensed
//    pressure along the command history (the valves' hysteresis), then a
//    smoothing tensor-product spline from the operators' output to the tip;
//  - "spline" (no sensed pressures): a smoothing spline from the commanded
//    pressures to the tip, without hysteresis.
// The play operators here use a wider width grid than the bp-hysteresis
// model's (SurrogateWidths), so the surrogate is not that model's own valve
// model. MeasureTip adds Gaussian noise with the repetitions' spread (the
// tips measured for one command, pooled per axis; none without `rep`), from
// its own seeded stream; TrueTip is the surrogate's tip without it.
//
//   auto rig = SurrogateRig::Fit(samples, use, limits, SurrogateOptions{});
//   std::vector<RunRow> run = Drive(model, *rig, targets, DriveOptions{});
//   SurrogateAccuracy a = SurrogateAccuracyOn(*rig, samples, held_out);
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "hw/rig.h"
#include "hw/sim_random.h"
#include "models/hysteresis_model.h"
#include "models/spline_model.h"

namespace softik {

struct SurrogateOptions {
  std::uint64_t seed = 1;  // the measurement noise's stream
  int threads = 1;         // the spline's cross-validation; same result for any count
  std::string label;       // where the samples came from, for Describe()
};

// What was fitted, for reports.
struct SurrogateFit {
  std::string form;         // "play + spline" or "spline"
  std::size_t rows = 0;     // rows fitted
  std::size_t points = 0;   // distinct spline inputs
  double smoothing = 0.0;   // the spline's chosen penalty weight
  std::string cross_validation;
  double cv_rms_mm = 0.0;   // the chosen candidate's cross-validated RMS
  double fit_rms_mm = 0.0;  // RMS over the fitted points
  double play_rms_kpa = 0.0, plain_rms_kpa = 0.0;  // sensed - operators', sensed - commanded ("play + spline")
  double max_width_kpa = 0.0;  // the widest operator's half-width before scaling ("play + spline")
  Vec3 noise_sd_mm = Vec3::Zero();  // per axis, from the repetitions
  std::size_t noise_points = 0;     // commands with 2 or more repetitions
};

// The play operators' half-widths the surrogate fits: 0, then 0.25 kPa up to
// `max_kpa` (one of kSurrogateMaxWidths), scaled up for limits wider than
// 200 kPa. Fit chooses max_kpa by cross-validation over the repetitions.
inline constexpr std::array<double, 4> kSurrogateMaxWidths = {2.0, 4.0, 8.0, 16.0};
std::vector<double> SurrogateWidths(const PressureLimits& limits, double max_kpa);

class SurrogateRig final : public Rig {
 public:
  // Fits to the rows with use[n] true of `samples`, taken in collection order
  // (the play operators run through every row from vented, and back to
  // vented at each change of `rep`, as hw/collect vents between passes).
  // Throws an input Error when the rows cannot determine the surrogate
  // (FitSplineForward's and FitPlayOperators' refusals, naming the file).
  static std::unique_ptr<SurrogateRig> Fit(const SampleFile& samples, const std::vector<bool>& use,
                                           const PressureLimits& limits, const SurrogateOptions& options);

  const PressureLimits& limits() const override { return limits_; }
  // The surrogate's distance from base to tip, vented.
  double length_at_rest_mm() const override { return rest_length_mm_; }
  // "offline surrogate (play + spline) of LABEL: 1080 rows, noise sd 0.12/0.11/0.05 mm, seed 1"
  std::string Describe() const override;
  // The operators' output (the pressures the surrogate takes the chambers to
  // be at), kPa.
  Vec3 ReadPressures() override { return realised_kpa_; }
  Vec3 MeasureTip() override;
  std::optional<Vec3> TrueTip() const override { return tip_mm_; }
  void Vent() override;
  bool Replay(const Vec3& p_kpa) override;
  double ElapsedSeconds() const override { return time_s_; }

  // The tip for commanded pressures `p_kpa` with every operator settled
  // there (no history, no noise), mm: the reachability oracle.
  Vec3 SteadyTip(const Vec3& p_kpa) const;
  // The tips for the rows of `samples` (the operators run along all of them
  // in order, as in Fit), mm.
  std::vector<Vec3> RowTips(const SampleFile& samples) const;
  const SurrogateFit& fit() const { return fit_; }

 protected:
  void DoSetPressures(const Vec3& p_kpa) override;

 private:
  SurrogateRig(const PressureLimits& limits, std::optional<PlayOperators> play,
               std::unique_ptr<SplineForwardModel> spline, SurrogateFit fit, const SurrogateOptions& options,
               double step_s);
  Vec3 Realise(const Vec3& command_kpa, PlayOperators::State* state) const;

  PressureLimits limits_;
  std::optional<PlayOperators> play_;
  std::unique_ptr<SplineForwardModel> spline_;
  SurrogateFit fit_;
  std::string label_;
  std::uint64_t seed_ = 1;
  SimRandom rng_;
  double step_s_ = 1.0;
  PlayOperators::State state_;
  Vec3 realised_kpa_ = Vec3::Zero();
  Vec3 tip_mm_ = Vec3::Zero();
  double rest_length_mm_ = 0.0;
  double time_s_ = 0.0;
};

// The surrogate against measured tips: |surrogate - measured| over the rows
// with rows[n] true (RowTips, so the history is every row's).
struct SurrogateAccuracy {
  std::size_t rows = 0;
  double rms_mm = 0.0, mean_mm = 0.0, max_mm = 0.0;
};
SurrogateAccuracy SurrogateAccuracyOn(const SurrogateRig& rig, const SampleFile& samples,
                                      const std::vector<bool>& rows);

}  // namespace softik
