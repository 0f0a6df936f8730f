// Where LM's time goes: Ceres Levenberg-Marquardt on the paper's training
// problem (3-13-3, 108 pairs, 324 residuals x 94 parameters) with each dense
// linear solver, a fixed 40 iterations from the same seeded start, so the
// per-iteration cost of DENSE_QR and of DENSE_NORMAL_CHOLESKY (the trainer's
// choice) can be compared. The residuals are the trainer's
// (solvers/trainer.h loss), written here on the public BpNetwork API.
//
//   lm_linear_solver_bench --benchmark_repetitions=5
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include "bench/bench_data.h"
#include "models/bp_network.h"
#include "solvers/trainer.h"

namespace softik::bench {
namespace {

constexpr int kHidden = 13;
constexpr int kIterations = 40;

// r_{3n+q} = (out_q(x_n) - t_nq) / sqrt(3N): Ceres' cost is MSE / 2.
class Residuals final : public ceres::CostFunction {
 public:
  explicit Residuals(const StandardisedData* data)
      : data_(data), scale_(1.0 / std::sqrt(3.0 * static_cast<double>(data->size()))) {
    set_num_residuals(3 * static_cast<int>(data->size()));
    mutable_parameter_block_sizes()->push_back(BpNumParameters(kHidden));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const std::size_t np = BpNumParameters(kHidden);
    double* jac = jacobians != nullptr ? jacobians[0] : nullptr;
    for (std::size_t n = 0; n < data_->size(); ++n) {
      double out[3];
      double* rows = jac != nullptr ? jac + 3 * n * np : nullptr;
      BpNetwork::EvaluateWithParameterJacobian(kHidden, parameters[0], data_->inputs[n].data(),
                                               out, rows);
      for (int q = 0; q < 3; ++q) residuals[3 * n + q] = scale_ * (out[q] - data_->targets[n][q]);
      if (rows != nullptr) {
        for (std::size_t k = 0; k < 3 * np; ++k) rows[k] *= scale_;
      }
    }
    return true;
  }

 private:
  const StandardisedData* data_;
  double scale_;
};

const StandardisedData& TrainingData() {
  static const StandardisedData data = [] {
    const Pairs& train = GetBenchData().train;
    const Standardisation in = Standardisation::Of(train.tips_mm);
    const Standardisation out = Standardisation::Of(train.pressures_kpa);
    StandardisedData d;
    for (std::size_t i = 0; i < train.size(); ++i) {
      d.inputs.push_back(in.Apply(train.tips_mm[i]));
      d.targets.push_back(out.Apply(train.pressures_kpa[i]));
    }
    return d;
  }();
  return data;
}

void BM_LmLinearSolver(benchmark::State& state, ceres::LinearSolverType solver) {
  const StandardisedData& data = TrainingData();
  TrainerOptions options;
  options.hidden = kHidden;
  ceres::Solver::Summary summary;
  for (auto _ : state) {
    std::vector<double> params = InitialParameters(options, 0);
    Residuals cost(&data);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    problem.AddResidualBlock(&cost, nullptr, params.data());
    ceres::Solver::Options so;
    so.linear_solver_type = solver;
    so.max_num_iterations = kIterations;
    so.function_tolerance = 0.0;
    so.gradient_tolerance = 0.0;
    so.parameter_tolerance = 0.0;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, &problem, &summary);
    benchmark::DoNotOptimize(params.data());
  }
  const double iterations = static_cast<double>(summary.iterations.size()) - 1.0;
  state.counters["iterations"] = iterations;
  state.counters["train_mse"] = 2.0 * summary.final_cost;
  state.counters["s_per_iteration"] = benchmark::Counter(
      iterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_LmLinearSolver, dense_qr, ceres::DENSE_QR)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LmLinearSolver, dense_normal_cholesky, ceres::DENSE_NORMAL_CHOLESKY)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace softik::bench

BENCHMARK_MAIN();
