// Trainers of the BP network: one interface, chosen by MakeTrainer from
// TrainerOptions (Ceres Levenberg-Marquardt or the paper's gradient descent,
// eq. 7), with seeded initialisation and restarts. Free of Ceres headers.
//
//   TrainerOptions o;  o.solver = TrainerKind::kLevenbergMarquardt;
//   std::string why;   if (!o.IsValid(&why)) ...;
//   auto trainer = MakeTrainer(o);
//   trainer->Train(data, &network, &summary);   // network: hidden size and
//                                                // standardisation already set
//
// Loss (NOTES.md erratum 3): on standardised data, with N training rows and
// K = 3 outputs,
//   MSE = 1/(N K) sum_n sum_q (P_nq - R_nq)^2        (reported; goal N_P is on it)
//   E   = MSE / 2                                    (minimised; eq. 4 averaged)
// With input_decay = lambda > 0 both trainers minimise
//   E + lambda/2 sum_ij v_ij^2                        (v: input -> hidden weights)
// an L2 penalty on the hidden layer's input weights only (not on biases or
// output weights): it keeps the hidden sigmoids' slopes on the standardised
// inputs small, so the network is smoother between and beyond the training
// tips. The goal, the reported MSE and the choice among restarts stay on the
// data MSE. lambda = 0 (the default) is the paper's unregularised training.
// Gradient descent steps by -eta dE/dtheta (eq. 7). Per-sample (online) mode
// uses E_n = 1/(2K) sum_q (P_nq - R_nq)^2, so an epoch's online steps average
// to one batch step times N. Mapping of eta: eta_here = 2 eta_mse for a loss
// written as the plain MSE (MATLAB's "mse" performance); for the paper's
// eq. (4), E' = 1/2 sum_q e_q^2 per sample, online eta_here = K eta' = 3 eta'.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "models/bp_network.h"

namespace softik {

enum class TrainerKind {
  kLevenbergMarquardt,  // "lm": Ceres LM over all residuals, DENSE_NORMAL_CHOLESKY
  kGradientDescent,     // "gd": eq. (7)
};
enum class GdMode {
  kBatch,   // "batch": one step per epoch on the full gradient
  kOnline,  // "online": one step per sample, samples in a seeded shuffled order
};
enum class InitKind {
  kNguyenWidrow,  // "nguyen-widrow": hidden layer spread over the input range
  kUniform,       // "uniform": every parameter uniform in [-init_scale, init_scale]
};

// Parse "lm"/"gd", "batch"/"online", "nguyen-widrow"/"uniform"; false otherwise.
bool ParseTrainerKind(std::string_view text, TrainerKind* kind);
bool ParseGdMode(std::string_view text, GdMode* mode);
bool ParseInitKind(std::string_view text, InitKind* kind);
std::string_view ToString(TrainerKind kind);
std::string_view ToString(GdMode mode);
std::string_view ToString(InitKind kind);

struct TrainerOptions {
  int hidden = 13;  // m, hidden neurons (paper: 13)
  TrainerKind solver = TrainerKind::kLevenbergMarquardt;
  double learning_rate = 0.01;  // eta of eq. (7); gd only
  int max_iterations = 500;     // N_T: LM iterations or GD epochs
  // N_P: stop when training MSE <= goal (0: never). The paper's 0.01 stops LM
  // after ~10-15 iterations on the simulated grid, underfitting (test R^2
  // ~0.97, like the paper's 0.9767); 0.001 gives R^2 ~0.995, MAPE ~4 %.
  double goal_mse = 0.01;
  GdMode gd_mode = GdMode::kBatch;
  InitKind init = InitKind::kNguyenWidrow;
  double init_scale = 0.5;   // output weights (and uniform init) in [-s, s]
  std::uint64_t seed = 1;    // same seed -> bit-identical weights
  double input_decay = 0.0;  // lambda above; 0: none (the paper)
  int restarts = 1;          // random initialisations; the lowest final MSE wins
  int num_threads = 1;       // restarts in parallel; never changes the result
  // Ceres LM tolerances (ceres::Solver::Options meaning).
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  // When set, training stops at the next iteration (LM) or epoch (GD) once
  // *stop is true, and Train throws a runtime Error "training interrupted".
  // Not an option of the result: left out of ToJsonString.
  const std::atomic<bool>* stop = nullptr;

  // True when stop is set and true.
  bool StopRequested() const { return stop != nullptr && stop->load(); }

  // True when every option is in range; otherwise `error` names the
  // violated constraint ("hidden must be >= 1 (got 0)").
  bool IsValid(std::string* error) const;
  // The options as a JSON object text, for model-file provenance.
  std::string ToJsonString() const;
};

// Training data on the standardised scale: inputs and targets, one per row.
struct StandardisedData {
  std::vector<Vec3> inputs;
  std::vector<Vec3> targets;
  std::size_t size() const { return inputs.size(); }
};

// Early stopping on validation rows (the softik recipe, solvers/recipe.h):
// the trainer evaluates the validation MSE (standardised, on the training
// data's scale) at every LM iteration or GD epoch, returns the parameters of
// the iterate with the lowest one (ties: the earliest), and stops once
// `patience` iterations have passed without a new lowest (0: never early;
// it still returns the best iterate). No validation rows: no early stopping.
struct EarlyStopping {
  const StandardisedData* validation = nullptr;
  int patience = 0;
};

// One training run from one initialisation.
struct TrainingRun {
  int iterations = 0;  // LM iterations or GD epochs done
  // With early stopping: the iteration whose parameters were returned and
  // its validation MSE (otherwise -1 and NaN).
  int best_iteration = -1;
  double validation_mse = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> loss_history;  // training MSE at iterations 0, 10, 20, ... and the last
  double initial_mse = 0.0;
  double final_mse = 0.0;
  std::string termination;  // "goal reached", "max iterations", "diverged", "ceres: ..."
  bool goal_reached = false;
};

struct TrainingSummary {
  std::string solver;  // "lm" or "gd" (+ mode)
  int hidden = 0;
  int num_parameters = 0;
  int num_rows = 0;                  // training rows N
  int iterations = 0;                // of the best restart
  int total_iterations = 0;          // over every restart
  std::vector<double> loss_history;  // of the best restart (see TrainingRun)
  double initial_mse = 0.0;          // of the best restart
  double final_mse = 0.0;            // training MSE, standardised outputs (the reported train_loss)
  std::string termination;           // of the best restart
  bool goal_reached = false;
  int restarts = 0;      // run
  int best_restart = 0;  // 0-based index of the winner
  int restarts_reaching_goal = 0;
  double seconds = 0.0;  // wall time of Train

  // One line: "lm 3-13-3: 37 iterations, MSE 0.21 -> 0.0093, goal reached, 0.05 s".
  std::string BriefReport() const;
};

// Training MSE (standardised) of `params` on `data` (the loss above, x2).
double StandardisedMse(int hidden, const std::vector<double>& params, const StandardisedData& data);

// sum_ij v_ij^2 over the input -> hidden weights of `params` (the decay term
// above without lambda/2).
double InputWeightSquaredNorm(int hidden, const std::vector<double>& params);

// Seeded initial parameters for `hidden` neurons (deterministic: the same
// options and restart index give bit-identical values on every platform).
std::vector<double> InitialParameters(const TrainerOptions& options, int restart);

class Trainer {
 public:
  explicit Trainer(const TrainerOptions& options) : options_(options) {}
  virtual ~Trainer() = default;
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  const TrainerOptions& options() const { return options_; }

  // Improves `params` (7m+3 values, m = options().hidden; the start in, the
  // result out) on standardised `data`. Thread-safe: no shared state.
  TrainingRun Minimise(const StandardisedData& data, std::vector<double>* params) const {
    return Minimise(data, params, EarlyStopping{});
  }
  // The same with early stopping on `stopping.validation` (EarlyStopping).
  virtual TrainingRun Minimise(const StandardisedData& data, std::vector<double>* params,
                               const EarlyStopping& stopping) const = 0;

  // Seeded initialisation, options().restarts runs of Minimise, keeps the
  // lowest final MSE (ties: lowest index). `network` must have hidden() ==
  // options().hidden; its parameters are replaced. Throws an input Error if
  // data is empty or sizes disagree, and a runtime Error when options().stop
  // ended the training.
  void Train(const StandardisedData& data, BpNetwork* network, TrainingSummary* summary) const;

 private:
  TrainerOptions options_;
};

// The trainer named by options.solver. Throws an input Error naming the
// violated constraint when !options.IsValid().
std::unique_ptr<Trainer> MakeTrainer(const TrainerOptions& options);

}  // namespace softik
