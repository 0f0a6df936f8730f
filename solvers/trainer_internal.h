// Private to solvers/: the concrete trainers behind MakeTrainer. Free of
// Ceres headers; lm_trainer.cc and gd_trainer.cc define them.
#pragma once

#include <memory>

#include "solvers/trainer.h"

namespace softik::internal {

// Ceres Levenberg-Marquardt over all 3N residuals (solvers/lm_trainer.cc).
std::unique_ptr<Trainer> MakeLmTrainer(const TrainerOptions& options);
// The paper's gradient descent, eq. (7) (solvers/gd_trainer.cc).
std::unique_ptr<Trainer> MakeGdTrainer(const TrainerOptions& options);

// Appends `mse` to a loss history at iteration `iteration` when it is a
// multiple of 10 (the paper records the MSE every ten iterations).
inline void RecordLoss(int iteration, double mse, std::vector<double>* history) {
  if (iteration % 10 == 0) history->push_back(mse);
}

}  // namespace softik::internal
