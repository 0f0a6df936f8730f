// `softik train --model ensemble|bp-hysteresis` (CLI.md): the ensemble and
// the history-aware inverse trained with the --recipe's options. Part of the
// training code the executable and the Python module share.
#include <algorithm>
#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/cli_common.h"
#include "app/train_command.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "models/model_file.h"
#include "solvers/recipe.h"
#include "solvers/train_beyond.h"

namespace softik::app {
namespace {

// Provenance and the kind's json/text: shared by the two kinds below.
TrainOutcome Finish(const TrainArgs& args, const InverseModel& model, const NetworkTraining& t,
                    const RecipeChoice* choice, std::size_t n_train, nlohmann::ordered_json j) {
  Provenance prov;
  prov.data_path = args.data_path;
  prov.data_sha256 = Sha256OfFile(args.data_path);
  nlohmann::ordered_json opts = TrainingOptionsJson(t, choice);
  opts["split"] = args.split;
  opts["limits"] = ParseLimits(args.limits).ToString();
  if (args.model == "ensemble") {
    opts["members"] = args.members;
    opts["bootstrap"] = args.bootstrap;
  }
  prov.options_json = opts.dump();
  prov.seed = args.seed;
  SaveModel(args.out_path, model, prov);
  j["recipe"] = std::string(ToString(t.recipe));
  if (choice != nullptr && t.recipe == RecipeKind::kSoftik) {
    j["input_decay"] = choice->input_decay;
    j["recipe_iterations"] = choice->iterations;
    j["validation_mse"] = JsonDouble(choice->validation_mse);
  }
  j["n_train"] = n_train;
  j["out"] = args.out_path;
  TrainOutcome out;
  out.json = j;
  out.text = model.name() + " trained on " + std::to_string(n_train) + " pairs (recipe " +
             std::string(ToString(t.recipe)) + ") -> " + args.out_path + "\n";
  return out;
}

// The trainer options the members or the hysteresis network train with: the
// paper recipe's as given; the softik recipe's chosen (decay, iterations) on
// validation rows drawn from `inputs` -> `outputs` (grouped by `groups`).
TrainerOptions RecipeOptions(const NetworkTraining& t, const std::vector<Vec3>& inputs,
                             const std::vector<Vec3>& outputs,
                             const std::vector<std::size_t>* groups, RecipeChoice* choice) {
  if (t.recipe == RecipeKind::kPaper) return t.options;
  TrainBpNetworkRecipe(inputs, outputs, groups, t.softik, t.options, nullptr, choice);
  return ChosenOptions(t.options, *choice);
}

// bp-hysteresis in the play form: the samples carry the sensors' pressures.
// Every row moves the valve model's operators; the training rows (`keep`)
// are fitted. The recipe's validation rows go by command.
TrainOutcome TrainPlayKind(const TrainArgs& args, const NetworkTraining& t, const PressureLimits& limits,
                           const SampleFile& samples, const std::set<std::array<double, 3>>& keep,
                           std::size_t n_train) {
  std::vector<bool> use(samples.rows.size());
  std::vector<Vec3> tips, realised;
  std::vector<std::size_t> groups;
  std::map<std::array<double, 3>, std::size_t> command_index;
  for (std::size_t n = 0; n < samples.rows.size(); ++n) {
    const SampleRow& r = samples.rows[n];
    const std::array<double, 3> c = {r.pressures_kpa[0], r.pressures_kpa[1], r.pressures_kpa[2]};
    use[n] = keep.count(c) != 0;
    if (!use[n]) continue;
    tips.push_back(r.tip_mm);
    realised.push_back(*r.measured_kpa);
    groups.push_back(command_index.emplace(c, command_index.size()).first->second);
  }
  RecipeChoice choice;
  PlayHysteresisSummary s;
  const auto model = WithProgress("train", [&] {
    const TrainerOptions o = RecipeOptions(t, tips, realised, &groups, &choice);
    return TrainPlayHysteresisModel(samples, use, o, limits, &s);
  });
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (const auto& w : s.weights) weights.push_back(w);
  nlohmann::ordered_json j = {
      {"kind", "bp-hysteresis"},
      {"form", "play"},
      {"play_widths_kpa", s.widths_kpa},
      {"play_weights", weights},
      {"play_rms_kpa", JsonDouble(s.play_rms_kpa)},
      {"plain_rms_kpa", JsonDouble(s.plain_rms_kpa)},
      {"rows", s.rows},
      {"iterations", t.recipe == RecipeKind::kSoftik ? choice.iterations : t.options.max_iterations},
      {"train_loss", s.final_mse},
      {"seconds", s.seconds},
      {"termination", "valve operators fitted, network trained"}};
  return Finish(args, *model, t, &choice, n_train, j);
}

}  // namespace

TrainOutcome TrainEnsembleKind(const TrainArgs& args) {
  if (args.tolerance_mm) throw InputError("--tolerance-mm is only for --model inversion");
  const NetworkTraining t = MakeNetworkTraining(args);
  const PressureLimits limits = ParseLimits(args.limits, "--limits");
  EnsembleOptions eo;
  eo.members = args.members;
  eo.bootstrap = args.bootstrap;
  eo.num_threads = args.threads;
  if (std::string why; !eo.IsValid(&why)) throw InputError("--members: " + why);
  const Pairs pairs = AverageRepetitions(ReadSamples(args.data_path));
  const Split split = MakeSplit(pairs, ParseSplit(args.split));
  const Pairs train = Subset(pairs, split.train);
  RecipeChoice choice;
  EnsembleSummary s;
  const auto model = WithProgress("train", [&] {
    const TrainerOptions o = RecipeOptions(t, train.tips_mm, train.pressures_kpa, nullptr, &choice);
    return TrainEnsemble(train, eo, o, limits, &s);
  });
  double mean_mse = 0.0;
  for (double m : s.member_mse) mean_mse += m / static_cast<double>(s.member_mse.size());
  nlohmann::ordered_json j = {
      {"kind", "ensemble"},
      {"members", s.members},
      {"bootstrap", args.bootstrap},
      {"flag_threshold_kpa", s.flag_threshold_kpa},
      {"iterations",
       t.recipe == RecipeKind::kSoftik ? choice.iterations : t.options.max_iterations},
      {"train_loss", JsonDouble(mean_mse)},
      {"seconds", s.seconds},
      {"termination", "members trained"}};
  return Finish(args, *model, t, &choice, train.size(), j);
}

TrainOutcome TrainHysteresisKind(const TrainArgs& args) {
  if (args.tolerance_mm) throw InputError("--tolerance-mm is only for --model inversion");
  const NetworkTraining t = MakeNetworkTraining(args);
  const PressureLimits limits = ParseLimits(args.limits, "--limits");
  const SampleFile samples = ReadSamples(args.data_path);
  const Pairs pairs = AverageRepetitions(samples);
  const Split split = MakeSplit(pairs, ParseSplit(args.split));
  const Pairs train = Subset(pairs, split.train);
  std::set<std::array<double, 3>> keep;
  for (const Vec3& p : train.pressures_kpa) keep.insert({p[0], p[1], p[2]});
  std::vector<HistorySample> rows;
  for (const HistorySample& h : WithHistory(samples, limits)) {
    if (keep.count({h.commanded_kpa[0], h.commanded_kpa[1], h.commanded_kpa[2]})) rows.push_back(h);
  }
  // Validation rows by command: the repetitions of one command go together.
  std::vector<Vec3> tips, commanded;
  std::vector<std::size_t> groups;
  std::map<std::array<double, 3>, std::size_t> command_index;
  for (const HistorySample& h : rows) {
    tips.push_back(h.tip_mm);
    commanded.push_back(h.commanded_kpa);
    const std::array<double, 3> c = {h.commanded_kpa[0], h.commanded_kpa[1], h.commanded_kpa[2]};
    groups.push_back(command_index.emplace(c, command_index.size()).first->second);
  }
  if (rows.empty()) throw InputError("bp-hysteresis: no training rows");
  const bool measured = std::all_of(samples.rows.begin(), samples.rows.end(),
                                    [](const SampleRow& r) { return r.measured_kpa.has_value(); });
  if (measured) return TrainPlayKind(args, t, limits, samples, keep, train.size());
  RecipeChoice choice;
  HysteresisSummary s;
  const auto model = WithProgress("train", [&] {
    const TrainerOptions o = RecipeOptions(t, tips, commanded, &groups, &choice);
    return TrainHysteresisModel(rows, HysteresisOptions{}, o, limits, &s);
  });
  nlohmann::ordered_json j = {
      {"kind", "bp-hysteresis"},
      {"form", "offset"},
      {"offset_kpa", {s.offset_kpa[0], s.offset_kpa[1], s.offset_kpa[2]}},
      {"delta_kpa", s.delta_kpa},
      {"rows", s.rows},
      {"iterations",
       t.recipe == RecipeKind::kSoftik ? choice.iterations : t.options.max_iterations},
      {"train_loss", s.final_mse},
      {"residual_rms_kpa", s.residual_rms_kpa},
      {"seconds", s.seconds},
      {"termination", "alternations done"}};
  return Finish(args, *model, t, &choice, train.size(), j);
}

}  // namespace softik::app
