// The hidden-size sweep (Fig. 5) through studies' RunSweep and its BP
// training callback on 1 and 2 threads: hidden 3..13, LM to the paper's
// goal, the paper's 20 repeats each (220 trainings). The speed-up is the ratio
// of the two wall times (real time).
//
//   SOFTIK_BENCH_SAMPLES=samples.csv sweep_bench --benchmark_repetitions=5
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_data.h"
#include "studies/bp_training.h"
#include "studies/sweep.h"

namespace softik::bench {
namespace {

constexpr std::uint64_t kSeed = 7;

void BM_HiddenSweep(benchmark::State& state) {
  const BenchData& d = GetBenchData();
  const SweepData data = MakeSweepData(d.pairs, SplitKind::kPaper, 0.2, kSeed, d.limits);
  HiddenSweepOptions options;
  options.from = 3;
  options.to = 13;
  options.repeats = 20;
  options.trainers = {"lm"};
  const std::vector<SweepRunSpec> specs = HiddenSweepSpecs(options, kSeed);
  // The paper's training: LM to MSE 0.01, at most 500 iterations.
  const TrainCallback train = MakeBpTrainCallback(BpTrainSettings{}, d.limits);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto results = RunSweep(specs, data, train, threads);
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
