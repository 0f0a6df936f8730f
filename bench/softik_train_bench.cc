// softik's side of the peer comparison (bench/run_peers.py): trains the BP
// inverse model on a samples file's paper split, one warm-up then `--repeats`
// timed trainings (seconds around TrainBpInverse, in-process), and prints one
// JSON object with the same keys as bench/peers/*.py.
//
//   softik_train_bench --data samples.csv --solver lm --goal 0.0012 --max-iterations 2000
//
// Loss: training MSE on standardised outputs (solvers/trainer.h), the peers'
// loss too. Test metrics: core/metrics.h on the model's clipped predictions.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/metrics.h"
#include "core/types.h"
#include "solvers/train_bp.h"
#include "solvers/trainer.h"

namespace {

using softik::Vec3;

nlohmann::ordered_json Finite(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

int Run(int argc, char** argv) {
  CLI::App app{"softik_train_bench: timed BP training for the peer comparison"};
  std::string data_path;
  std::string solver = "lm";
  softik::TrainerOptions options;
  options.goal_mse = 0.0;
  options.max_iterations = 2000;
  int repeats = 1;
  app.add_option("--data", data_path, "samples CSV")->required();
  app.add_option("--solver", solver, "lm or gd")->capture_default_str();
  app.add_option("--hidden", options.hidden)->capture_default_str();
  app.add_option("--lr", options.learning_rate, "gd learning rate")->capture_default_str();
  app.add_option("--max-iterations", options.max_iterations)->capture_default_str();
  app.add_option("--goal", options.goal_mse, "stop at this training MSE (0: never)")
      ->capture_default_str();
  app.add_option("--seed", options.seed)->capture_default_str();
  std::string init = std::string(softik::ToString(options.init));
  app.add_option("--init", init, "nguyen-widrow or uniform")->capture_default_str();
  app.add_option("--init-scale", options.init_scale)->capture_default_str();
  app.add_option("--restarts", options.restarts)->capture_default_str();
  app.add_option("--input-decay", options.input_decay, "lambda of solvers/trainer.h")
      ->capture_default_str();
  app.add_option("--repeats", repeats, "timed trainings; seconds is their median")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (!softik::ParseTrainerKind(solver, &options.solver)) {
    std::fprintf(stderr, "softik_train_bench: error: --solver must be lm or gd\n");
    return 2;
  }
  if (!softik::ParseInitKind(init, &options.init)) {
    std::fprintf(stderr, "softik_train_bench: error: --init must be nguyen-widrow or uniform\n");
    return 2;
  }

  const softik::Pairs pairs = softik::AverageRepetitions(softik::ReadSamples(data_path));
  const softik::Split split = softik::MakeSplit(pairs, softik::SplitKind::kPaper);
  const softik::Pairs train = softik::Subset(pairs, split.train);
  const softik::Pairs test = softik::Subset(pairs, split.test);
  const softik::PressureLimits limits;

  softik::TrainingSummary summary;
  auto model = softik::TrainBpInverse(train, options, limits, &summary);  // warm-up
  std::vector<double> seconds;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    model = softik::TrainBpInverse(train, options, limits, &summary);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());

  std::vector<Vec3> predicted;
  for (const auto& p : model->PredictBatch(test.tips_mm)) predicted.push_back(p.pressures_kpa);
  const softik::PressureMetrics m =
      softik::ComputePressureMetrics(predicted, test.pressures_kpa, limits);

  nlohmann::ordered_json j;
  j["method"] = "softik-" + solver;
  j["library"] = "softik";
  j["seconds"] = seconds[seconds.size() / 2];
  j["seconds_all"] = seconds;
  j["iterations"] = summary.iterations;
  j["train_mse"] = Finite(summary.final_mse);
  j["goal_mse"] = options.goal_mse;
  j["goal_reached"] = summary.goal_reached;
  j["input_decay"] = options.input_decay;
  j["termination"] = summary.termination;
  j["test_r2"] = Finite(m.r2);
  j["test_mape_pct"] = Finite(m.mape_pct);
  j["n_zero_excluded"] = m.n_zero_excluded;
  j["n_train"] = train.size();
  j["n_test"] = test.size();
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softik_train_bench: error: %s\n", e.what());
    return 1;
  }
}
