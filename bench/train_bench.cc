// Training the paper's 3-13-3 network on the 108 training pairs of the paper
// split: Ceres LM to the paper's goal (training MSE 0.01, standardised) and to
// convergence, and 500 epochs of the paper's gradient descent (lr 0.01; batch
// and online). The counters give the iterations done and the training MSE.
//
//   SOFTIK_BENCH_SAMPLES=samples.csv train_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "bench/bench_data.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"

namespace softik::bench {
namespace {

void Train(benchmark::State& state, const TrainerOptions& options) {
  const BenchData& d = GetBenchData();
  TrainingSummary summary;
  for (auto _ : state) {
    auto model = TrainBpInverse(d.train, options, d.limits, &summary);
    benchmark::DoNotOptimize(model.get());
  }
  state.counters["iterations"] = summary.iterations;
  state.counters["train_mse"] = summary.final_mse;
  state.counters["goal_reached"] = summary.goal_reached ? 1 : 0;
  state.counters["n_train"] = static_cast<double>(d.train.size());
}

void BM_LmToPaperGoal(benchmark::State& state) {
  TrainerOptions o;  // lm, hidden 13, goal 0.01
  Train(state, o);
}

void BM_LmToConvergence(benchmark::State& state) {
  TrainerOptions o;
  o.goal_mse = 0.0;  // stop on Ceres' tolerances only
  o.max_iterations = 2000;
  Train(state, o);
}

void BM_Gd500(benchmark::State& state) {
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.learning_rate = 0.01;
  o.max_iterations = 500;
  o.goal_mse = 0.0;  // all 500 epochs
  Train(state, o);
}

// The same with one step per sample (eq. 7 applied online, seeded order).
void BM_Gd500Online(benchmark::State& state) {
  TrainerOptions o;
  o.solver = TrainerKind::kGradientDescent;
  o.gd_mode = GdMode::kOnline;
  o.learning_rate = 0.01;
  o.max_iterations = 500;
  o.goal_mse = 0.0;
  Train(state, o);
}

BENCHMARK(BM_LmToPaperGoal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LmToConvergence)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gd500)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Gd500Online)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace softik::bench

BENCHMARK_MAIN();
