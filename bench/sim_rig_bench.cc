// Speed of the simulated rig (hw/sim_rig.h): one equilibrium solve of the rod,
// warm-started from a neighbouring grid point or cold from the straight rod,
// and whole collections. Target (issue 3): the 216 x 5 grid in under 2 s.
#include <benchmark/benchmark.h>

#include "hw/collect.h"
#include "hw/rod.h"
#include "hw/sim_rig.h"

namespace softik {
namespace {

// One solve after a 40 kPa step of one chamber, as in the grid's serpentine.
void BM_EquilibriumSolveWarm(benchmark::State& state) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  const Vec3 a(120, 40, 80), b(120, 40, 120);
  rod.Solve(a);
  bool flip = false;
  int iterations = 0;
  for (auto _ : state) {
    iterations += rod.Solve(flip ? a : b).iterations;
    flip = !flip;
  }
  state.counters["newton_iterations"] =
      benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_EquilibriumSolveWarm)->Unit(benchmark::kMicrosecond);

// One solve from the straight rod to a single chamber at the limit.
void BM_EquilibriumSolveCold(benchmark::State& state) {
  RigConfig config;
  RodModel rod(config, MakeBuild(config));
  for (auto _ : state) {
    state.PauseTiming();
    rod.Reset();
    state.ResumeTiming();
    benchmark::DoNotOptimize(rod.Solve(Vec3(200, 0, 0)).marker_mm);
  }
}
BENCHMARK(BM_EquilibriumSolveCold)->Unit(benchmark::kMicrosecond);

// The paper's grid, 216 points x 5 passes, with hysteresis, ripple and noise.
void BM_GridCollection(benchmark::State& state) {
  for (auto _ : state) {
    SimRig rig(RigConfig{}, SimRigOptions{});
    benchmark::DoNotOptimize(CollectGrid(rig, GridProtocol{}).rows.data());
  }
  state.counters["measurements"] = 216 * 5;
}
BENCHMARK(BM_GridCollection)->Unit(benchmark::kMillisecond);

void BM_ElongationCollection(benchmark::State& state) {
  for (auto _ : state) {
    SimRig rig(RigConfig{}, SimRigOptions{});
    benchmark::DoNotOptimize(CollectElongation(rig, ElongationProtocol{}).rows.data());
  }
}
BENCHMARK(BM_ElongationCollection)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace softik
