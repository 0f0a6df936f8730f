// `softik train`: its arguments and what a training reports, shared by the
// per-kind training functions. commands_model.cc parses the command and
// dispatches on --model through TrainKinds(); a new kind adds one function
// `TrainOutcome TrainXxx(const TrainArgs&)` (declared here, defined in its own
// commands_*.cc) and one line in TrainKinds().
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/progress.h"
#include "core/types.h"
#include "models/bp_network.h"
#include "solvers/recipe.h"
#include "solvers/trainer.h"

namespace softik::app {

// The options the recipe sets are optional: unset, the recipe's value
// (solvers/recipe.h: paper = TrainerOptions' defaults, goal 0.01, 500 epochs,
// no decay, 1 restart; softik = early stopping within 1000 iterations, the
// decay grid, 3 restarts per decay); set, they override it.
struct TrainArgs {
  std::string data_path;               // --data SAMPLES.csv
  std::string model = "bp";            // --model bp|bp-hysteresis|ensemble|inversion
  std::string out_path;                // --out MODEL.json
  std::string recipe = "softik";       // --recipe softik|paper
  int hidden = 13;                     // --hidden
  std::string solver = "lm";           // --solver lm|gd
  double learning_rate = 0.01;         // --lr (gd)
  std::optional<int> epochs;           // --epochs: N_T (softik: the early stopping's cap)
  std::optional<double> goal;          // --goal: N_P, standardised training MSE
  std::string gd_mode = "batch";       // --gd-mode batch|online
  std::optional<int> restarts;         // --restarts (softik: per input decay)
  std::optional<double> input_decay;   // --input-decay (lambda, solvers/trainer.h; softik: no grid)
  std::optional<int> patience;         // --patience (softik): early stopping's patience, iterations
  std::optional<double> validation;    // --validation (softik): share of training rows held out
  int members = 5;                     // --members (ensemble)
  bool bootstrap = false;              // --bootstrap (ensemble): members on bootstrap samples
  std::string split = "paper";         // --split paper|all
  std::uint64_t seed = 1;              // --seed
  std::string limits = "0:200";        // --limits MIN:MAX kPa
  int threads = 0;                     // --threads (restarts in parallel; never changes a result)
  bool json = false;                   // --json
  std::string forward = "bp";          // --forward bp|analytical|spline (inversion)
  std::string calibration_path;        // --calibration analytical.json (inversion)
  std::optional<double> tolerance_mm;  // --tolerance-mm (inversion): reachable within this
  // Not an option: when set, the training stops once *stop is true (the
  // Python module's Ctrl-C; solvers/trainer.h TrainerOptions::stop).
  const std::atomic<bool>* stop = nullptr;
};

// The --json object (keys kind, iterations, train_loss, seconds, termination,
// ...) and the human-readable text of one training.
struct TrainOutcome {
  nlohmann::ordered_json json;
  std::string text;
};

// Returns work(), showing a progress line labelled `label` with the elapsed
// time on stderr while it runs, when stderr is a terminal (CLI.md: training
// shows progress there, and stays quiet otherwise).
template <typename Work>
auto WithProgress(const std::string& label, Work&& work) -> decltype(work()) {
  if (!Progress::Enabled()) return work();
  Progress bar(label, 1);
  std::atomic<bool> finished{false};
  std::thread ticker([&] {
    while (!finished.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      bar.Tick(0);
    }
  });
  struct Stop {
    std::atomic<bool>& finished;
    std::thread& ticker;
    ~Stop() {
      finished = true;
      ticker.join();
    }
  } stop{finished, ticker};
  auto result = work();
  bar.Tick(1);
  return result;
}

// Trains the kind args.model names (bp, inversion) and writes args.out_path:
// `softik train` and the Python module's train(). Throws an input Error for
// an unknown kind.
TrainOutcome Train(const TrainArgs& args);

// TrainerOptions from the arguments (the recipe's, with the explicit options
// over them); throws an input Error (exit 2) naming the option for unknown
// names or values out of range. For the softik recipe these are the base
// options of TrainBpNetworkRecipe (input_decay: the grid's first value).
TrainerOptions MakeTrainerOptions(const TrainArgs& args);

// How a kind's network is trained: the recipe and its settings.
struct NetworkTraining {
  RecipeKind recipe = RecipeKind::kSoftik;
  TrainerOptions options;  // paper: the options; softik: the recipe's base options
  SoftikRecipe softik;     // softik only
};
// From the arguments; an input Error for bad values, or softik-only options
// (--patience, --validation) with --recipe paper.
NetworkTraining MakeNetworkTraining(const TrainArgs& args);

// A network inputs -> outputs trained with `t`'s recipe (groups: rows that
// go together into validation, solvers/recipe.h; null: each row its own).
// `choice` (softik only) may be null.
BpNetwork TrainNetwork(const NetworkTraining& t, const std::vector<Vec3>& inputs,
                       const std::vector<Vec3>& outputs, const std::vector<std::size_t>* groups,
                       TrainingSummary* summary, RecipeChoice* choice);

// The options for the model file's provenance: the trainer options as used
// (softik: with the chosen input decay) and "recipe"; softik adds
// "recipe_choice" (RecipeChoice::ToJsonString).
nlohmann::ordered_json TrainingOptionsJson(const NetworkTraining& t, const RecipeChoice* choice);

// --model bp: trains the BP inverse model (tip -> pressures) on the split's
// training rows and writes the model file.
TrainOutcome TrainBp(const TrainArgs& args);

// --model ensemble and bp-hysteresis (app/commands_beyond.cc): the ensemble
// (members trained with the recipe's choices) and the history-aware inverse.
TrainOutcome TrainEnsembleKind(const TrainArgs& args);
TrainOutcome TrainHysteresisKind(const TrainArgs& args);

// --model inversion: the NLopt forward-model inversion baseline; --forward bp
// trains a BP network pressures -> tip on the split's training rows, --forward
// analytical takes --calibration (app/commands_inversion.cc).
TrainOutcome TrainInversion(const TrainArgs& args);

}  // namespace softik::app
