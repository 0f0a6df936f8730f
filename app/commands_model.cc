// `softik train`, `softik predict` and `softik evaluate` (CLI.md): parse,
// call the libraries, print. Training dispatches on --model (TrainKinds);
// predict and evaluate work on every model kind through LoadModel.
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "app/cli_common.h"
#include "app/commands.h"
#include "app/train_command.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/metrics.h"
#include "core/parallel.h"
#include "core/version.h"
#include "models/ensemble_model.h"
#include "models/model_file.h"
#include "solvers/recipe.h"
#include "solvers/train_bp.h"

namespace softik::app {
namespace {

using TrainFn = std::function<TrainOutcome(const TrainArgs&)>;

// Every --model kind `softik train` can make.
const std::map<std::string, TrainFn>& TrainKinds() {
  static const std::map<std::string, TrainFn> kinds = {
      {"bp", &TrainBp},
      {"bp-hysteresis", &TrainHysteresisKind},
      {"ensemble", &TrainEnsembleKind},
      {"inversion", &TrainInversion},
  };
  return kinds;
}

std::string KindList() {
  std::string s;
  for (const auto& [name, fn] : TrainKinds()) s += (s.empty() ? "" : "|") + name;
  return s;
}

void RunTrain(const TrainArgs& args) {
  const TrainOutcome outcome = Train(args);
  if (args.json) {
    PrintJson(outcome.json);
  } else {
    std::cout << outcome.text;
  }
}

// Every target has a time: the targets are a path (warm starts help).
bool IsPath(const std::vector<Target>& targets) {
  for (const auto& t : targets) {
    if (!t.t_s.has_value()) return false;
  }
  return !targets.empty();
}

// Predictions of independent targets on up to `threads` threads; each is
// stored by index, so the result does not depend on the thread count.
std::vector<Prediction> PredictEach(const InverseModel& model, const std::vector<Vec3>& tips,
                                    int threads) {
  std::vector<Prediction> out(tips.size());
  ParallelFor(tips.size(), threads, [&](std::size_t i) { out[i] = model.Predict(tips[i]); });
  return out;
}

struct PredictArgs {
  std::string model_path, targets_path, out_path;
  bool independent = false;
  int threads = 0;
};

void RunPredict(const PredictArgs& args) {
  CheckOutputFile("--out", args.out_path, {{"--model", args.model_path}, {"--targets", args.targets_path}});
  const LoadedModel loaded = LoadModel(args.model_path);
  const std::vector<Target> targets = ReadTargets(args.targets_path);
  std::vector<Vec3> tips;
  tips.reserve(targets.size());
  for (const auto& t : targets) tips.push_back(t.tip_mm);
  const bool path = !args.independent && IsPath(targets);
  const std::vector<Prediction> predictions =
      path ? loaded.model->PredictPath(tips) : PredictEach(*loaded.model, tips, args.threads);
  std::vector<PredictionRow> rows(targets.size());
  int clamped = 0, unreachable = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    rows[i] = {targets[i], predictions[i]};
    clamped += predictions[i].status == PredictionStatus::kClamped;
    unreachable += predictions[i].status == PredictionStatus::kUnreachable;
  }
  const std::vector<std::string> comments = {
      "softik " + std::string(kVersion) + " predict",
      "model: " + args.model_path + " kind=" + std::string(loaded.model->kind()) +
          " name=" + loaded.model->name() + " limits=" + loaded.model->limits().ToString(),
      std::string("targets: ") + args.targets_path +
          (path ? " (path, warm-started)" : " (independent)")};
  // An ensemble adds its per-target uncertainty and a flag (models/ensemble_model.h).
  const auto* ensemble = dynamic_cast<const EnsembleModel*>(loaded.model.get());
  int flagged = 0;
  if (ensemble != nullptr) {
    WriteEnsemblePredictions(args.out_path, *ensemble, targets, comments);
    for (const auto& t : targets)
      flagged += ensemble->PredictWithUncertainty(t.tip_mm).high_uncertainty;
  } else {
    WritePredictions(args.out_path, rows, comments);
  }
  std::cout << "wrote " << rows.size() << " predictions to " << args.out_path << " (" << clamped
            << " clamped, " << unreachable << " unreachable"
            << (ensemble != nullptr ? ", " + std::to_string(flagged) + " high-uncertainty" : "")
            << ")\n";
}

struct EvaluateArgs {
  std::string model_path, data_path, split = "paper";
  bool json = false;
  int threads = 0;
};

void RunEvaluate(const EvaluateArgs& args) {
  const SplitKind split_kind = ParseSplit(args.split);
  const LoadedModel loaded = LoadModel(args.model_path);
  const Pairs pairs = AverageRepetitions(ReadSamples(args.data_path));
  const Split split = MakeSplit(pairs, split_kind);
  const Pairs test = Subset(pairs, split.test);
  const std::vector<Prediction> predictions =
      PredictEach(*loaded.model, test.tips_mm, args.threads);
  std::vector<Vec3> predicted;
  predicted.reserve(predictions.size());
  int clamped = 0, unreachable = 0;
  for (const auto& p : predictions) {
    predicted.push_back(p.pressures_kpa);
    clamped += p.status == PredictionStatus::kClamped;
    unreachable += p.status == PredictionStatus::kUnreachable;
  }
  const PressureMetrics m =
      ComputePressureMetrics(predicted, test.pressures_kpa, loaded.model->limits());
  if (args.json) {
    nlohmann::ordered_json j;
    j["n_pairs"] = m.n_pairs;
    j["mape_pct"] = JsonDouble(m.mape_pct);
    j["n_zero_excluded"] = m.n_zero_excluded;
    j["max_ape_pct"] = JsonDouble(m.max_ape_pct);
    j["r2"] = JsonDouble(m.r2);
    j["rmse_kpa"] = JsonDouble(m.rmse_kpa);
    j["rmse_pct_span"] = JsonDouble(m.rmse_pct_span);
    j["kind"] = std::string(loaded.model->kind());
    j["name"] = loaded.model->name();
    j["split"] = std::string(ToString(split_kind));
    j["n_rows"] = test.size();
    j["n_clamped"] = clamped;
    j["n_unreachable"] = unreachable;
    PrintJson(j);
    return;
  }
  std::printf("%s on %zu test rows of %s (split %s)\n", loaded.model->name().c_str(), test.size(),
              args.data_path.c_str(), std::string(ToString(split_kind)).c_str());
  std::printf("  MAPE     %.3f %% (%d pairs with 0 kPa excluded)\n", m.mape_pct, m.n_zero_excluded);
  std::printf("  max APE  %.3f %%\n", m.max_ape_pct);
  std::printf("  R^2      %.5f\n", m.r2);
  std::printf("  RMSE     %.3f kPa (%.3f %% of the %s kPa span)\n", m.rmse_kpa, m.rmse_pct_span,
              loaded.model->limits().ToString().c_str());
  std::printf("  status   %d clamped, %d unreachable of %zu\n", clamped, unreachable, test.size());
}

}  // namespace

TrainOutcome Train(const TrainArgs& args) {
  const auto it = TrainKinds().find(args.model);
  if (it == TrainKinds().end()) {
    throw InputError("--model: unknown kind '" + args.model + "' (expected " + KindList() + ")");
  }
  CheckOutputFile("--out", args.out_path,
                  {{"--data", args.data_path}, {"--calibration", args.calibration_path}});
  return it->second(args);
}

TrainerOptions MakeTrainerOptions(const TrainArgs& args) {
  RecipeKind recipe;
  if (!ParseRecipe(args.recipe, &recipe)) {
    throw InputError("--recipe: unknown recipe '" + args.recipe + "' (expected softik|paper)");
  }
  TrainerOptions o = recipe == RecipeKind::kPaper ? TrainerOptions{} : SoftikRecipeTrainerOptions();
  o.hidden = args.hidden;
  if (!ParseTrainerKind(args.solver, &o.solver)) {
    throw InputError("--solver: unknown solver '" + args.solver + "' (expected lm|gd)");
  }
  if (!ParseGdMode(args.gd_mode, &o.gd_mode)) {
    throw InputError("--gd-mode: unknown mode '" + args.gd_mode + "' (expected batch|online)");
  }
  o.learning_rate = args.learning_rate;
  if (args.epochs) o.max_iterations = *args.epochs;
  if (args.goal) o.goal_mse = *args.goal;
  o.seed = args.seed;
  if (args.restarts) o.restarts = *args.restarts;
  if (args.input_decay) {
    o.input_decay = *args.input_decay;
  } else if (recipe == RecipeKind::kSoftik) {
    o.input_decay = SoftikRecipe{}.input_decays.front();
  }
  o.num_threads = args.threads;
  o.stop = args.stop;
  std::string why;
  if (!o.IsValid(&why)) throw InputError("train: " + why);
  return o;
}

NetworkTraining MakeNetworkTraining(const TrainArgs& args) {
  NetworkTraining t;
  t.options = MakeTrainerOptions(args);  // validates --recipe
  ParseRecipe(args.recipe, &t.recipe);
  if (t.recipe == RecipeKind::kPaper) {
    if (args.patience) throw InputError("--patience is only for --recipe softik");
    if (args.validation) throw InputError("--validation is only for --recipe softik");
    return t;
  }
  if (args.input_decay) t.softik.input_decays = {*args.input_decay};
  if (args.patience) t.softik.patience = *args.patience;
  if (args.validation) t.softik.validation_fraction = *args.validation;
  if (t.softik.patience < 1) throw InputError("--patience: must be >= 1");
  if (!(t.softik.validation_fraction > 0.0 && t.softik.validation_fraction <= 0.5)) {
    throw InputError("--validation: must be in (0, 0.5]");
  }
  std::string why;
  if (!t.softik.IsValid(&why)) throw InputError("train: " + why);
  return t;
}

BpNetwork TrainNetwork(const NetworkTraining& t, const std::vector<Vec3>& inputs,
                       const std::vector<Vec3>& outputs, const std::vector<std::size_t>* groups,
                       TrainingSummary* summary, RecipeChoice* choice) {
  if (t.recipe == RecipeKind::kPaper) return TrainBpNetwork(inputs, outputs, t.options, summary);
  return TrainBpNetworkRecipe(inputs, outputs, groups, t.softik, t.options, summary, choice);
}

nlohmann::ordered_json TrainingOptionsJson(const NetworkTraining& t, const RecipeChoice* choice) {
  TrainerOptions used = t.options;
  if (t.recipe == RecipeKind::kSoftik && choice != nullptr) used.input_decay = choice->input_decay;
  nlohmann::ordered_json opts = nlohmann::ordered_json::parse(used.ToJsonString());
  // The paper recipe's provenance is the options alone, as before recipes.
  if (t.recipe == RecipeKind::kPaper) return opts;
  opts["recipe"] = std::string(ToString(t.recipe));
  if (t.recipe == RecipeKind::kSoftik && choice != nullptr) {
    opts["recipe_choice"] = nlohmann::ordered_json::parse(choice->ToJsonString(t.softik));
  }
  return opts;
}

TrainOutcome TrainBp(const TrainArgs& args) {
  if (args.tolerance_mm) throw InputError("--tolerance-mm is only for --model inversion");
  const NetworkTraining training = MakeNetworkTraining(args);
  const TrainerOptions& options = training.options;
  const PressureLimits limits = ParseLimits(args.limits);
  const SplitKind split_kind = ParseSplit(args.split);
  const Pairs pairs = AverageRepetitions(ReadSamples(args.data_path));
  const Split split = MakeSplit(pairs, split_kind);
  const Pairs train = Subset(pairs, split.train);

  TrainingSummary s;
  RecipeChoice choice;
  const auto model = WithProgress("train", [&] {
    if (training.recipe == RecipeKind::kPaper) return TrainBpInverse(train, options, limits, &s);
    return std::make_unique<BpInverseModel>(
        TrainNetwork(training, train.tips_mm, train.pressures_kpa, nullptr, &s, &choice), limits);
  });
  const Pairs test = Subset(pairs, split.test);
  const double test_mse = StandardisedMse(*model, test);
  // The test rows' R^2 of the pressures as `softik evaluate` reports it.
  double test_r2 = std::numeric_limits<double>::quiet_NaN();
  if (test.size() > 0) {
    std::vector<Vec3> predicted;
    for (const Prediction& p : PredictEach(*model, test.tips_mm, args.threads)) {
      predicted.push_back(p.pressures_kpa);
    }
    test_r2 = ComputePressureMetrics(predicted, test.pressures_kpa, limits).r2;
  }

  Provenance prov;
  prov.data_path = args.data_path;
  prov.data_sha256 = Sha256OfFile(args.data_path);
  nlohmann::ordered_json opts = TrainingOptionsJson(training, &choice);
  opts["split"] = std::string(ToString(split_kind));
  opts["limits"] = limits.ToString();
  prov.options_json = opts.dump();
  prov.seed = args.seed;
  SaveModel(args.out_path, *model, prov);

  TrainOutcome out;
  auto& j = out.json;
  j["kind"] = "bp";
  j["iterations"] = s.iterations;
  j["train_loss"] = JsonDouble(s.final_mse);
  j["seconds"] = s.seconds;
  j["termination"] = s.termination;
  j["goal_reached"] = s.goal_reached;
  j["solver"] = s.solver;
  j["hidden"] = s.hidden;
  j["goal"] = options.goal_mse;
  j["recipe"] = std::string(ToString(training.recipe));
  if (training.recipe == RecipeKind::kSoftik) {
    j["input_decay"] = choice.input_decay;
    j["validation_mse"] = JsonDouble(choice.validation_mse);
    j["n_validation"] = choice.validation_rows;
  }
  j["initial_loss"] = JsonDouble(s.initial_mse);
  j["test_loss"] = JsonDouble(test_mse);
  j["test_r2"] = JsonDouble(test_r2);
  j["n_train"] = train.size();
  j["n_test"] = split.test.size();
  j["restarts"] = s.restarts;
  j["best_restart"] = s.best_restart;
  j["restarts_reaching_goal"] = s.restarts_reaching_goal;
  j["total_iterations"] = s.total_iterations;
  nlohmann::ordered_json history = nlohmann::ordered_json::array();
  for (double x : s.loss_history) history.push_back(JsonDouble(x));
  j["loss_every_10"] = history;
  j["out"] = args.out_path;
  std::ostringstream text;
  text << s.BriefReport() << "\n"
       << "train MSE " << s.final_mse << ", test MSE " << test_mse << ", test R^2 " << test_r2
       << " (standardised outputs, " << train.size() << " train / " << split.test.size()
       << " test rows)\n"
       << "wrote " << args.out_path << "\n";
  out.text = text.str();
  return out;
}

void RegisterModelCommands(CLI::App& app) {
  {
    auto args = std::make_shared<TrainArgs>();
    // The recipe-set options, bound here and copied into args when given.
    struct Given {
      int epochs = 0, restarts = 0, patience = 0;
      double goal = 0.0, input_decay = 0.0, validation = 0.0;
    };
    auto given = std::make_shared<Given>();
    CLI::App* cmd = app.add_subcommand(
        "train", "train a model from samples (bp, bp-hysteresis, ensemble, inversion)");
    cmd->add_option("--data", args->data_path, "samples.csv (pressures -> tip)")->required();
    cmd->add_option("--model", args->model, "model kind: " + KindList())->capture_default_str();
    cmd->add_option("--recipe", args->recipe,
                    "softik: early stopping, input decay and the best restart chosen on "
                    "validation rows drawn from the training rows; paper: the paper's training "
                    "(goal 0.01, 500 epochs, no decay). Explicit options override the recipe's")
        ->capture_default_str();
    cmd->add_option("--out", args->out_path, "model file to write")->required();
    cmd->add_option("--hidden", args->hidden, "hidden neurons m of the 3-m-3 network")
        ->capture_default_str();
    cmd->add_option("--solver", args->solver, "lm (Ceres Levenberg-Marquardt) | gd (eq. 7)")
        ->capture_default_str();
    cmd->add_option("--lr", args->learning_rate, "learning rate eta (gd)")->capture_default_str();
    cmd->add_option("--epochs", given->epochs,
                    "N_T: max LM iterations or GD epochs (paper 500; softik 1000, the cap of "
                    "early stopping)");
    cmd->add_option("--goal", given->goal,
                    "N_P: stop at this training MSE, standardised (paper 0.01; softik 0: none)");
    cmd->add_option("--gd-mode", args->gd_mode, "gd: batch | online (per sample)")
        ->capture_default_str();
    cmd->add_option("--restarts", given->restarts,
                    "random initialisations, the best kept (paper 1; softik 3 per input decay, "
                    "the best on the validation rows)");
    cmd->add_option("--input-decay", given->input_decay,
                    "L2 penalty lambda/2 sum v^2 on the input->hidden weights; the goal stays on "
                    "the data MSE (paper 0; softik: chosen from 3e-5, 1e-4, 3e-4)");
    cmd->add_option("--patience", given->patience,
                    "softik: stop after this many iterations without a lower validation MSE (50)");
    cmd->add_option("--validation", given->validation,
                    "softik: share of the training rows held out as validation rows (0.2)");
    cmd->add_option("--members", args->members, "ensemble: networks")->capture_default_str();
    cmd->add_flag("--bootstrap", args->bootstrap,
                  "ensemble: each member trains on a bootstrap sample of the training pairs "
                  "(default: every member on every pair, from its own initialisation)");
    cmd->add_option("--split", args->split, "paper | all")->capture_default_str();
    cmd->add_option("--forward", args->forward, "inversion: forward model bp|analytical|spline")
        ->capture_default_str();
    cmd->add_option("--calibration", args->calibration_path,
                    "inversion: analytical.json from softik calibrate");
    cmd->add_option("--tolerance-mm", args->tolerance_mm,
                    "inversion: a target is reachable when the forward model comes within "
                    "this distance of it (default 1)");
    AddSeedOption(cmd, &args->seed);
    AddLimitsOption(cmd, &args->limits);
    AddThreadsOption(cmd, &args->threads);
    AddJsonFlag(cmd, &args->json);
    cmd->callback([args, given, cmd] {
      if (cmd->count("--epochs") > 0) args->epochs = given->epochs;
      if (cmd->count("--goal") > 0) args->goal = given->goal;
      if (cmd->count("--restarts") > 0) args->restarts = given->restarts;
      if (cmd->count("--input-decay") > 0) args->input_decay = given->input_decay;
      if (cmd->count("--patience") > 0) args->patience = given->patience;
      if (cmd->count("--validation") > 0) args->validation = given->validation;
      RunTrain(*args);
    });
  }
  {
    auto args = std::make_shared<PredictArgs>();
    CLI::App* cmd = app.add_subcommand("predict", "pressures for each target, any model file");
    cmd->add_option("--model", args->model_path, "model file")->required();
    cmd->add_option("--targets", args->targets_path, "targets.csv")->required();
    cmd->add_option("--out", args->out_path, "pressures.csv to write")->required();
    cmd->add_flag("--independent", args->independent,
                  "solve every target on its own (default: warm-start along the path when "
                  "every target has t_s)");
    AddThreadsOption(cmd, &args->threads);
    cmd->callback([args] { RunPredict(*args); });
  }
  {
    auto args = std::make_shared<EvaluateArgs>();
    CLI::App* cmd =
        app.add_subcommand("evaluate", "pressure-prediction accuracy on the split's test rows");
    cmd->add_option("--model", args->model_path, "model file")->required();
    cmd->add_option("--data", args->data_path, "samples.csv")->required();
    cmd->add_option("--split", args->split, "paper | all")->capture_default_str();
    AddJsonFlag(cmd, &args->json);
    AddThreadsOption(cmd, &args->threads);
    cmd->callback([args] { RunEvaluate(*args); });
  }
}

}  // namespace softik::app
