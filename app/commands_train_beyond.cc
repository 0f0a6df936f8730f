// `softik train --model ensemble|bp-hysteresis` (CLI.md): the ensemble and
// the history-aware inverse trained with the --recipe's options. Part of the
// training code the executable and the Python module share.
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
  if (args.model == "ensemble") opts["members"] = args.members;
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

}  // namespace

TrainOutcome TrainEnsembleKind(const TrainArgs& args) {
  if (args.tolerance_mm) throw InputError("--tolerance-mm is only for --model inversion");
  const NetworkTraining t = MakeNetworkTraining(args);
  const PressureLimits limits = ParseLimits(args.limits, "--limits");
  EnsembleOptions eo;
  eo.members = args.members;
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
  RecipeChoice choice;
  HysteresisSummary s;
  const auto model = WithProgress("train", [&] {
    const TrainerOptions o = RecipeOptions(t, tips, commanded, &groups, &choice);
    return TrainHysteresisModel(rows, HysteresisOptions{}, o, limits, &s);
  });
  nlohmann::ordered_json j = {
      {"kind", "bp-hysteresis"},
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
