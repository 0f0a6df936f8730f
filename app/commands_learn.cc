// `softik learn` (CLI.md): self-improving learning (studies/learn.h). The
// model file's kind and provenance give what each round retrains: the same
// kind with the same options, through `softik train`'s code.
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli_common.h"
#include "app/commands.h"
#include "app/train_command.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/rig_factory.h"
#include "models/model_file.h"
#include "studies/figure8.h"
#include "studies/learn.h"
#include "studies/report.h"

namespace softik::app {
namespace {

struct LearnArgs {
  std::string model, data, targets, out;
  RigArgs rig;
  std::uint64_t seed = 1;
  LearnOptions options;
  int threads = 0;
  bool json = false;
};

// A member of the provenance's options of the expected JSON type, or an
// input Error naming the model file.
const nlohmann::json* Option(const nlohmann::json& opts, const char* key, nlohmann::json::value_t type,
                             const std::string& path, bool required) {
  const auto it = opts.find(key);
  if (it == opts.end()) {
    if (required) throw InputError(path + ": the provenance's options have no '" + key + "' to learn with");
    return nullptr;
  }
  const bool number = type == nlohmann::json::value_t::number_float;
  if (number ? !it->is_number() : it->type() != type) {
    throw InputError(path + ": the provenance's option '" + key + "' has the wrong type");
  }
  return &*it;
}

// The training arguments the model was made with, as far as its provenance
// records them: the kind, the recipe, the network's size and solver, the
// ensemble's members, the limits and the seed. The softik recipe chooses its
// iterations, decay and restarts again on each round's data; the paper's
// keeps the recorded ones. Every round trains on all its rows (--split all):
// the drive along the targets is the learned model's test.
TrainArgs ArgsFromModel(const LoadedModel& m, const std::string& path) {
  const std::string kind(m.model->kind());
  if (kind != "bp" && kind != "bp-hysteresis" && kind != "ensemble" && kind != "inversion") {
    throw InputError("learn: a model of kind '" + kind + "' does not learn from samples (" + path +
                     "; expected bp, bp-hysteresis, ensemble or inversion with --forward bp)");
  }
  nlohmann::json opts;
  try {
    opts = nlohmann::json::parse(m.provenance.options_json.empty() ? "{}" : m.provenance.options_json);
  } catch (const nlohmann::json::exception&) {
    throw InputError(path + ": the provenance's options are not JSON");
  }
  if (!opts.is_object()) throw InputError(path + ": the provenance's options are not an object");
  using T = nlohmann::json::value_t;
  TrainArgs a;
  if (kind == "inversion") {
    // The forward model first: only a BP forward network learns from driven
    // samples (the spline needs a grid, the analytical model an elongation run).
    a.forward = Option(opts, "forward", T::string, path, true)->get<std::string>();
    if (a.forward != "bp") {
      throw InputError("learn: an inversion of the " + a.forward + " forward model does not learn from " +
                       "driven samples (" + path + "; only --forward bp does)");
    }
  }
  a.model = kind;
  a.split = "all";
  a.seed = m.provenance.seed;
  a.limits = m.model->limits().ToString();
  const auto* recipe = Option(opts, "recipe", T::string, path, false);
  a.recipe = recipe ? recipe->get<std::string>() : "paper";
  a.hidden = Option(opts, "hidden", T::number_float, path, true)->get<int>();
  a.solver = Option(opts, "solver", T::string, path, true)->get<std::string>();
  a.learning_rate = Option(opts, "learning_rate", T::number_float, path, true)->get<double>();
  if (const auto* g = Option(opts, "gd_mode", T::string, path, false)) a.gd_mode = g->get<std::string>();
  if (a.recipe == "paper") {
    a.epochs = Option(opts, "max_iterations", T::number_float, path, true)->get<int>();
    a.goal = Option(opts, "goal_mse", T::number_float, path, true)->get<double>();
    a.restarts = Option(opts, "restarts", T::number_float, path, true)->get<int>();
    a.input_decay = Option(opts, "input_decay", T::number_float, path, true)->get<double>();
  }
  if (kind == "ensemble") {
    a.members = Option(opts, "members", T::number_float, path, true)->get<int>();
    // Ensembles trained before the option was recorded were bootstrap ensembles.
    const auto* bootstrap = Option(opts, "bootstrap", T::boolean, path, false);
    a.bootstrap = bootstrap ? bootstrap->get<bool>() : true;
  }
  if (kind == "inversion") {
    if (const auto* inv = Option(opts, "inversion", T::object, path, false)) {
      if (const auto* tol = Option(*inv, "tolerance_mm", T::number_float, path, false)) {
        a.tolerance_mm = tol->get<double>();
      }
    }
  }
  return a;
}

std::string DriveLine(const LearnDrive& d) {
  std::string s = d.model + ": mean " + Fixed(d.measured.mean_mm, 3) + " mm, max " + Fixed(d.measured.max_mm, 3) +
                  " mm";
  if (d.truth) s += " (noise-free tip: mean " + Fixed(d.truth->mean_mm, 3) + " mm)";
  return s;
}

void RunLearn(const LearnArgs& a) {
  std::string why;
  if (!a.options.IsValid(&why)) throw InputError(why);
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"--model", a.model}, {"--data", a.data}, {"--targets", a.targets}, {"--rig-config", a.rig.rig_config}};
  CheckLearnOutputs(a.out, a.options.rounds, inputs);
  const LoadedModel m = LoadModel(a.model);
  TrainArgs base = ArgsFromModel(m, a.model);
  base.threads = a.threads;
  LearnInputs in;
  in.start = m.model.get();
  in.data = ReadSamples(a.data);
  in.targets_mm = TargetTips(ReadTargets(a.targets));
  std::unique_ptr<Rig> rig = MakeRig(MakeRigOptions(a.rig, a.seed));
  in.rig = rig.get();
  in.out_dir = a.out;
  in.comments = {"model file " + a.model + " sha256=" + Sha256OfFile(a.model),
                 "targets " + a.targets + " sha256=" + Sha256OfFile(a.targets)};
  const Retrain retrain = [&base](const std::string& samples, const std::string& model) {
    TrainArgs t = base;
    t.data_path = samples;
    t.out_path = model;
    Train(t);
    return std::move(LoadModel(model).model);
  };
  const int rounds = a.options.rounds;
  const LearnResult r = RunLearning(in, a.options, retrain, [&](const LearnRound& round) {
    std::cerr << "learn: round " << round.round << "/" << rounds << ": drove " << DriveLine(round.drive)
              << "; retrained on " << round.rows << " rows in " << Fixed(round.train_seconds, 1) << " s\n";
  });
  if (a.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(FormatLearnJson(r));
    j["out"] = a.out;
    PrintJson(j);
    return;
  }
  std::cout << "after " << rounds << " rounds, along the targets again:\n  " << DriveLine(r.start_check)
            << "\n  " << DriveLine(r.final_check) << "\n"
            << "the last model's " << (r.final_check.truth ? "noise-free" : "measured") << " mean error is "
            << Fixed(r.Ratio(), 3) << "x the starting model's\n"
            << "wrote " << a.out << "/model.json, learn.json, report.md, error-by-round.svg, round-1.."
            << rounds << "/, check/\n";
}

}  // namespace

void RegisterLearnCommand(CLI::App& app) {
  auto a = std::make_shared<LearnArgs>();
  CLI::App* cmd = app.add_subcommand(
      "learn", "self-improving learning: drive the targets, add what was commanded and measured, retrain");
  cmd->add_option("--model", a->model, "the model file to start from (bp, bp-hysteresis, ensemble, inversion)")
      ->required();
  cmd->add_option("--data", a->data, "the samples it was trained on (CSV, DATA.md)")->required();
  cmd->add_option("--targets", a->targets, "targets file (CSV, DATA.md)")->required();
  cmd->add_option("--rounds", a->options.rounds, "rounds of drive, add, retrain")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--out", a->out, "directory for model.json, learn.json, report.md and each round's files")
      ->required();
  cmd->add_option("--measurements", a->options.measurements_per_waypoint, "tip measurements averaged per waypoint")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  AddRigArgs(cmd, &a->rig, true);
  AddSeedOption(cmd, &a->seed);
  AddThreadsOption(cmd, &a->threads);
  AddJsonFlag(cmd, &a->json);
  cmd->callback([a] { RunLearn(*a); });
}

}  // namespace softik::app
