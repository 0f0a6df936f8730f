// Fixed data for the benchmark programs, so runs are comparable: the samples
// file named by $SOFTIK_BENCH_SAMPLES (bench/run writes it once with
// `softik collect grid --seed 7`, the file the peers read too), else the same
// grid collected in-process from the simulated rig with seed 7.
//
//   const BenchData& d = GetBenchData();   // pairs, paper split, train/test
#pragma once

#include <vector>

#include "core/dataset.h"
#include "core/types.h"

namespace softik::bench {

struct BenchData {
  Pairs pairs;  // repetitions averaged
  Pairs train;  // paper split: 108 pairs on the paper's grid
  Pairs test;
  PressureLimits limits;  // 0:200 kPa
};

// Loaded once, on first use; throws an Error when no data can be had.
const BenchData& GetBenchData();

// `n` targets cycling through `tips` (n >= 1, tips non-empty).
std::vector<Vec3> Cycle(const std::vector<Vec3>& tips, std::size_t n);

}  // namespace softik::bench
