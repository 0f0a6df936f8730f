// Deterministic parallel sweeps of BP trainings (Figs. 5 and 6): each
// training i is seeded from DeriveSeed(seed, i) and stored at index i, so the
// results do not depend on the thread count. The model is chosen on
// validation rows drawn (seeded) from the training rows, never on the test rows.
//
//   SweepData data = MakeSweepData(pairs, SplitKind::kPaper, 0.2, seed, limits);
//   auto specs = HiddenSweepSpecs({3, 13, 20, {"lm", "gd"}, 0.01}, seed);
//   auto results = RunSweep(specs, data, train_callback, threads);
//   HiddenChoice best = ChooseHidden(results);
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "core/metrics.h"
#include "core/types.h"
#include "models/inverse_model.h"

namespace softik {

// splitmix64 of (seed, index): the seed of run `index` of a sweep.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t index);

// The rows of a sweep: the split's training rows, less a seeded validation
// share, fit the networks; validation rows choose; test rows only report.
struct SweepData {
  Pairs fit;
  Pairs validation;
  Pairs test;
  PressureLimits limits;
};
// `validation_fraction` in (0, 0.5]; at least one row each for fit and validation.
SweepData MakeSweepData(const Pairs& pairs, SplitKind split, double validation_fraction,
                        std::uint64_t seed, const PressureLimits& limits);

// One training of a sweep.
struct SweepRunSpec {
  std::size_t index = 0;
  int hidden = 13;
  std::string trainer = "lm";  // "lm" or "gd"
  double lr = 0.01;            // gradient descent's learning rate (unused by lm)
  int repeat = 0;
  std::uint64_t seed = 0;
};

// What a training callback hands back.
struct TrainedRun {
  std::shared_ptr<const InverseModel> model;  // tip -> pressures
  int iterations = 0;
  double train_loss = 0.0;            // the trainer's own loss on the fit rows
  std::vector<double> loss_history;   // the trainer's loss every 10 iterations
  std::string termination;
  double seconds = 0.0;  // wall time: reported on stdout only, never in compared files
};
// Trains one network on `fit` rows as `spec` says. Called concurrently from
// several threads: it must only read shared state.
using TrainCallback = std::function<TrainedRun(const SweepRunSpec& spec, const Pairs& fit)>;

struct SweepRunResult {
  SweepRunSpec spec;
  TrainedRun trained;
  PressureMetrics validation;
  PressureMetrics test;
  double validation_loss = 0.0;  // mean squared error of z-scored pressures (fit rows' statistics)
  double test_loss = 0.0;
};

struct HiddenSweepOptions {
  int from = 3;
  int to = 13;
  int repeats = 20;
  std::vector<std::string> trainers = {"lm", "gd"};
  double lr = 0.01;
  bool IsValid(std::string* error) const;
};
// Runs in order: hidden, then trainer, then repeat.
std::vector<SweepRunSpec> HiddenSweepSpecs(const HiddenSweepOptions& options, std::uint64_t seed);

struct LrSweepOptions {
  std::vector<double> lrs = {0.0001, 0.001, 0.01, 0.1, 1.0};
  int hidden = 13;
  int repeats = 1;
  std::vector<std::string> trainers = {"gd", "lm"};
  bool IsValid(std::string* error) const;
};
// Runs in order: trainer, then lr, then repeat. The LM trainer has no
// learning rate: it runs once per repeat (lr recorded as 0), as the reference.
std::vector<SweepRunSpec> LrSweepSpecs(const LrSweepOptions& options, std::uint64_t seed);

// Trains every spec (ParallelFor over `threads`, 0 = all cores) and scores it
// on the validation and test rows. Results are in spec order. Shows a
// progress bar labelled `label` on a terminal.
std::vector<SweepRunResult> RunSweep(const std::vector<SweepRunSpec>& specs, const SweepData& data,
                                     const TrainCallback& train, int threads,
                                     const std::string& label = "sweep");

// Fig. 5's choice: the (trainer, hidden) whose validation R^2 has the highest
// median over repeats (ties: higher mean, then fewer neurons, then trainer
// name); the chosen run is that group's run with the best validation R^2.
struct HiddenChoice {
  std::string trainer;
  int hidden = 0;
  std::size_t run = 0;  // index into the results
  double median_validation_r2 = 0.0;
  double mean_validation_r2 = 0.0;
};
HiddenChoice ChooseHidden(const std::vector<SweepRunResult>& results);

// Fig. 6's choice among `trainer`'s runs: the learning rate whose mean final
// validation loss is lowest (non-finite losses lose); the run is its best repeat.
struct LrChoice {
  std::string trainer;
  double lr = 0.0;
  std::size_t run = 0;
  double mean_validation_loss = 0.0;
};
LrChoice ChooseLr(const std::vector<SweepRunResult>& results, const std::string& trainer);

// Quartiles and friends of a sample (for box plots); the sample is copied.
struct Summary5 {
  double min = 0.0, q1 = 0.0, median = 0.0, q3 = 0.0, max = 0.0, mean = 0.0;
  int n = 0;
};
Summary5 Summarise(std::vector<double> values);

// The sweep file's JSON (CLI.md keys: runs[] with hidden, lr, trainer, seed,
// r2, test_loss, iterations; best). No wall times unless `with_seconds`: the
// file must be byte-identical for every thread count.
nlohmann::ordered_json SweepJson(const std::string& kind, const std::vector<SweepRunResult>& results,
                                 const nlohmann::ordered_json& best, bool with_seconds);
// One row per run: index,hidden,trainer,lr,repeat,seed,iterations,train_loss,
// validation_r2,validation_loss,r2,test_loss,mape_pct,max_ape_pct,termination.
std::string SweepRunsCsv(const std::vector<SweepRunResult>& results);
// Loss histories: run,trainer,lr,iteration,loss (iteration = 10 k).
std::string SweepLossesCsv(const std::vector<SweepRunResult>& results);

}  // namespace softik
