#include "bench/bench_data.h"

#include <cstdint>
#include <cstdlib>
#include <string>

#include "hw/collect.h"
#include "hw/rig_factory.h"

namespace softik::bench {
namespace {

constexpr std::uint64_t kSeed = 7;

SampleFile Samples() {
  const char* path = std::getenv("SOFTIK_BENCH_SAMPLES");
  if (path != nullptr && *path != '\0') return ReadSamples(path);
  RigOptions options;  // `softik collect grid --seed 7`: the simulated rig
  options.seed = kSeed;
  return CollectGrid(*MakeRig(options), GridProtocol{});
}

BenchData Load() {
  BenchData d;
  d.pairs = AverageRepetitions(Samples());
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
