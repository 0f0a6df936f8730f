// Training of the models beyond the paper: the ensemble of BP
// networks (models/ensemble_model.h) and the hysteresis-aware inverse
// (models/hysteresis_model.h), both built on TrainBpNetwork so they share the
// plain BP network's trainer and options. Deterministic in the seed; free of
// Ceres headers.
//
//   auto e = TrainEnsemble(train_pairs, EnsembleOptions{}, trainer_options, limits, &s);
//   auto h = TrainHysteresisModel(WithHistory(samples, limits), HysteresisOptions{},
//                                 trainer_options, limits, &hs);
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "solvers/trainer.h"

namespace softik {

struct EnsembleOptions {
  int members = 5;         // networks in the ensemble (>= 2)
  // false: every member trains on every pair; the members differ by their
  // initialisations. true: each member trains on a seeded bootstrap sample
  // of the pairs (softik's ensembles before this option), which leaves about
  // 37 % of the distinct pairs out of each member.
  bool bootstrap = false;
  int num_threads = 1;     // members in parallel; never changes the result
  bool IsValid(std::string* error) const;
};

struct EnsembleSummary {
  int members = 0;
  double flag_threshold_kpa = 0.0;   // largest training-tip spread (the flag level)
  std::vector<double> member_mse;    // each member's final training MSE (standardised)
  double seconds = 0.0;              // wall time
};

// Member k trains with `base` seeded from (base.seed, k) on every pair, or,
// with options.bootstrap, on a bootstrap sample drawn from the same seed.
// Throws an input Error on invalid options or data. `summary` may be null.
std::unique_ptr<EnsembleModel> TrainEnsemble(const Pairs& train, const EnsembleOptions& options,
                                             const TrainerOptions& base,
                                             const PressureLimits& limits,
                                             EnsembleSummary* summary);

// One sample with where the actuator came from.
struct HistorySample {
  Vec3 commanded_kpa = Vec3::Zero();
  Vec3 previous_kpa = Vec3::Zero();  // per chamber, the last different commanded pressure
  Vec3 tip_mm = Vec3::Zero();
};

// The rows of `file` in collection order with their history: for each
// chamber, the last earlier commanded pressure that differs from this row's
// (repetitions of one command keep the direction of the move before them);
// vented (limits.safe_kpa()) before the first change and at every change of
// `rep` (hw/collect's grid vents between passes).
std::vector<HistorySample> WithHistory(const SampleFile& file, const PressureLimits& limits);

struct HysteresisOptions {
  // Candidate switching steps delta (kPa); the one whose direction term best
  // explains the first fit's residuals is kept.
  std::vector<double> delta_candidates_kpa = {0.5, 1.0, 2.0, 4.0, 8.0};
  int alternations = 3;  // fit f, fit h, refit f ... (>= 1)
  // One offset for all three chambers (the same valves): a grid visited with
  // p1 slowest moves chamber 1 in one direction only, so its own offset is
  // not identifiable from it. false: one offset per chamber.
  bool shared_offset = true;
  bool IsValid(std::string* error) const;
};

struct HysteresisSummary {
  Vec3 offset_kpa = Vec3::Zero();
  double delta_kpa = 0.0;
  double final_mse = 0.0;       // the network's last training MSE (standardised)
  double residual_rms_kpa = 0.0;  // command residual of the whole model on the rows
  double plain_rms_kpa = 0.0;     // the same without the direction term (h = 0)
  int rows = 0;
  double seconds = 0.0;
};

// Fits f (tip -> realised pressures) and h, delta by alternation: targets
// c - h tanh((c - q)/delta) train f with `trainer` options; h is then the
// least-squares fit (h >= 0, shared or per chamber) of c - f(tip) on
// tanh((c - q)/delta).
std::unique_ptr<HysteresisModel> TrainHysteresisModel(const std::vector<HistorySample>& rows,
                                                      const HysteresisOptions& options,
                                                      const TrainerOptions& trainer,
                                                      const PressureLimits& limits,
                                                      HysteresisSummary* summary);

// The play form (models/hysteresis_model.h): Prandtl-Ishlinskii operators of
// each chamber's valve fitted to the command sequence -> the sensors'
// pressures, then the network tip -> measured pressures.
struct PlayHysteresisSummary {
  std::vector<double> widths_kpa;
  std::array<std::vector<double>, 3> weights;
  double play_rms_kpa = 0.0;   // measured - the operators' output, on the fitted rows
  double plain_rms_kpa = 0.0;  // measured - commanded, on the same rows
  double final_mse = 0.0;      // the network's last training MSE (standardised)
  int rows = 0;                // rows the network trained on
  double seconds = 0.0;
};

// The operators' widths tried: 0 (the command itself), then 0.25 to 8 kPa per
// 200 kPa of the limits' span; the fit keeps each width's weight >= 0 (most
// end at 0).
std::vector<double> PlayWidthGrid(const PressureLimits& limits);

// Fits PlayOperators to `file`'s rows in collection order: commanded
// pressures -> measured (m1_kpa ...; every row needs them, else an input
// Error). The operators start at the vented pressure and return to it at
// every change of `rep` (a new pass, hw/collect vents between passes); rows
// with use[n] false move them but are not fitted. Non-negative least squares
// per chamber, with a free offset. `plain_rms_kpa` (may be null): measured -
// commanded on the fitted rows; `rms_kpa`: what is left after the fit.
PlayOperators FitPlayOperators(const SampleFile& file, const std::vector<bool>& use,
                               const PressureLimits& limits, double* rms_kpa, double* plain_rms_kpa);
// The same on the half-widths `widths_kpa` (at most 32, each >= 0).
PlayOperators FitPlayOperators(const SampleFile& file, const std::vector<bool>& use,
                               const PressureLimits& limits, const std::vector<double>& widths_kpa,
                               double* rms_kpa, double* plain_rms_kpa);

// The play form: the operators as above, and the network tip -> measured
// pressures trained with `trainer` on the rows with use[n] true.
std::unique_ptr<HysteresisModel> TrainPlayHysteresisModel(const SampleFile& file, const std::vector<bool>& use,
                                                          const TrainerOptions& trainer,
                                                          const PressureLimits& limits,
                                                          PlayHysteresisSummary* summary);

}  // namespace softik
