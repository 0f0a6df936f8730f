// Training recipes of the BP network (CLI.md: `softik train --recipe
// softik|paper`).
//
// - paper: the paper's training, TrainerOptions' defaults (goal 0.01, 500
//   epochs, no input decay, one initialisation); TrainBpNetwork as it is.
// - softik (the default): trains for the lowest error on validation rows drawn
//   (seeded) from the training rows, never the test rows:
//     1. a share `validation_fraction` of the rows (of the row groups, when
//        the rows come in groups such as repetitions of one command) is held
//        out; the rest are the fit rows, standardised with their own
//        statistics;
//     2. for every input decay of the grid and every restart, LM (or GD)
//        trains on the fit rows with early stopping on the validation MSE
//        (solvers/trainer.h EarlyStopping);
//     3. the candidate with the lowest validation MSE wins (ties: the lowest
//        index, decays outermost), fixing the decay, the restart and the
//        number of iterations;
//     4. with `refit`, the winner's initialisation is trained again on all
//        the rows with the chosen decay for the chosen number of iterations.
//   Deterministic: the candidates run in parallel, each stored by index.
//
//   SoftikRecipe r;                       // the defaults below
//   TrainerOptions base = SoftikRecipeTrainerOptions();   // goal 0, 3 restarts
//   RecipeChoice c;
//   BpNetwork net = TrainBpNetworkRecipe(in, out, nullptr, r, base, &summary, &c);
//   TrainerOptions fixed = ChosenOptions(base, c);  // the same choices for
//                                                   // another network (ensemble members)
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "models/bp_network.h"
#include "solvers/trainer.h"

namespace softik {

enum class RecipeKind {
  kSoftik,  // "softik": early stopping, decay grid, best restart on validation rows
  kPaper,   // "paper": the paper's training
};
bool ParseRecipe(std::string_view text, RecipeKind* kind);
std::string_view ToString(RecipeKind kind);

struct SoftikRecipe {
  // Share of the training rows (or row groups) held out as validation rows.
  double validation_fraction = 0.2;
  // Candidate input decays lambda (solvers/trainer.h).
  std::vector<double> input_decays = {3e-5, 1e-4, 3e-4};
  // Early stopping: iterations without a lower validation MSE before a
  // candidate stops (>= 1).
  int patience = 50;
  // Retrain the winner on all rows (fit + validation) for its iterations.
  bool refit = true;
  bool IsValid(std::string* error) const;
};

// TrainerOptions' defaults with the softik recipe's: no goal (early stopping
// decides), at most 1000 iterations, 3 restarts per decay.
TrainerOptions SoftikRecipeTrainerOptions();

struct RecipeCandidate {
  double input_decay = 0.0;
  int restart = 0;
  int iterations = 0;      // run on the fit rows
  int best_iteration = 0;  // the lowest validation MSE's
  double validation_mse = 0.0;
};

// What the softik recipe chose, for the model file's provenance.
struct RecipeChoice {
  std::size_t fit_rows = 0;
  std::size_t validation_rows = 0;
  double input_decay = 0.0;
  int restart = 0;
  int iterations = 0;           // the winner's best iteration (>= 1)
  double validation_mse = 0.0;  // the winner's, standardised on the fit rows
  bool refit = true;
  std::vector<RecipeCandidate> candidates;  // decays outermost, then restarts
  // {"recipe": "softik", "validation_fraction", "patience", "input_decays",
  //  "chosen": {...}, "candidates": [...]} as a JSON object text.
  std::string ToJsonString(const SoftikRecipe& recipe) const;
};

// Which rows are validation rows: a seeded share `fraction` of the groups
// (rows with equal groups[i] go together; null: every row its own group),
// at least one group, and at least 4 rows left to fit; throws an input Error
// when the rows are too few. The same on every platform.
std::vector<bool> ValidationRows(std::size_t rows, const std::vector<std::size_t>* groups,
                                 double fraction, std::uint64_t seed);

// The softik recipe on rows inputs -> outputs (raw units), `groups` as in
// ValidationRows. `base` gives the hidden size, solver, seed, threads, the
// iteration cap, the restarts per decay and the goal (0: none); its
// input_decay is ignored (the grid is recipe.input_decays). Throws an input
// Error for invalid options or too few rows. `summary` and `choice` may be null.
BpNetwork TrainBpNetworkRecipe(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                               const std::vector<std::size_t>* groups, const SoftikRecipe& recipe,
                               const TrainerOptions& base, TrainingSummary* summary,
                               RecipeChoice* choice);

// `base` with the choice fixed: the chosen decay, choice.iterations
// iterations, no goal, one initialisation.
TrainerOptions ChosenOptions(const TrainerOptions& base, const RecipeChoice& choice);

}  // namespace softik
