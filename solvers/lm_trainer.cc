// Ceres Levenberg-Marquardt training of the BP network: one parameter block
// (all 7m+3 weights and biases), all 3N residuals in one cost function with
// the analytic backpropagation Jacobian, DENSE_NORMAL_CHOLESKY (the Jacobian
// is small and dense: 3N x (7m+3), e.g. 324 x 94; LM's damping keeps the
// normal equations positive definite, and they take the same steps as
// DENSE_QR 2.4 times faster: bench/lm_linear_solver_bench). Stops at the goal
// N_P (an IterationCallback), at N_T iterations or at Ceres' tolerances.
// An input decay lambda > 0 adds the residuals sqrt(lambda) v_ij
// (InputDecayCost); the goal and the reported MSE are then the data MSE, the
// cost less the decay term at the iterate.
// With early stopping (EarlyStopping), the callback also evaluates the
// validation MSE at each iterate, keeps a copy of the best iterate, ends the
// solve after `patience` iterations without a new lowest, and the best iterate
// is returned.
#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "solvers/internal/bp_cost_function.h"
#include "solvers/trainer_internal.h"

namespace softik::internal {
namespace {

// Records the data MSE every 10 iterations and stops the solve at the goal.
// With a decay, `params` is the iterate (update_state_every_iteration) and
// the decay term is taken off Ceres' cost.
class GoalCallback final : public ceres::IterationCallback {
 public:
  GoalCallback(double goal_mse, TrainingRun* run, int hidden, double input_decay,
               const std::vector<double>* params, const TrainerOptions* options,
               const EarlyStopping* stopping)
      : goal_mse_(goal_mse),
        run_(run),
        hidden_(hidden),
        input_decay_(input_decay),
        params_(params),
        options_(options),
        stopping_(stopping) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (options_->StopRequested()) return ceres::SOLVER_ABORT;
    double mse = 2.0 * s.cost;  // Ceres' cost is E = MSE / 2 (+ the decay term)
    if (input_decay_ > 0.0) mse -= input_decay_ * InputWeightSquaredNorm(hidden_, *params_);
    if (s.iteration == 0) run_->initial_mse = mse;
    RecordLoss(s.iteration, mse, &run_->loss_history);
    last_recorded_ = s.iteration;
    last_mse_ = mse;
    if (stopping_->validation != nullptr) {
      const double v = StandardisedMse(hidden_, *params_, *stopping_->validation);
      if (std::isfinite(v) && (run_->best_iteration < 0 || v < run_->validation_mse)) {
        run_->best_iteration = s.iteration;
        run_->validation_mse = v;
        best_params_ = *params_;
      } else if (stopping_->patience > 0 &&
                 s.iteration - std::max(run_->best_iteration, 0) >= stopping_->patience) {
        stopped_early_ = true;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    if (goal_mse_ > 0.0 && mse <= goal_mse_) {
      run_->goal_reached = true;
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }
  int last_iteration() const { return last_recorded_; }
  double last_mse() const { return last_mse_; }
  bool stopped_early() const { return stopped_early_; }
  // The lowest-validation iterate (empty without early stopping or before any).
  const std::vector<double>& best_params() const { return best_params_; }

 private:
  double goal_mse_;
  TrainingRun* run_;
  int hidden_;
  double input_decay_;
  const std::vector<double>* params_;
  const TrainerOptions* options_;
  const EarlyStopping* stopping_;
  std::vector<double> best_params_;
  bool stopped_early_ = false;
  int last_recorded_ = -1;
  double last_mse_ = 0.0;
};

class LmTrainer final : public Trainer {
 public:
  using Trainer::Minimise;
  using Trainer::Trainer;

  TrainingRun Minimise(const StandardisedData& data, std::vector<double>* params,
                       const EarlyStopping& stopping) const override {
    const TrainerOptions& o = options();
    TrainingRun run;
    BpResidualCost cost(&data, o.hidden);
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(&cost, nullptr, params->data());
    InputDecayCost decay(o.hidden, o.input_decay);
    if (o.input_decay > 0.0) problem.AddResidualBlock(&decay, nullptr, params->data());

    const bool validate = stopping.validation != nullptr && stopping.validation->size() > 0;
    const EarlyStopping used = validate ? stopping : EarlyStopping{};
    GoalCallback callback(o.goal_mse, &run, o.hidden, o.input_decay, params, &o, &used);
    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = o.max_iterations;
    so.function_tolerance = o.function_tolerance;
    so.gradient_tolerance = o.gradient_tolerance;
    so.parameter_tolerance = o.parameter_tolerance;
    so.num_threads = 1;  // sweeps parallelise across trainings
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.max_solver_time_in_seconds = 1e9;
    so.callbacks.push_back(&callback);
    // The callback reads the iterate for the decay term and the validation MSE.
    so.update_state_every_iteration = o.input_decay > 0.0 || validate;

    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);

    run.iterations =
        summary.iterations.empty() ? 0 : static_cast<int>(summary.iterations.size()) - 1;
    const bool restored = validate && !callback.best_params().empty() &&
                          run.best_iteration != callback.last_iteration();
    if (restored) *params = callback.best_params();
    run.final_mse = o.input_decay > 0.0 || restored ? StandardisedMse(o.hidden, *params, data)
                                                    : 2.0 * summary.final_cost;
    if (summary.iterations.empty()) {  // nothing ran: the start is the result
      run.initial_mse = o.input_decay > 0.0 ? run.final_mse : 2.0 * summary.initial_cost;
    }
    // Close the history with the last iteration when it is not a multiple of 10.
    if (callback.last_iteration() >= 0 && callback.last_iteration() % 10 != 0) {
      run.loss_history.push_back(callback.last_mse());
    }
    if (!std::isfinite(run.final_mse)) {
      run.termination = "diverged (loss not finite)";
    } else if (run.goal_reached) {
      run.termination = "goal reached";
    } else if (callback.stopped_early()) {
      run.termination = "early stopping (no lower validation MSE in " +
                        std::to_string(stopping.patience) + " iterations)";
    } else if (summary.termination_type == ceres::NO_CONVERGENCE) {
      run.termination = "max iterations";
    } else if (summary.termination_type == ceres::CONVERGENCE) {
      run.termination = "ceres: " + summary.message;
    } else {
      run.termination = "ceres failure: " + summary.message;
    }
    return run;
  }
};

}  // namespace

std::unique_ptr<Trainer> MakeLmTrainer(const TrainerOptions& options) {
  return std::make_unique<LmTrainer>(options);
}

}  // namespace softik::internal
