// The C++ side of bench/python_predict.py: per-query time of a model file's
// Predict over a targets file, one thread, the answers stored as the Python
// module's predict stores them (the counter "s_per_query"). Without the
// environment variables it times the BP 3-13-3 trained as inference_bench
// does on 10^5 of the bench data's tips.
//
//   SOFTIK_BENCH_MODEL=bp.json SOFTIK_BENCH_TARGETS=targets.csv python_predict_bench
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_data.h"
#include "core/dataset.h"
#include "models/model_file.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"
#include "studies/figure8.h"

namespace softik::bench {
namespace {

struct Workload {
  std::unique_ptr<InverseModel> model;
  std::vector<Vec3> tips;
};

const Workload& GetWorkload() {
  static const Workload w = [] {
    Workload out;
    const char* model_path = std::getenv("SOFTIK_BENCH_MODEL");
    const char* targets_path = std::getenv("SOFTIK_BENCH_TARGETS");
    if (model_path != nullptr && targets_path != nullptr) {
      out.model = LoadModel(model_path).model;
      out.tips = TargetTips(ReadTargets(targets_path));
    } else {
      const BenchData& d = GetBenchData();
      out.model = TrainBpInverse(d.train, TrainerOptions{}, d.limits, nullptr);
      out.tips = Cycle(d.pairs.tips_mm, 100000);
    }
    return out;
  }();
  return w;
}

void BM_PredictEach(benchmark::State& state) {
  const Workload& w = GetWorkload();
  std::vector<double> pressures(3 * w.tips.size());
  std::vector<PredictionStatus> status(w.tips.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < w.tips.size(); ++i) {
      const Prediction p = w.model->Predict(w.tips[i]);
      pressures[3 * i] = p.pressures_kpa[0];
      pressures[3 * i + 1] = p.pressures_kpa[1];
      pressures[3 * i + 2] = p.pressures_kpa[2];
      status[i] = p.status;
    }
    benchmark::DoNotOptimize(pressures.data());
    benchmark::DoNotOptimize(status.data());
  }
  state.counters["s_per_query"] = benchmark::Counter(
      static_cast<double>(w.tips.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["queries"] = static_cast<double>(w.tips.size());
}
BENCHMARK(BM_PredictEach)->Unit(benchmark::kMillisecond)->MinTime(0.5);

}  // namespace
}  // namespace softik::bench

BENCHMARK_MAIN();
