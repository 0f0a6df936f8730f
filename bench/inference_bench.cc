// Inverse queries of every model kind: one query, and a batch of 1000 (the
// per-query time is the counter "s_per_query"). BP and analytical answer the
// grid's measured tips in turn; the inversion model (NLopt over the analytical
// or a BP forward model) answers tips along a smooth closed pressure path,
// warm-started from the previous answer (PredictPath) or cold (multi-start);
// so does the inversion of the spline fitted to the training rows.
//
//   SOFTIK_BENCH_SAMPLES=samples.csv inference_bench --benchmark_repetitions=5
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_data.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/inversion_model.h"
#include "solvers/spline_fit.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"

namespace softik::bench {
namespace {

constexpr std::size_t kBatch = 1000;

// Tips of `forward` along p_i(t) = 100 + 60 sin(t + 2 pi i / 3) kPa, n points
// of a closed loop: reachable by construction, consecutive tips close.
std::vector<Vec3> PressurePath(const ForwardModel& forward, std::size_t n) {
  std::vector<Vec3> tips;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    Vec3 p;
    for (int i = 0; i < 3; ++i) {
      p[i] = 100.0 + 60.0 * std::sin(t + 2.0 * std::numbers::pi * i / 3.0);
    }
    tips.push_back(forward.Tip(p));
  }
  return tips;
}

struct Models {
  std::unique_ptr<InverseModel> bp;
  std::unique_ptr<InverseModel> analytical;
  std::unique_ptr<InversionModel> inversion_analytical;
  std::unique_ptr<InversionModel> inversion_bp;
  std::unique_ptr<InversionModel> inversion_spline;
  std::vector<Vec3> grid_tips;       // the data's measured tips, 1000 in turn
  std::vector<Vec3> path_analytical;  // 1000 tips on the analytical forward model's path
  std::vector<Vec3> path_bp;          // 1000 tips on the BP forward model's path
  std::vector<Vec3> path_spline;      // 1000 tips on the spline's path
};

const Models& GetModels() {
  static const Models models = [] {
    const BenchData& d = GetBenchData();
    Models m;
    TrainerOptions options;  // the paper's 3-13-3, LM to MSE 0.01
    m.bp = TrainBpInverse(d.train, options, d.limits, nullptr);
    const AnalyticalParameters params;  // the paper's k and l0
    m.analytical = std::make_unique<AnalyticalInverseModel>(params, d.limits);
    m.inversion_analytical = std::make_unique<InversionModel>(
        std::make_unique<AnalyticalForwardModel>(params), InversionOptions{}, d.limits);
    m.inversion_bp = std::make_unique<InversionModel>(TrainBpForward(d.train, options, nullptr),
                                                      InversionOptions{}, d.limits);
    std::vector<SampleRow> rows(d.train.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      rows[i].pressures_kpa = d.train.pressures_kpa[i];
      rows[i].tip_mm = d.train.tips_mm[i];
    }
    m.inversion_spline = std::make_unique<InversionModel>(FitSplineForward(rows, d.limits, SplineFitOptions{}),
                                                          InversionOptions{}, d.limits);
    m.grid_tips = Cycle(d.pairs.tips_mm, kBatch);
    m.path_analytical = PressurePath(m.inversion_analytical->forward(), kBatch);
    m.path_bp = PressurePath(m.inversion_bp->forward(), kBatch);
    m.path_spline = PressurePath(m.inversion_spline->forward(), kBatch);
    return m;
  }();
  return models;
}

void SetPerQuery(benchmark::State& state, std::size_t queries) {
  state.counters["s_per_query"] = benchmark::Counter(
      static_cast<double>(queries),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Share of answers with status ok (a sanity check, not a speed).
void SetOkShare(benchmark::State& state, const std::vector<Prediction>& answers) {
  double ok = 0;
  for (const auto& a : answers) ok += a.status == PredictionStatus::kOk ? 1 : 0;
  state.counters["ok_share"] = ok / static_cast<double>(answers.size());
}

void QueryOne(benchmark::State& state, const InverseModel& model, const std::vector<Vec3>& tips) {
  std::size_t i = 0;
  for (auto _ : state) {
    Prediction p = model.Predict(tips[i]);
    benchmark::DoNotOptimize(p);
    i = i + 1 == tips.size() ? 0 : i + 1;
  }
}

void QueryBatch(benchmark::State& state, const InverseModel& model, const std::vector<Vec3>& tips) {
  std::vector<Prediction> answers;
  for (auto _ : state) {
    answers = model.PredictBatch(tips);
    benchmark::DoNotOptimize(answers.data());
  }
  SetPerQuery(state, tips.size());
  SetOkShare(state, answers);
}

void QueryPath(benchmark::State& state, const InverseModel& model, const std::vector<Vec3>& tips) {
  std::vector<Prediction> answers;
  for (auto _ : state) {
    answers = model.PredictPath(tips);
    benchmark::DoNotOptimize(answers.data());
  }
  SetPerQuery(state, tips.size());
  SetOkShare(state, answers);
}

// One warm-started query: the next tip on the path from the previous answer.
void QueryWarmOne(benchmark::State& state, const InversionModel& model,
                  const std::vector<Vec3>& tips) {
  Vec3 previous = model.Solve(tips.back()).pressures_kpa;
  std::size_t i = 0;
  for (auto _ : state) {
    const InversionModel::Solution s = model.Solve(tips[i], &previous);
    previous = s.pressures_kpa;
    benchmark::DoNotOptimize(previous);
    i = i + 1 == tips.size() ? 0 : i + 1;
  }
}

void BM_BpQuery(benchmark::State& s) { QueryOne(s, *GetModels().bp, GetModels().grid_tips); }
void BM_BpBatch1000(benchmark::State& s) { QueryBatch(s, *GetModels().bp, GetModels().grid_tips); }
void BM_AnalyticalQuery(benchmark::State& s) {
  QueryOne(s, *GetModels().analytical, GetModels().grid_tips);
}
void BM_AnalyticalBatch1000(benchmark::State& s) {
  QueryBatch(s, *GetModels().analytical, GetModels().grid_tips);
}
void BM_InversionAnalyticalWarmQuery(benchmark::State& s) {
  QueryWarmOne(s, *GetModels().inversion_analytical, GetModels().path_analytical);
}
void BM_InversionAnalyticalWarmPath1000(benchmark::State& s) {
  QueryPath(s, *GetModels().inversion_analytical, GetModels().path_analytical);
}
void BM_InversionAnalyticalColdQuery(benchmark::State& s) {
  QueryOne(s, *GetModels().inversion_analytical, GetModels().path_analytical);
}
void BM_InversionAnalyticalColdBatch1000(benchmark::State& s) {
  QueryBatch(s, *GetModels().inversion_analytical, GetModels().path_analytical);
}
void BM_InversionBpWarmQuery(benchmark::State& s) {
  QueryWarmOne(s, *GetModels().inversion_bp, GetModels().path_bp);
}
void BM_InversionBpWarmPath1000(benchmark::State& s) {
  QueryPath(s, *GetModels().inversion_bp, GetModels().path_bp);
}
void BM_InversionBpColdQuery(benchmark::State& s) {
  QueryOne(s, *GetModels().inversion_bp, GetModels().path_bp);
}
void BM_InversionBpColdBatch1000(benchmark::State& s) {
  QueryBatch(s, *GetModels().inversion_bp, GetModels().path_bp);
}

void BM_InversionSplineWarmQuery(benchmark::State& s) {
  QueryWarmOne(s, *GetModels().inversion_spline, GetModels().path_spline);
}
void BM_InversionSplineWarmPath1000(benchmark::State& s) {
  QueryPath(s, *GetModels().inversion_spline, GetModels().path_spline);
}
void BM_InversionSplineColdQuery(benchmark::State& s) {
  QueryOne(s, *GetModels().inversion_spline, GetModels().path_spline);
}
void BM_InversionSplineColdBatch1000(benchmark::State& s) {
  QueryBatch(s, *GetModels().inversion_spline, GetModels().path_spline);
}

BENCHMARK(BM_BpQuery);
BENCHMARK(BM_BpBatch1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AnalyticalQuery);
BENCHMARK(BM_AnalyticalBatch1000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionAnalyticalWarmQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionAnalyticalWarmPath1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InversionAnalyticalColdQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionAnalyticalColdBatch1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InversionBpWarmQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionBpWarmPath1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InversionBpColdQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionBpColdBatch1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InversionSplineWarmQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionSplineWarmPath1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InversionSplineColdQuery)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InversionSplineColdBatch1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace softik::bench

BENCHMARK_MAIN();
