// Global-search initialisation of the BP network (the paper's suggested
// hybrid with a genetic algorithm): NLopt's evolutionary GN_ESCH (or
// GN_CRS2_LM, GN_ISRES) searches the weights for a bounded budget, then the
// Ceres LM trainer refines the best point. CompareInitialisation races it
// against multi-start LM at equal compute across a hidden-size sweep.
//
//   GlobalInitSummary s;
//   BpNetwork net = TrainBpGlobal(tips, pressures, GlobalInitOptions{}, lm_options, &s);
//   InitComparison c = CompareInitialisation(fit, validation, InitComparisonOptions{}, limits);
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"
#include "models/bp_network.h"
#include "solvers/trainer.h"

namespace softik {

struct GlobalInitOptions {
  std::string algorithm = "esch";  // "esch" (evolutionary), "crs2" (CRS2 with local mutation), "isres"
  int max_evaluations = 3000;      // loss evaluations of the global search (>= 10)
  double max_seconds = 0.0;        // > 0: also stop the global search after this wall time
  double bound = 4.0;              // each weight searched in [-bound, bound] (standardised scale)
  bool IsValid(std::string* error) const;
};

struct GlobalInitSummary {
  int evaluations = 0;          // loss evaluations of the global search
  double global_mse = 0.0;      // best training MSE the global search found (standardised)
  double global_seconds = 0.0;  // its wall time
  TrainingRun refine;           // the LM refinement from that point
  double seconds = 0.0;         // total wall time
};

// Global search for starting weights of a 3-m-3 network (m = lm.hidden) on
// standardised `data`, seeded by lm.seed; then lm's trainer refines them.
// Returns the refined parameters. Throws an input Error on invalid options
// or data.
std::vector<double> GlobalInitMinimise(const StandardisedData& data,
                                       const GlobalInitOptions& options,
                                       const TrainerOptions& lm, GlobalInitSummary* summary);

// As TrainBpNetwork (solvers/train_bp.h), with global-search initialisation.
BpNetwork TrainBpGlobal(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                        const GlobalInitOptions& options, const TrainerOptions& lm,
                        GlobalInitSummary* summary);

// How "equal compute" is measured at each hidden size: the global search may
// spend what multi-start LM spent on its extra starts (lm_restarts - 1),
// before its own one LM run.
enum class InitBudget {
  kEqualTime,        // the same wall time (a time limit on the search)
  kEqualOperations,  // the same modelled floating-point operations (deterministic)
};

// Modelled floating-point operations of the BP training steps (m hidden, N
// rows, P = 7m + 3 weights): one loss evaluation N (32m + 3); one LM
// iteration a Jacobian by backpropagation N 74m, a trial step's loss, and
// the dense QR of the 3N x P Jacobian, 6 N P^2.
double LossEvaluationOperations(int hidden, int rows);
double LmIterationOperations(int hidden, int rows);

struct InitComparisonOptions {
  int from = 3;             // hidden sizes from..to, in this order
  int to = 13;
  int lm_restarts = 4;      // multi-start LM: random starts per hidden size
  InitBudget budget = InitBudget::kEqualOperations;
  // The search's other limits: global.max_evaluations caps it either way.
  GlobalInitOptions global = [] {
    GlobalInitOptions g;
    g.max_evaluations = 200000;
    return g;
  }();
  TrainerOptions lm;        // LM settings (hidden is set per size; seed is the base seed)
  double r2_tolerance = 1e-3;  // "reached" = within this of the best sweep R^2
  bool IsValid(std::string* error) const;
};

struct InitComparisonEntry {
  int hidden = 0;
  double validation_r2 = 0.0;   // of this size's chosen network
  double train_mse = 0.0;
  double seconds = 0.0;         // wall time spent on this size
  double cumulative_seconds = 0.0;
  double operations = 0.0;      // modelled operations spent on this size
  double cumulative_operations = 0.0;
  int lm_iterations = 0;        // LM iterations spent on this size
  int evaluations = 0;          // global-search loss evaluations (global only)
};

struct InitComparison {
  std::vector<InitComparisonEntry> multistart;  // one per hidden size
  std::vector<InitComparisonEntry> global;
  double best_r2 = 0.0;    // best validation R^2 of the sweep, either method
  double target_r2 = 0.0;  // best_r2 - r2_tolerance
  // Wall time until the method's best-so-far validation R^2 reached the
  // target (NaN: never within the sweep).
  double multistart_seconds_to_target = 0.0;
  double global_seconds_to_target = 0.0;
  // The same in modelled operations (deterministic).
  double multistart_operations_to_target = 0.0;
  double global_operations_to_target = 0.0;
  double multistart_best_r2 = 0.0;
  double global_best_r2 = 0.0;
  // True when global search reached the target no later (in wall time;
  // in modelled operations) than multi-start LM.
  bool global_no_later = false;
  bool global_no_later_operations = false;
};

// Runs both methods over the hidden sizes on `fit` pairs (tip -> pressures),
// scoring each size's network by validation R^2 (CLI.md's metric, through
// `limits`). Single-threaded so the timings compare.
InitComparison CompareInitialisation(const Pairs& fit, const Pairs& validation,
                                     const InitComparisonOptions& options,
                                     const PressureLimits& limits);

}  // namespace softik
