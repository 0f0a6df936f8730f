#include "bench/bench_data.h"

#include <cstdlib>
#include <string>

#include "core/error.h"

namespace softik::bench {
namespace {

BenchData Load() {
  const char* path = std::getenv("SOFTIK_BENCH_SAMPLES");
  if (path == nullptr || *path == '\0') {
    throw InputError("set SOFTIK_BENCH_SAMPLES to a samples file (softik collect grid --seed 7)");
  }
  BenchData d;
  d.pairs = AverageRepetitions(ReadSamples(path));
  const Split split = MakeSplit(d.pairs, SplitKind::kPaper);
  d.train = Subset(d.pairs, split.train);
  d.test = Subset(d.pairs, split.test);
  return d;
}

}  // namespace

const BenchData& GetBenchData() {
  static const BenchData data = Load();
  return data;
}

std::vector<Vec3> Cycle(const std::vector<Vec3>& tips, std::size_t n) {
  std::vector<Vec3> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(tips[i % tips.size()]);
  return out;
}

}  // namespace softik::bench
