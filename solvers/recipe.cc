#include "solvers/recipe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "core/seed.h"

namespace softik {
namespace {

StandardisedData Standardise(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                             const std::vector<std::size_t>& rows, const Standardisation& in,
                             const Standardisation& out) {
  StandardisedData d;
  d.inputs.reserve(rows.size());
  d.targets.reserve(rows.size());
  for (std::size_t n : rows) {
    d.inputs.push_back(in.Apply(inputs[n]));
    d.targets.push_back(out.Apply(outputs[n]));
  }
  return d;
}

std::vector<Vec3> Pick(const std::vector<Vec3>& v, const std::vector<std::size_t>& rows) {
  std::vector<Vec3> out;
  out.reserve(rows.size());
  for (std::size_t n : rows) out.push_back(v[n]);
  return out;
}

void CheckRows(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
               const std::vector<std::size_t>* groups) {
  if (inputs.empty()) throw InputError("training: no training rows");
  if (inputs.size() != outputs.size()) {
    throw InputError("training: " + std::to_string(inputs.size()) + " inputs but " +
                     std::to_string(outputs.size()) + " outputs");
  }
  if (groups != nullptr && groups->size() != inputs.size()) {
    throw InputError("training: row groups and rows differ in number");
  }
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    if (!inputs[n].allFinite() || !outputs[n].allFinite()) {
      throw InputError("training: row " + std::to_string(n + 1) + " is not finite");
    }
  }
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool ParseRecipe(std::string_view text, RecipeKind* kind) {
  if (text == "softik") return *kind = RecipeKind::kSoftik, true;
  if (text == "paper") return *kind = RecipeKind::kPaper, true;
  return false;
}

std::string_view ToString(RecipeKind kind) {
  return kind == RecipeKind::kSoftik ? "softik" : "paper";
}

bool SoftikRecipe::IsValid(std::string* error) const {
  if (!(validation_fraction > 0.0 && validation_fraction <= 0.5)) {
    *error = "validation fraction must be in (0, 0.5]";
    return false;
  }
  if (input_decays.empty()) {
    *error = "the input decay grid needs at least one value";
    return false;
  }
  for (double d : input_decays) {
    if (!std::isfinite(d) || d < 0.0) {
      *error = "input decays must be finite and >= 0";
      return false;
    }
  }
  if (patience < 1 || patience > 1000000) {
    *error = "patience must be in [1, 1000000] (got " + std::to_string(patience) + ")";
    return false;
  }
  return true;
}

TrainerOptions SoftikRecipeTrainerOptions() {
  TrainerOptions o;
  o.goal_mse = 0.0;
  o.max_iterations = 1000;
  o.restarts = 3;
  return o;
}

std::string RecipeChoice::ToJsonString(const SoftikRecipe& recipe) const {
  nlohmann::ordered_json j;
  j["recipe"] = "softik";
  j["validation_fraction"] = recipe.validation_fraction;
  j["patience"] = recipe.patience;
  j["input_decays"] = recipe.input_decays;
  j["refit"] = refit;
  j["fit_rows"] = fit_rows;
  j["validation_rows"] = validation_rows;
  j["chosen"] = {{"input_decay", input_decay},
                 {"restart", restart},
                 {"iterations", iterations},
                 {"validation_mse", validation_mse}};
  nlohmann::ordered_json c = nlohmann::ordered_json::array();
  for (const RecipeCandidate& k : candidates) {
    c.push_back({{"input_decay", k.input_decay},
                 {"restart", k.restart},
                 {"iterations", k.iterations},
                 {"best_iteration", k.best_iteration},
                 {"validation_mse", std::isfinite(k.validation_mse)
                                        ? nlohmann::ordered_json(k.validation_mse)
                                        : nlohmann::ordered_json(nullptr)}});
  }
  j["candidates"] = c;
  return j.dump();
}

std::vector<bool> ValidationRows(std::size_t rows, const std::vector<std::size_t>* groups,
                                 double fraction, std::uint64_t seed) {
  if (!(fraction > 0.0 && fraction <= 0.5)) {
    throw InputError("validation fraction must be in (0, 0.5]");
  }
  // The distinct groups in order of first appearance.
  std::vector<std::size_t> group_of(rows);
  std::size_t n_groups = 0;
  if (groups == nullptr) {
    for (std::size_t i = 0; i < rows; ++i) group_of[i] = i;
    n_groups = rows;
  } else {
    std::map<std::size_t, std::size_t> index;
    for (std::size_t i = 0; i < rows; ++i) {
      const auto [it, inserted] = index.emplace((*groups)[i], index.size());
      group_of[i] = it->second;
    }
    n_groups = index.size();
  }
  std::vector<std::size_t> order(n_groups);
  for (std::size_t g = 0; g < n_groups; ++g) order[g] = g;
  // Fisher-Yates with splitmix64: the same on every platform.
  for (std::size_t i = n_groups; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(SplitMix64(seed ^ SplitMix64(i)) % i);
    std::swap(order[i - 1], order[j]);
  }
  const std::size_t n_val = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(fraction * static_cast<double>(n_groups))));
  std::vector<bool> held(n_groups, false);
  for (std::size_t k = 0; k < n_val && k < n_groups; ++k) held[order[k]] = true;
  std::vector<bool> mask(rows, false);
  std::size_t fit = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    mask[i] = held[group_of[i]];
    fit += !mask[i];
  }
  if (n_groups < 2 || fit < 4) {
    throw InputError("too few training rows (" + std::to_string(rows) +
                     ") for the softik recipe's validation rows; train with --recipe paper");
  }
  return mask;
}

namespace {

// What the recipe did, as TrainingSummary reports it: the final training's
// iterations and losses, every candidate's iterations in the total.
void FillRecipeSummary(const TrainerOptions& base, const SoftikRecipe& recipe, const TrainingRun& final_run,
                       const std::vector<RecipeCandidate>& candidates, std::size_t best, std::size_t n_rows,
                       std::chrono::steady_clock::time_point start, TrainingSummary* summary) {
  int total = final_run.iterations;
  for (const RecipeCandidate& c : candidates) total += c.iterations;
  summary->solver = std::string(ToString(base.solver));
  if (base.solver == TrainerKind::kGradientDescent) {
    summary->solver += std::string("-") + std::string(ToString(base.gd_mode));
  }
  summary->hidden = base.hidden;
  summary->num_parameters = BpNumParameters(base.hidden);
  summary->num_rows = static_cast<int>(n_rows);
  summary->iterations = final_run.iterations;
  summary->total_iterations = total;
  summary->loss_history = final_run.loss_history;
  summary->initial_mse = final_run.initial_mse;
  summary->final_mse = final_run.final_mse;
  summary->termination = recipe.refit ? "softik recipe: " + std::to_string(final_run.iterations) +
                                            " iterations chosen by early stopping"
                                      : final_run.termination;
  summary->goal_reached = final_run.goal_reached;
  summary->restarts = static_cast<int>(candidates.size());
  summary->best_restart = static_cast<int>(best);
  summary->restarts_reaching_goal = 0;
  summary->seconds = Seconds(start);
}

}  // namespace

BpNetwork TrainBpNetworkRecipe(const std::vector<Vec3>& inputs, const std::vector<Vec3>& outputs,
                               const std::vector<std::size_t>* groups, const SoftikRecipe& recipe,
                               const TrainerOptions& base, TrainingSummary* summary,
                               RecipeChoice* choice) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  if (!recipe.IsValid(&why)) throw InputError("recipe: " + why);
  if (!base.IsValid(&why)) throw InputError("trainer options: " + why);
  CheckRows(inputs, outputs, groups);

  const std::vector<bool> held =
      ValidationRows(inputs.size(), groups, recipe.validation_fraction,
                     SplitMix64(base.seed ^ 0x7265636970650000ULL));  // "recipe"
  std::vector<std::size_t> fit_rows, val_rows, all_rows;
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    (held[n] ? val_rows : fit_rows).push_back(n);
    all_rows.push_back(n);
  }
  const std::vector<Vec3> fit_in = Pick(inputs, fit_rows), fit_out = Pick(outputs, fit_rows);
  const Standardisation fit_in_s = Standardisation::Of(fit_in);
  const Standardisation fit_out_s = Standardisation::Of(fit_out);
  const StandardisedData fit = Standardise(inputs, outputs, fit_rows, fit_in_s, fit_out_s);
  const StandardisedData validation = Standardise(inputs, outputs, val_rows, fit_in_s, fit_out_s);

  // Candidates: decays outermost, restarts inside.
  const std::size_t n_decays = recipe.input_decays.size();
  const std::size_t n_restarts = static_cast<std::size_t>(base.restarts);
  const std::size_t n = n_decays * n_restarts;
  std::vector<RecipeCandidate> candidates(n);
  std::vector<std::vector<double>> params(n);
  const EarlyStopping stopping{&validation, recipe.patience};
  ParallelFor(n, base.num_threads, [&](std::size_t k) {
    TrainerOptions o = base;
    o.input_decay = recipe.input_decays[k / n_restarts];
    o.num_threads = 1;
    o.restarts = 1;
    const int restart = static_cast<int>(k % n_restarts);
    params[k] = InitialParameters(o, restart);
    if (o.StopRequested()) return;
    const TrainingRun run = MakeTrainer(o)->Minimise(fit, &params[k], stopping);
    RecipeCandidate& c = candidates[k];
    c.input_decay = o.input_decay;
    c.restart = restart;
    c.iterations = run.iterations;
    c.best_iteration = std::max(run.best_iteration, 0);
    c.validation_mse = run.validation_mse;
  });
  if (base.StopRequested()) throw RuntimeError("training interrupted");
  const auto key = [](double v) {
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  };
  std::size_t best = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (key(candidates[k].validation_mse) < key(candidates[best].validation_mse)) best = k;
  }
  const RecipeCandidate& w = candidates[best];

  TrainerOptions final_options = base;
  final_options.input_decay = w.input_decay;
  final_options.num_threads = 1;
  final_options.restarts = 1;
  BpNetwork network;
  TrainingRun final_run;
  std::size_t n_rows = fit_rows.size();
  if (recipe.refit) {
    // The winner's initialisation again, on every row, for its iterations.
    const Standardisation in = Standardisation::Of(inputs);
    const Standardisation out = Standardisation::Of(outputs);
    const StandardisedData all = Standardise(inputs, outputs, all_rows, in, out);
    final_options.max_iterations = std::max(1, w.best_iteration);
    std::vector<double> p = InitialParameters(final_options, w.restart);
    final_run = MakeTrainer(final_options)->Minimise(all, &p);
    network = BpNetwork(base.hidden, in, out);
    network.set_input_range(InputRange::Of(inputs));
    network.set_parameters(p);
    n_rows = all_rows.size();
  } else {
    network = BpNetwork(base.hidden, fit_in_s, fit_out_s);
    network.set_input_range(InputRange::Of(fit_in));
    network.set_parameters(params[best]);
    final_run.iterations = w.best_iteration;
    final_run.final_mse = StandardisedMse(base.hidden, params[best], fit);
    final_run.initial_mse =
        StandardisedMse(base.hidden, InitialParameters(final_options, w.restart), fit);
    final_run.termination = "early stopping (validation)";
  }
  if (base.StopRequested()) throw RuntimeError("training interrupted");

  if (choice != nullptr) {
    choice->fit_rows = fit_rows.size();
    choice->validation_rows = val_rows.size();
    choice->input_decay = w.input_decay;
    choice->restart = w.restart;
    choice->iterations = std::max(1, w.best_iteration);
    choice->validation_mse = w.validation_mse;
    choice->refit = recipe.refit;
    choice->candidates = candidates;
  }
  if (summary != nullptr) {
    FillRecipeSummary(base, recipe, final_run, candidates, best, n_rows, start, summary);
  }
  return network;
}

TrainerOptions ChosenOptions(const TrainerOptions& base, const RecipeChoice& choice) {
  TrainerOptions o = base;
  o.input_decay = choice.input_decay;
  o.max_iterations = std::max(1, choice.iterations);
  o.goal_mse = 0.0;
  o.restarts = 1;
  return o;
}

}  // namespace softik
