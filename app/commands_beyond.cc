// Beyond the paper (issue 8): `softik collect excitation` (a hysteresis
// excitation run), `softik beyond train` (`softik train` for the ensemble
// and bp-hysteresis kinds, app/commands_train_beyond.cc), `softik beyond drive` (closed-loop
// driving of any model file), `softik beyond compare-init` (global-search init against multi-start
// LM), and `softik beyond study` (every extension on a rig, measured against the plain BP network).
// Parse, call the libraries, print.
#include <array>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "app/cli_common.h"
#include "app/commands.h"
#include "app/train_command.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/metrics.h"
#include "core/progress.h"
#include "hw/collect.h"
#include "hw/rig_factory.h"
#include "models/model_file.h"
#include "solvers/global_init.h"
#include "solvers/recipe.h"
#include "solvers/train_beyond.h"
#include "solvers/train_bp.h"
#include "studies/beyond.h"
#include "studies/closed_loop.h"
#include "studies/drive.h"
#include "studies/figure8.h"
#include "studies/plot.h"
#include "studies/reach_oracle.h"
#include "studies/report.h"
#include "studies/sweep.h"

namespace softik::app {
namespace {

std::unique_ptr<Rig> Make(const RigArgs& a, std::uint64_t seed) {
  return MakeRig(MakeRigOptions(a, seed));
}

struct BeyondTrainArgs {
  std::string data, model, out, limits = "0:200", split = "paper", recipe = "softik";
  int hidden = 13, epochs = 500, members = 5, threads = 0;
  double goal = 0.01;
  std::uint64_t seed = 1;
  bool json = false, bootstrap = false;
  bool epochs_given = false, goal_given = false;
};

// `softik beyond train`: `softik train --model ensemble|bp-hysteresis`.
void RunTrain(const BeyondTrainArgs& a) {
  if (a.model != "ensemble" && a.model != "bp-hysteresis") {
    throw InputError("--model must be ensemble or bp-hysteresis (got '" + a.model + "')");
  }
  TrainArgs t;
  t.data_path = a.data;
  t.model = a.model;
  t.out_path = a.out;
  t.recipe = a.recipe;
  t.hidden = a.hidden;
  if (a.epochs_given) t.epochs = a.epochs;
  if (a.goal_given) t.goal = a.goal;
  t.members = a.members;
  t.bootstrap = a.bootstrap;
  t.split = a.split;
  t.seed = a.seed;
  t.limits = a.limits;
  t.threads = a.threads;
  const TrainOutcome outcome = Train(t);
  if (a.json) {
    PrintJson(outcome.json);
  } else {
    std::cout << outcome.text;
  }
}

struct DriveArgs {
  std::string model, targets, out;
  RigArgs rig;
  std::uint64_t seed = 1;
  ClosedLoopOptions closed_loop;
  bool json = false;
};

void RunDrive(const DriveArgs& a) {
  CheckOutputFile("--out", a.out, {{"--model", a.model}, {"--targets", a.targets}});
  const LoadedModel m = LoadModel(a.model);
  const std::vector<Vec3> targets = TargetTips(ReadTargets(a.targets));
  std::unique_ptr<Rig> rig = Make(a.rig, a.seed);
  ClosedLoopRun run;
  {
    Progress bar("drive", targets.size());
    run = DriveClosedLoop(*m.model, *rig, targets, a.closed_loop, nullptr, &bar);
  }
  std::vector<std::string> comments = DriveComments(*m.model, *rig);
  comments.push_back("closed loop: max_iterations=" + std::to_string(a.closed_loop.max_iterations) +
                     " tolerance_mm=" + FormatDouble(a.closed_loop.tolerance_mm));
  WriteFileAtomic(a.out, FormatClosedLoopRun(run, comments));
  std::vector<double> before;
  for (const auto& w : run.waypoints) before.push_back(w.error_before_mm);
  const PositionMetrics pb = ComputePositionMetrics(before, rig->length_at_rest_mm());
  const PositionMetrics pa = SummariseDrive(run.Rows(), rig->length_at_rest_mm()).measured;
  if (a.json) {
    PrintJson({{"model", a.model},
               {"n", pa.n},
               {"mean_mm", JsonDouble(pa.mean_mm)},
               {"max_mm", JsonDouble(pa.max_mm)},
               {"std_mm", JsonDouble(pa.std_mm)},
               {"mean_before_mm", JsonDouble(pb.mean_mm)},
               {"mean_iterations", JsonDouble(run.MeanIterations())},
               {"mean_commands", JsonDouble(run.MeanCommands())}});
  } else {
    std::cout << m.model->name() << " closed loop: mean error " << FormatDouble(pb.mean_mm)
              << " mm before correction, " << FormatDouble(pa.mean_mm) << " mm after; "
              << FormatDouble(run.MeanIterations()) << " corrections per waypoint -> " << a.out
              << "\n";
  }
}

void AddClosedLoopOptions(CLI::App* cmd, ClosedLoopOptions* o) {
  cmd->add_option("--max-iterations", o->max_iterations, "corrections per waypoint at most")
      ->capture_default_str();
  cmd->add_option("--tolerance-mm", o->tolerance_mm, "stop correcting below this error, mm")
      ->capture_default_str();
  cmd->add_option("--max-step-kpa", o->max_step_kpa,
                  "largest change of a chamber per correction (0: an eighth of the span)")
      ->capture_default_str();
  cmd->add_option("--damping", o->damping, "Levenberg damping of the correction")
      ->capture_default_str();
}

struct CompareArgs {
  std::string data, limits = "0:200", algorithm = "esch", budget = "time";
  int from = 3, to = 13, restarts = 4, epochs = 500, evaluations = 200000;
  double goal = 0.01, validation = 0.2;
  std::uint64_t seed = 1;
  bool json = false;
};

nlohmann::ordered_json EntriesJson(const std::vector<InitComparisonEntry>& entries) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const auto& e : entries) {
    a.push_back({{"hidden", e.hidden},
                 {"validation_r2", JsonDouble(e.validation_r2)},
                 {"train_mse", JsonDouble(e.train_mse)},
                 {"seconds", e.seconds},
                 {"cumulative_seconds", e.cumulative_seconds},
                 {"operations", e.operations},
                 {"lm_iterations", e.lm_iterations},
                 {"evaluations", e.evaluations}});
  }
  return a;
}

void RunCompare(const CompareArgs& a) {
  const PressureLimits limits = ParseLimits(a.limits, "--limits");
  const Pairs pairs = AverageRepetitions(ReadSamples(a.data));
  const SweepData data = MakeSweepData(pairs, SplitKind::kPaper, a.validation, a.seed, limits);
  InitComparisonOptions o;
  o.from = a.from;
  o.to = a.to;
  o.lm_restarts = a.restarts;
  if (a.budget == "time") {
    o.budget = InitBudget::kEqualTime;
  } else if (a.budget == "operations") {
    o.budget = InitBudget::kEqualOperations;
  } else {
    throw InputError("--budget must be time or operations (got '" + a.budget + "')");
  }
  o.global.algorithm = a.algorithm;
  o.global.max_evaluations = a.evaluations;
  o.lm.max_iterations = a.epochs;
  o.lm.goal_mse = a.goal;
  o.lm.seed = a.seed;
  const InitComparison c = CompareInitialisation(data.fit, data.validation, o, limits);
  if (a.json) {
    PrintJson({{"best_r2", JsonDouble(c.best_r2)},
               {"target_r2", JsonDouble(c.target_r2)},
               {"multistart_best_r2", JsonDouble(c.multistart_best_r2)},
               {"global_best_r2", JsonDouble(c.global_best_r2)},
               {"multistart_seconds_to_target", JsonDouble(c.multistart_seconds_to_target)},
               {"global_seconds_to_target", JsonDouble(c.global_seconds_to_target)},
               {"multistart_operations_to_target", JsonDouble(c.multistart_operations_to_target)},
               {"global_operations_to_target", JsonDouble(c.global_operations_to_target)},
               {"global_no_later", c.global_no_later},
               {"global_no_later_operations", c.global_no_later_operations},
               {"multistart", EntriesJson(c.multistart)},
               {"global", EntriesJson(c.global)}});
  } else {
    std::cout << "best validation R^2 " << FormatDouble(c.best_r2) << " (multi-start LM "
              << FormatDouble(c.multistart_best_r2) << ", global " << a.algorithm << " + LM "
              << FormatDouble(c.global_best_r2) << "); time to reach it: multi-start "
              << FormatDouble(c.multistart_seconds_to_target) << " s, global "
              << FormatDouble(c.global_seconds_to_target) << " s: global search "
              << (c.global_no_later ? "reaches it no later" : "does NOT reach it sooner") << "\n";
  }
}

struct StudyArgs {
  std::string out;
  RigArgs rig;
  std::uint64_t seed = 1;
  int threads = 0, hidden = 13, epochs = 500, waypoints = 41, from = 3, to = 13;
  double goal = 0.01;
  bool quick = false, json = false;
};

// Every extension on the rig against a plain BP network trained on the grid's
// fit rows (the study's data path, without its sweeps).
void RunStudy(const StudyArgs& a) {
  std::unique_ptr<Rig> rig = Make(a.rig, a.seed);
  const PressureLimits limits = rig->limits();
  GridProtocol gp;
  if (a.quick) gp.repeats = 1;
  const SampleFile samples = CollectGrid(*rig, gp);
  const Pairs pairs = AverageRepetitions(samples);
  const SweepData data =
      MakeSweepData(pairs, SplitKind::kPaper, 0.2, DeriveSeed(a.seed, 100), limits);
  TrainerOptions bo;
  bo.hidden = a.hidden;
  bo.max_iterations = a.epochs;
  bo.goal_mse = a.goal;
  bo.seed = DeriveSeed(a.seed, 1);
  const auto bp = TrainBpInverse(data.fit, bo, limits, nullptr);
  Figure8Options fo;
  fo.waypoints = a.waypoints;
  const ReachOracle oracle = MakeReachOracle(rig.get(), nullptr);
  if (!oracle) throw InputError("beyond study: needs the simulated rig (--rig sim) for the figure-8");
  const Figure8 f8 = MakeFigure8(fo, oracle.tip, limits);
  BeyondInputs in;
  in.models = {{"bp", bp.get()}};
  in.samples = &samples;
  in.data = &data;
  in.bp = bo;
  in.hidden_from = a.from;
  in.hidden_to = a.to;
  in.targets_mm = f8.targets_mm;
  in.rig = rig.get();
  in.bp_open_loop = Drive(*bp, *rig, f8.targets_mm, DriveOptions{});
  in.threads = a.threads;
  BeyondOptions o;
  if (a.quick) o.MakeQuick();
  const BeyondResult r = RunBeyond(in, o);
  MakeDirectories(a.out);
  for (const auto& [name, text] : r.files) {
    const std::string path = a.out + "/" + name;
    MakeDirectories(std::filesystem::path(path).parent_path().string());
    WriteFileAtomic(path, text);
  }
  MakeDirectories(a.out + "/figures");
  WriteFileAtomic(a.out + "/figures/" + r.figure.name + ".svg", Plotter().Render(r.figure));
  WriteFileAtomic(
      a.out + "/beyond.json",
      nlohmann::ordered_json({{"metrics", r.metrics}, {"timing", r.timing}}).dump(1) + "\n");
  WriteFileAtomic(a.out + "/beyond.md",
                  "## " + r.section.title + "\n\n" + r.section.blocks[0].text + "\n");
  if (a.json) {
    PrintJson({{"metrics", r.metrics}, {"timing", r.timing}});
  } else {
    std::cout << r.section.blocks[0].text << "\n";
  }
}

// `softik collect excitation`: under `collect` when it exists.
void RegisterCollectExcitation(CLI::App& app) {
  CLI::App* collect = nullptr;
  try {
    collect = app.get_subcommand("collect");
  } catch (const CLI::OptionNotFound&) {
    collect = app.add_subcommand("collect", "collect samples from a rig (CLI.md)");
  }
  struct Args {
    std::string out;
    RigArgs rig;
    std::uint64_t seed = 1;
    int steps = 400;
    double margin = 5.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = collect->add_subcommand(
      "excitation", "hysteresis excitation: a seeded random walk of commands in both directions");
  cmd->add_option("--out", a->out, "samples file to write (CSV, DATA.md)")->required();
  cmd->add_option("--steps", a->steps, "commands")->capture_default_str();
  cmd->add_option("--margin", a->margin, "keep this % of the span from either limit")
      ->capture_default_str();
  AddRigArgs(cmd, &a->rig, false);
  AddSeedOption(cmd, &a->seed);
  cmd->callback([a] {
    CheckOutputFile("--out", a->out, {{"--rig-config", a->rig.rig_config}});
    std::unique_ptr<Rig> rig = Make(a->rig, a->seed);
    const SampleFile f = CollectExcitation(*rig, a->steps, a->seed, a->margin);
    WriteSamples(a->out, f);
    std::cout << "wrote " << f.rows.size() << " samples to " << a->out << "\n";
  });
}

}  // namespace

void RegisterBeyondCommands(CLI::App& app) {
  RegisterCollectExcitation(app);
  CLI::App* beyond = app.add_subcommand(
      "beyond", "beyond the paper: closed loop, hysteresis, ensembles, global init");
  beyond->require_subcommand(1);
  {
    auto a = std::make_shared<BeyondTrainArgs>();
    CLI::App* cmd = beyond->add_subcommand("train", "train an ensemble or a bp-hysteresis model");
    cmd->add_option("--data", a->data, "samples file in collection order (CSV, DATA.md)")
        ->required();
    cmd->add_option("--model", a->model, "ensemble | bp-hysteresis")->required();
    cmd->add_option("--out", a->out, "model file to write")->required();
    cmd->add_option("--hidden", a->hidden, "hidden neurons")->capture_default_str();
    cmd->add_option("--recipe", a->recipe, "softik | paper (softik train's --recipe)")
        ->capture_default_str();
    cmd->add_option("--epochs", a->epochs, "LM iterations at most (paper 500; softik 1000)");
    cmd->add_option("--goal", a->goal, "goal training MSE, standardised (paper 0.01; softik none)");
    cmd->add_option("--members", a->members, "ensemble members")->capture_default_str();
    cmd->add_flag("--bootstrap", a->bootstrap, "ensemble: members on bootstrap samples of the pairs");
    cmd->add_option("--split", a->split, "paper | all")->capture_default_str();
    AddLimitsOption(cmd, &a->limits);
    AddSeedOption(cmd, &a->seed);
    AddThreadsOption(cmd, &a->threads);
    AddJsonFlag(cmd, &a->json);
    cmd->callback([a, cmd] {
      a->epochs_given = cmd->count("--epochs") > 0;
      a->goal_given = cmd->count("--goal") > 0;
      RunTrain(*a);
    });
  }
  {
    auto a = std::make_shared<DriveArgs>();
    CLI::App* cmd = beyond->add_subcommand("drive", "closed-loop drive of any model file");
    cmd->add_option("--model", a->model, "model file")->required();
    cmd->add_option("--targets", a->targets, "targets file (CSV, DATA.md)")->required();
    cmd->add_option("--out", a->out,
                    "run file to write (run.csv plus iterations, commands, error_before_mm)")
        ->required();
    AddClosedLoopOptions(cmd, &a->closed_loop);
    AddRigArgs(cmd, &a->rig, false);
    AddSeedOption(cmd, &a->seed);
    AddJsonFlag(cmd, &a->json);
    cmd->callback([a] {
      std::string why;
      if (!a->closed_loop.IsValid(&why)) throw InputError(why);
      RunDrive(*a);
    });
  }
  {
    auto a = std::make_shared<CompareArgs>();
    CLI::App* cmd =
        beyond->add_subcommand("compare-init", "global-search init + LM against multi-start LM");
    cmd->add_option("--data", a->data, "samples file (CSV, DATA.md)")->required();
    cmd->add_option("--from", a->from, "smallest hidden size")->capture_default_str();
    cmd->add_option("--to", a->to, "largest hidden size")->capture_default_str();
    cmd->add_option("--restarts", a->restarts, "multi-start LM's starts per size")
        ->capture_default_str();
    cmd->add_option("--algorithm", a->algorithm, "esch | crs2 | isres")->capture_default_str();
    cmd->add_option("--budget", a->budget, "equal compute as: time | operations")
        ->capture_default_str();
    cmd->add_option("--evaluations", a->evaluations, "cap on the search's loss evaluations")
        ->capture_default_str();
    cmd->add_option("--epochs", a->epochs, "LM iterations at most")->capture_default_str();
    cmd->add_option("--goal", a->goal, "goal training MSE (standardised)")->capture_default_str();
    AddLimitsOption(cmd, &a->limits);
    AddSeedOption(cmd, &a->seed);
    AddJsonFlag(cmd, &a->json);
    cmd->callback([a] { RunCompare(*a); });
  }
  {
    auto a = std::make_shared<StudyArgs>();
    CLI::App* cmd =
        beyond->add_subcommand("study", "every extension on the rig against the plain BP network");
    cmd->add_option("--out", a->out, "directory to write into")->required();
    cmd->add_option("--hidden", a->hidden, "hidden neurons of the plain BP network")
        ->capture_default_str();
    cmd->add_option("--epochs", a->epochs, "LM iterations at most")->capture_default_str();
    cmd->add_option("--goal", a->goal, "goal training MSE (standardised)")->capture_default_str();
    cmd->add_option("--waypoints", a->waypoints, "figure-8 waypoints")->capture_default_str();
    cmd->add_option("--from", a->from, "init comparison: smallest hidden size")
        ->capture_default_str();
    cmd->add_option("--to", a->to, "init comparison: largest hidden size")->capture_default_str();
    cmd->add_flag("--quick", a->quick, "one grid pass, fewer corrections, members and starts");
    AddRigArgs(cmd, &a->rig, false);
    AddSeedOption(cmd, &a->seed);
    AddThreadsOption(cmd, &a->threads);
    AddJsonFlag(cmd, &a->json);
    cmd->callback([a] { RunStudy(*a); });
  }
}

}  // namespace softik::app
