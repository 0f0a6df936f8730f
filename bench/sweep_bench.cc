// The hidden-size sweep (Fig. 5) through studies' RunSweep on 1 and 2
// threads: hidden 3..13, LM to the paper's goal, 2 repeats each (22
// trainings). The speed-up is the ratio of the two wall times (real time).
//
//   SOFTIK_BENCH_SAMPLES=samples.csv sweep_bench --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include "bench/bench_data.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"
#include "studies/sweep.h"

namespace softik::bench {
namespace {

constexpr std::uint64_t kSeed = 7;

TrainedRun TrainOne(const SweepRunSpec& spec, const Pairs& fit) {
  TrainerOptions o;
  o.hidden = spec.hidden;
  o.seed = spec.seed;
  if (spec.lr > 0.0) o.learning_rate = spec.lr;  // LM runs carry lr 0
  if (!ParseTrainerKind(spec.trainer, &o.solver)) o.solver = TrainerKind::kLevenbergMarquardt;
  TrainingSummary summary;
  TrainedRun run;
  run.model = TrainBpInverse(fit, o, GetBenchData().limits, &summary);
  run.iterations = summary.iterations;
  run.train_loss = summary.final_mse;
  run.loss_history = summary.loss_history;
  run.termination = summary.termination;
  run.seconds = summary.seconds;
  return run;
}

void BM_HiddenSweep(benchmark::State& state) {
  const BenchData& d = GetBenchData();
  const SweepData data = MakeSweepData(d.pairs, SplitKind::kPaper, 0.2, kSeed, d.limits);
  HiddenSweepOptions options;
  options.from = 3;
  options.to = 13;
  options.repeats = 2;
  options.trainers = {"lm"};
  const std::vector<SweepRunSpec> specs = HiddenSweepSpecs(options, kSeed);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto results = RunSweep(specs, data, TrainOne, threads);
    benchmark::DoNotOptimize(results.data());
  }
  state.counters["trainings"] = static_cast<double>(specs.size());
  state.counters["threads"] = threads;
}

BENCHMARK(BM_HiddenSweep)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(
    benchmark::kMillisecond);

}  // namespace
}  // namespace softik::bench

BENCHMARK_MAIN();
