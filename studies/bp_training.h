// The sweeps' training callback for the BP inverse network: each
// SweepRunSpec becomes TrainerOptions (solvers/trainer.h) seeded from the
// spec, trained single-threaded with TrainBpInverse, so a sweep can run many
// trainings in parallel and stay byte-reproducible.
//
//   TrainCallback train = MakeBpTrainCallback(BpTrainSettings{}, limits);
//   auto results = RunSweep(specs, data, train, threads);
#pragma once

#include "solvers/trainer.h"

#include <string>

#include "core/types.h"
#include "studies/sweep.h"

namespace softik {

struct BpTrainSettings {
  int max_iterations = 500;  // N_T: LM iterations or GD epochs (the paper: 500)
  double goal_mse = 0.01;    // N_P on the standardised training MSE (the paper: 0.01)
  // "online" (per-sample steps, the classic BP of eq. 7) or "batch". The
  // studies default to online: batch steps at the paper's learning rates
  // barely move in 500 epochs (see the report's Fig. 6a).
  std::string gd_mode = "online";
  int restarts = 1;          // random initialisations per training
  // L2 penalty on the input -> hidden weights (solvers/trainer.h); 0: none,
  // the paper's training.
  double input_decay = 0.0;
  bool IsValid(std::string* error) const;
  // The settings as a JSON object text, for provenance.
  std::string ToJsonString() const;
};

// Throws an input Error for invalid settings.
TrainCallback MakeBpTrainCallback(const BpTrainSettings& settings, const PressureLimits& limits);

// The trainer options MakeBpTrainCallback trains a sweep's run `spec` with
// (one thread per training), for other code to train alike. Throws an input
// Error for an unknown trainer.
TrainerOptions TrainerOptionsOf(const SweepRunSpec& spec, const BpTrainSettings& settings);

}  // namespace softik
