// One-call training of the BP models from pairs: standardise with the
// training rows' statistics, train with MakeTrainer(options), return the model.
// Thread-safe (no globals; Ceres runs single-threaded inside), so sweeps may
// run many trainings in parallel. Free of Ceres headers.
//
//   TrainingSummary s;
//   auto inv = TrainBpInverse(train, options, limits, &s);   // tip -> pressures
//   double val = StandardisedMse(*inv, validation_pairs);     // model selection
#pragma once

#include <memory>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "models/bp_model.h"
#include "models/bp_network.h"
#include "solvers/trainer.h"

namespace softik {

// Trains a network inputs -> outputs (raw units). Throws an input Error for
// invalid options or empty/mismatched data. `summary` may be null.
BpNetwork TrainBpNetwork(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                         const TrainerOptions& options, TrainingSummary* summary);

// Tip (mm) -> pressures (kPa) from `train` pairs; the model obeys `limits`.
std::unique_ptr<BpInverseModel> TrainBpInverse(const Pairs& train, const TrainerOptions& options,
                                               const PressureLimits& limits,
                                               TrainingSummary* summary);
// Pressures (kPa) -> tip (mm) from `train` pairs.
std::unique_ptr<BpForwardModel> TrainBpForward(const Pairs& train, const TrainerOptions& options,
                                               TrainingSummary* summary);

// MSE on the network's standardised output scale (the training loss's scale,
// with the network's own, i.e. training-row, statistics) over arbitrary rows.
double StandardisedMse(const BpNetwork& network, const std::vector<Vec3>& inputs,
                       const std::vector<Vec3>& outputs);
// The same for a model on pairs in its direction: inverse tips -> pressures
// (raw network output, before the limits), forward pressures -> tips.
double StandardisedMse(const BpInverseModel& model, const Pairs& pairs);
double StandardisedMse(const BpForwardModel& model, const Pairs& pairs);

}  // namespace softik
