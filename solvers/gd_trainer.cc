// The paper's gradient descent, eq. (7): theta <- theta - eta dE/dtheta for
// every weight and bias (biases updated by increments, NOTES.md erratum 2),
// with E = MSE / 2 (solvers/trainer.h). Batch mode steps once per epoch on
// the mean gradient; online mode steps after every sample, in an order
// shuffled per epoch by a generator seeded from the initial weights (so the
// run is a pure function of its start). N_T epochs, stop at the goal N_P;
// a loss that is not finite or has grown a million-fold restores the
// previous epoch's weights and stops ("diverged ...").
// An input decay lambda adds lambda v_ij to the gradient of every input ->
// hidden weight: once per batch step, lambda/N per online step (N steps an
// epoch), so an epoch carries the same decay in both modes.
// With early stopping (EarlyStopping) the validation MSE is evaluated after
// every epoch; the epoch with the lowest is returned, and the run ends after
// `patience` epochs without a new lowest.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "solvers/trainer_internal.h"

namespace softik::internal {
namespace {

// Training MSE above this multiple of max(initial MSE, 1) counts as divergence.
constexpr double kDivergenceFactor = 1e6;

// FNV-1a over the bytes of the initial parameters: the shuffle seed.
std::uint64_t HashParameters(const std::vector<double>& p) {
  std::uint64_t h = 1469598103934665603ULL;
  for (double x : p) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    for (int k = 0; k < 8; ++k) {
      h ^= (bits >> (8 * k)) & 0xFFu;
      h *= 1099511628211ULL;
    }
  }
  return h;
}

// grad += lambda v on the input -> hidden weights (the gradient of
// lambda/2 sum v_ij^2).
void AddDecayGradient(int hidden, double lambda, const std::vector<double>& p, double* grad) {
  if (lambda <= 0.0) return;
  for (int k = BpOffsetV(hidden); k < BpOffsetB(hidden); ++k) {
    grad[k] += lambda * p[static_cast<std::size_t>(k)];
  }
}

class GdTrainer final : public Trainer {
 public:
  using Trainer::Minimise;
  using Trainer::Trainer;

  TrainingRun Minimise(const StandardisedData& data, std::vector<double>* params,
                       const EarlyStopping& stopping) const override {
    const TrainerOptions& o = options();
    const int m = o.hidden;
    const std::size_t n_rows = data.size();
    const double eta = o.learning_rate;
    TrainingRun run;
    std::vector<double>& p = *params;
    std::vector<double> grad(p.size()), previous(p.size());
    std::vector<std::size_t> order(n_rows);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::mt19937_64 rng(HashParameters(p) ^ o.seed);

    double mse = StandardisedMse(m, p, data);
    run.initial_mse = mse;
    RecordLoss(0, mse, &run.loss_history);
    run.termination = "max iterations";
    int epoch = 0;
    const bool validate = stopping.validation != nullptr && stopping.validation->size() > 0;
    std::vector<double> best;
    bool stopped_early = false;
    // Keeps the lowest-validation epoch; true when patience has run out.
    const auto check_validation = [&]() {
      if (!validate) return false;
      const double v = StandardisedMse(m, p, *stopping.validation);
      if (std::isfinite(v) && (run.best_iteration < 0 || v < run.validation_mse)) {
        run.best_iteration = epoch;
        run.validation_mse = v;
        best = p;
        return false;
      }
      return stopping.patience > 0 && epoch - std::max(run.best_iteration, 0) >= stopping.patience;
    };
    check_validation();
    if (o.goal_mse > 0.0 && mse <= o.goal_mse) {
      run.goal_reached = true;
      run.termination = "goal reached";
    }
    while (!run.goal_reached && !stopped_early && epoch < o.max_iterations && !o.StopRequested()) {
      ++epoch;
      previous = p;
      if (o.gd_mode == GdMode::kBatch) {
        // dE/dtheta = 1/(N K) sum_n sum_q e_nq d out_nq / d theta.
        std::fill(grad.begin(), grad.end(), 0.0);
        const double scale = 1.0 / (3.0 * static_cast<double>(n_rows));
        for (std::size_t n = 0; n < n_rows; ++n) {
          BpNetwork::AccumulateGradient(m, p.data(), data.inputs[n].data(), data.targets[n].data(),
                                        scale, grad.data());
        }
        AddDecayGradient(m, o.input_decay, p, grad.data());
        for (std::size_t k = 0; k < p.size(); ++k) p[k] -= eta * grad[k];  // eq. (7)
      } else {
        const double online_decay = o.input_decay / static_cast<double>(n_rows);
        for (std::size_t i = n_rows; i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
        // dE_n/dtheta = 1/K sum_q e_q d out_q / d theta.
        for (std::size_t n : order) {
          std::fill(grad.begin(), grad.end(), 0.0);
          BpNetwork::AccumulateGradient(m, p.data(), data.inputs[n].data(), data.targets[n].data(),
                                        1.0 / 3.0, grad.data());
          AddDecayGradient(m, online_decay, p, grad.data());
          for (std::size_t k = 0; k < p.size(); ++k) p[k] -= eta * grad[k];  // eq. (7)
        }
      }
      mse = StandardisedMse(m, p, data);
      if (!std::isfinite(mse) || mse > kDivergenceFactor * std::max(run.initial_mse, 1.0)) {
        run.termination =
            std::isfinite(mse) ? "diverged (loss grew 1e6-fold)" : "diverged (loss not finite)";
        p = previous;
        mse = StandardisedMse(m, p, data);
        --epoch;
        break;
      }
      RecordLoss(epoch, mse, &run.loss_history);
      if (check_validation()) {
        stopped_early = true;
        run.termination = "early stopping (no lower validation MSE in " +
                          std::to_string(stopping.patience) + " epochs)";
      }
      if (o.goal_mse > 0.0 && mse <= o.goal_mse) {
        run.goal_reached = true;
        run.termination = "goal reached";
      }
    }
    if (epoch % 10 != 0) run.loss_history.push_back(mse);
    run.iterations = epoch;
    if (validate && !best.empty() && run.best_iteration != epoch) {
      p = best;
      mse = StandardisedMse(m, p, data);
    }
    run.final_mse = mse;
    return run;
  }
};

}  // namespace

std::unique_ptr<Trainer> MakeGdTrainer(const TrainerOptions& options) {
  return std::make_unique<GdTrainer>(options);
}

}  // namespace softik::internal
