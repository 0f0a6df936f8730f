// softik trajectory figure8, drive, sweep hidden|lr, study paper (CLI.md):
// parse the options, call studies/, print a summary. The study's output
// layout and the `--model best` pointer are documented in studies/study_paper.h.
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "app/cli_common.h"
#include "app/commands.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "hw/collect.h"
#include "hw/rig_factory.h"
#include "models/analytical_model.h"
#include "models/model_file.h"
#include "studies/bp_training.h"
#include "studies/closed_loop.h"
#include "studies/drive.h"
#include "studies/figure8.h"
#include "studies/figures.h"
#include "studies/plot.h"
#include "studies/reach_oracle.h"
#include "studies/report.h"
#include "studies/study_paper.h"
#include "studies/sweep.h"

namespace softik::app {
namespace {

// ---- trajectory figure8 ----------------------------------------------------

struct TrajectoryArgs {
  std::string out;
  Figure8Options figure8;
  RigArgs rig;
  std::string calibration;
  std::uint64_t seed = 1;
};

void RegisterTrajectory(CLI::App& app) {
  CLI::App* traj = app.add_subcommand("trajectory", "target paths for `softik drive`");
  traj->require_subcommand(1);
  auto a = std::make_shared<TrajectoryArgs>();
  CLI::App* f8 = traj->add_subcommand(
      "figure8", "the paper's figure-8: a lemniscate in xy, z on the workspace, checked reachable");
  f8->add_option("--out", a->out, "targets file to write (CSV, DATA.md)")->required();
  f8->add_option("--waypoints", a->figure8.waypoints, "waypoints, the first and last coincide")
      ->capture_default_str();
  f8->add_option("--half-width-x", a->figure8.half_width_x_mm,
                 "x half width, mm (default: --fill of the largest 2:1 figure-8 inside the workspace)");
  f8->add_option("--half-width-y", a->figure8.half_width_y_mm, "y half width, mm (default: half the x half width)");
  f8->add_option("--centre-x", a->figure8.centre_x_mm, "centre x, mm (default: the tip at equal pressures)");
  f8->add_option("--centre-y", a->figure8.centre_y_mm, "centre y, mm (default: the tip at equal pressures)");
  f8->add_option("--fill", a->figure8.workspace_fill,
                 "share of the largest figure-8 that fits, for a size from the workspace, (0, 1]")
      ->capture_default_str();
  f8->add_option("--mean-pressure", a->figure8.mean_pressure_kpa,
                 "z follows the tips of pressures with this mean, kPa (default: the limits' middle)");
  f8->add_option("--margin", a->figure8.margin_pct, "keep pressures this % of the span inside the limits")
      ->capture_default_str();
  f8->add_option("--calibration", a->calibration,
                 "check reachability on this analytical model file instead of the simulated rig");
  AddRigArgs(f8, &a->rig, false);
  f8->callback([a] {
    std::string why;
    if (!a->figure8.IsValid(&why)) throw InputError(why);
    const RigOptions ro = MakeRigOptions(a->rig, a->seed);
    Figure8 f;
    std::string checked_on;
    if (!a->calibration.empty()) {
      const LoadedModel m = LoadModel(a->calibration);
      const auto* an = dynamic_cast<const AnalyticalInverseModel*>(m.model.get());
      if (an == nullptr) throw InputError(a->calibration + ": --calibration needs an analytical model file");
      const AnalyticalParameters params = an->parameters();
      f = MakeFigure8(a->figure8, MakeReachOracle(nullptr, &params).tip, ro.limits);
      checked_on = "analytical model " + a->calibration;
    } else {
      std::unique_ptr<Rig> rig = MakeRig(ro);
      const ReachOracle oracle = MakeReachOracle(rig.get(), nullptr);
      if (!oracle) {
        throw InputError("trajectory figure8: the reachability check needs the rig's model; for rig '" +
                         a->rig.rig + "' pass --calibration analytical.json");
      }
      f = MakeFigure8(a->figure8, oracle.tip, ro.limits);
      checked_on = "simulated rig " + rig->Describe();
    }
    std::vector<std::string> comments = f.comments;
    comments.push_back("checked on " + checked_on);
    WriteTargets(a->out, ToTargets(f), comments);
    std::cout << "figure-8: " << f.targets_mm.size() << " waypoints, all reachable within "
              << ro.limits.ToString() << " kPa (worst residual " << Fixed(f.max_residual_mm, 4)
              << " mm; pressures " << Fixed(f.min_pressure_kpa.minCoeff(), 1) << " to "
              << Fixed(f.max_pressure_kpa.maxCoeff(), 1) << " kPa) -> " << a->out << "\n";
  });
}

// ---- drive -----------------------------------------------------------------

// Tip measurements averaged per waypoint when --measurements is not given.
// Open loop, averaging only lowers the measured error's noise. Closed loop,
// each correction follows the measured tip, so its noise is the error left:
// bench/closed-loop measures the true error by measurements per correction
// on the simulated rig's noise (bench/README.md, "Closed loop"); it falls
// steeply up to 4 and little beyond.
constexpr int kOpenLoopMeasurements = 1;
constexpr int kClosedLoopMeasurements = 4;

struct DriveArgs {
  std::string model;
  std::string targets;
  std::string out;
  RigArgs rig;
  std::uint64_t seed = 1;
  int measurements = 0;             // --measurements; 0: kOpenLoopMeasurements or kClosedLoopMeasurements
  bool json = false;
  bool closed_loop = false;        // --closed-loop (studies/closed_loop.h)
  ClosedLoopOptions closed_loop_options;
};

void RegisterDrive(CLI::App& app) {
  auto a = std::make_shared<DriveArgs>();
  CLI::App* cmd = app.add_subcommand("drive", "command the rig waypoint by waypoint and measure the tip");
  cmd->add_option("--model", a->model,
                  "model file, a study directory (its best.json), or 'best': the last study's choice")
      ->required();
  cmd->add_option("--targets", a->targets, "targets file (CSV, DATA.md)")->required();
  cmd->add_option("--out", a->out, "run file to write (CSV, DATA.md)")->required();
  cmd->add_option("--measurements", a->measurements,
                  "tip measurements averaged per waypoint (default 1; with --closed-loop 4, per correction)")
      ->check(CLI::Range(1, 1000));
  AddRigArgs(cmd, &a->rig, true);
  AddSeedOption(cmd, &a->seed);
  AddJsonFlag(cmd, &a->json);
  cmd->add_flag("--closed-loop", a->closed_loop,
                "correct each waypoint from the measured tip (run file gains iterations, commands, "
                "error_before_mm)");
  cmd->add_option("--max-iterations", a->closed_loop_options.max_iterations,
                  "with --closed-loop: corrections per waypoint at most")
      ->capture_default_str();
  cmd->add_option("--tolerance-mm", a->closed_loop_options.tolerance_mm,
                  "with --closed-loop: stop correcting below this error, mm")
      ->capture_default_str();
  cmd->callback([a] {
    std::string why;
    if (a->closed_loop && !a->closed_loop_options.IsValid(&why)) throw InputError(why);
    const std::string path = ResolveModelPath(a->model, DefaultPointerPath());
    CheckOutputFile("--out", a->out, {{"--model", path}, {"--targets", a->targets}});
    const LoadedModel m = LoadModel(path);
    const std::vector<Vec3> targets = TargetTips(ReadTargets(a->targets));
    std::unique_ptr<Rig> rig = MakeRig(MakeRigOptions(a->rig, a->seed));
    DriveOptions o;
    const int measurements =
        a->measurements > 0 ? a->measurements : a->closed_loop ? kClosedLoopMeasurements : kOpenLoopMeasurements;
    o.measurements_per_waypoint = measurements;
    std::vector<RunRow> run;
    ClosedLoopRun closed;
    {
      Progress bar("drive", targets.size());
      if (a->closed_loop) {
        ClosedLoopOptions co = a->closed_loop_options;
        co.measurements_per_iteration = measurements;
        closed = DriveClosedLoop(*m.model, *rig, targets, co, nullptr, &bar);
        run = closed.Rows();
      } else {
        run = Drive(*m.model, *rig, targets, o, &bar);
      }
    }
    std::vector<std::string> comments = DriveComments(*m.model, *rig);
    comments.push_back("model file " + path + " sha256=" + Sha256OfFile(path));
    comments.push_back("targets " + a->targets + " sha256=" + Sha256OfFile(a->targets));
    if (a->closed_loop) {
      comments.push_back("closed loop: max_iterations=" + std::to_string(a->closed_loop_options.max_iterations) +
                         " tolerance_mm=" + FormatDouble(a->closed_loop_options.tolerance_mm) +
                         " measurements=" + std::to_string(measurements) + " mean corrections per waypoint=" + FormatDouble(closed.MeanIterations()));
      WriteFileAtomic(a->out, FormatClosedLoopRun(closed, comments));
    } else {
      WriteRun(a->out, run, comments);
    }
    // The simulated rig also knows the noise-free tip: its error is the model's own.
    const DriveSummary summary = SummariseDrive(run, rig->length_at_rest_mm());
    const PositionMetrics& pm = summary.measured;
    const std::optional<PositionMetrics>& truth = summary.truth;
    const int not_ok = summary.not_ok;
    if (a->json) {
      nlohmann::ordered_json j = {{"model", path}, {"kind", std::string(m.model->kind())}, {"n", pm.n},
                 {"mean_mm", JsonDouble(pm.mean_mm)}, {"max_mm", JsonDouble(pm.max_mm)},
                 {"std_mm", JsonDouble(pm.std_mm)}, {"mean_pct_length", JsonDouble(pm.mean_pct_length)},
                 {"not_ok", not_ok}};
      if (truth) {
        j["true_mean_mm"] = JsonDouble(truth->mean_mm);
        j["true_max_mm"] = JsonDouble(truth->max_mm);
        j["true_std_mm"] = JsonDouble(truth->std_mm);
      }
      PrintJson(j);
    } else {
      std::cout << m.model->name() << " (" << path << "): " << pm.n << " waypoints, position error mean "
                << Fixed(pm.mean_mm, 2) << " mm, max " << Fixed(pm.max_mm, 2) << " mm, std "
                << Fixed(pm.std_mm, 2) << " mm (" << Fixed(pm.mean_pct_length, 2) << " % of the length at rest)";
      if (truth) {
        std::cout << "; noise-free tip: mean " << Fixed(truth->mean_mm, 2) << " mm, max "
                  << Fixed(truth->max_mm, 2) << " mm";
      }
      std::cout << "; " << not_ok << " clamped or unreachable -> " << a->out << "\n";
    }
  });
}

// ---- sweep hidden | lr -----------------------------------------------------

struct SweepArgs {
  std::string data;
  std::string out;
  std::uint64_t seed = 1;
  int threads = 0;
  bool json = false;
  std::string limits = "0:200";
  std::string split = "paper";
  double validation = 0.2;
  BpTrainSettings training;
  HiddenSweepOptions hidden;
  LrSweepOptions lr;
};

void AddSweepArgs(CLI::App* cmd, SweepArgs* a) {
  cmd->add_option("--data", a->data, "samples file (CSV, DATA.md)")->required();
  cmd->add_option("--out", a->out, "directory to write sweep.json, runs.csv and the figures into")->required();
  cmd->add_option("--epochs", a->training.max_iterations, "N_T: iterations at most")->capture_default_str();
  cmd->add_option("--goal", a->training.goal_mse, "N_P: goal training MSE (standardised)")->capture_default_str();
  cmd->add_option("--gd-mode", a->training.gd_mode, "gradient descent: batch | online")->capture_default_str();
  cmd->add_option("--input-decay", a->training.input_decay,
                  "L2 penalty on the input->hidden weights (0: none, the paper's training)")
      ->capture_default_str();
  cmd->add_option("--validation", a->validation, "share of training rows held out to choose")
      ->capture_default_str();
  cmd->add_option("--split", a->split, "paper | all")->capture_default_str();
  AddSeedOption(cmd, &a->seed);
  AddThreadsOption(cmd, &a->threads);
  AddJsonFlag(cmd, &a->json);
  AddLimitsOption(cmd, &a->limits);
}

struct SweepSetup {
  SweepData data;
  TrainCallback train;
  std::string data_sha;
};

SweepSetup PrepareSweep(const SweepArgs& a) {
  const PressureLimits limits = ParseLimits(a.limits, "--limits");
  SweepSetup s;
  const Pairs pairs = AverageRepetitions(ReadSamples(a.data));
  s.data = MakeSweepData(pairs, ParseSplit(a.split), a.validation, DeriveSeed(a.seed, 100), limits);
  s.train = MakeBpTrainCallback(a.training, limits);
  s.data_sha = Sha256OfFile(a.data);
  MakeDirectories(a.out);
  return s;
}

void WriteSweepFiles(const SweepArgs& a, const std::string& kind, const std::vector<SweepRunResult>& runs,
                     const nlohmann::ordered_json& best) {
  nlohmann::ordered_json j = SweepJson(kind, runs, best, false);
  j["data"] = {{"path", a.data}, {"sha256", Sha256OfFile(a.data)}};
  j["seed"] = a.seed;
  j["training"] = nlohmann::ordered_json::parse(a.training.ToJsonString());
  j["split"] = a.split;
  j["validation"] = a.validation;
  j["limits"] = a.limits;
  WriteFileAtomic(a.out + "/sweep.json", j.dump(1) + "\n");
  WriteFileAtomic(a.out + "/runs.csv", SweepRunsCsv(runs));
}

void PrintSweep(const SweepArgs& a, const std::string& kind, const std::vector<SweepRunResult>& runs,
                const nlohmann::ordered_json& best, const std::string& text) {
  if (a.json) {
    PrintJson(SweepJson(kind, runs, best, true));
  } else {
    std::cout << text;
  }
}

void RegisterSweeps(CLI::App& app) {
  CLI::App* sweep = app.add_subcommand("sweep", "the paper's model-selection studies (Figs. 5, 6)");
  sweep->require_subcommand(1);

  auto h = std::make_shared<SweepArgs>();
  CLI::App* hidden = sweep->add_subcommand("hidden", "Fig. 5: test R^2 per hidden size over repeated trainings");
  AddSweepArgs(hidden, h.get());
  hidden->add_option("--from", h->hidden.from, "smallest hidden size")->capture_default_str();
  hidden->add_option("--to", h->hidden.to, "largest hidden size")->capture_default_str();
  hidden->add_option("--repeats", h->hidden.repeats, "trainings per size and trainer")->capture_default_str();
  hidden->add_option("--trainers", h->hidden.trainers, "lm,gd")->delimiter(',')->capture_default_str();
  hidden->add_option("--lr", h->hidden.lr, "gradient descent's learning rate")->capture_default_str();
  hidden->callback([h] {
    const auto specs = HiddenSweepSpecs(h->hidden, DeriveSeed(h->seed, 101));
    const SweepSetup s = PrepareSweep(*h);
    const auto runs = RunSweep(specs, s.data, s.train, h->threads, "sweep hidden");
    const HiddenChoice c = ChooseHidden(runs);
    const nlohmann::ordered_json best = {
        {"trainer", c.trainer}, {"hidden", c.hidden}, {"run", c.run},
        {"median_validation_r2", JsonDouble(c.median_validation_r2)},
        {"test_r2", JsonDouble(runs[c.run].test.r2)}, {"rule", "highest median validation R^2"}};
    WriteSweepFiles(*h, "hidden", runs, best);
    WriteFileAtomic(h->out + "/fig5.svg", Plotter().Render(MakeFig5(runs)));
    PrintSweep(*h, "hidden", runs, best,
               "sweep hidden: " + std::to_string(runs.size()) + " trainings; chosen on validation rows: " +
                   c.trainer + " 3-" + std::to_string(c.hidden) + "-3 (median validation R^2 " +
                   Fixed(c.median_validation_r2, 4) + "; its best run's test R^2 " +
                   Fixed(runs[c.run].test.r2, 4) + ") -> " + h->out + "/{sweep.json,runs.csv,fig5.svg}\n");
  });

  auto l = std::make_shared<SweepArgs>();
  CLI::App* lr = sweep->add_subcommand("lr", "Fig. 6: loss curves per learning rate, and the chosen one's");
  AddSweepArgs(lr, l.get());
  lr->add_option("--lrs", l->lr.lrs, "learning rates of gradient descent")->delimiter(',')->capture_default_str();
  lr->add_option("--hidden", l->lr.hidden, "hidden size")->capture_default_str();
  lr->add_option("--repeats", l->lr.repeats, "trainings per learning rate")->capture_default_str();
  lr->add_option("--trainers", l->lr.trainers, "gd,lm (lm: the reference, no learning rate)")
      ->delimiter(',')
      ->capture_default_str();
  lr->callback([l] {
    if (std::find(l->lr.trainers.begin(), l->lr.trainers.end(), "gd") == l->lr.trainers.end()) {
      throw InputError("--trainers: the learning-rate sweep needs gd");
    }
    const auto specs = LrSweepSpecs(l->lr, DeriveSeed(l->seed, 102));
    const SweepSetup s = PrepareSweep(*l);
    const auto runs = RunSweep(specs, s.data, s.train, l->threads, "sweep lr");
    const LrChoice c = ChooseLr(runs, "gd");
    const nlohmann::ordered_json best = {
        {"trainer", c.trainer}, {"lr", c.lr}, {"run", c.run},
        {"mean_validation_loss", JsonDouble(c.mean_validation_loss)},
        {"test_r2", JsonDouble(runs[c.run].test.r2)}, {"rule", "lowest mean final validation loss"}};
    WriteSweepFiles(*l, "lr", runs, best);
    WriteFileAtomic(l->out + "/losses.csv", SweepLossesCsv(runs));
    const Plotter plotter;
    WriteFileAtomic(l->out + "/fig6a.svg", plotter.Render(MakeFig6a(runs)));
    WriteFileAtomic(l->out + "/fig6b.svg", plotter.Render(MakeFig6b(runs[c.run], l->training.goal_mse)));
    PrintSweep(*l, "lr", runs, best,
               "sweep lr: " + std::to_string(runs.size()) + " trainings; chosen on validation rows: lr = " +
                   FormatDouble(c.lr) + " (mean validation MSE " + Fixed(c.mean_validation_loss, 4) +
                   "; test R^2 " + Fixed(runs[c.run].test.r2, 4) + ") -> " + l->out +
                   "/{sweep.json,runs.csv,losses.csv,fig6a.svg,fig6b.svg}\n");
  });
}

// ---- study paper -----------------------------------------------------------

struct StudyArgs {
  PaperStudyOptions options;
  RigArgs rig;
  bool quick = false;
  bool no_pointer = false;
  std::string levels;
  // Overrides of the defaults (or of --quick's), applied when given.
  int repeats = -1, from = -1, to = -1, epochs = -1, waypoints = -1, grid_repeats = -1;
  std::vector<double> lrs;
  std::vector<std::string> trainers;
};

void RegisterStudy(CLI::App& app) {
  CLI::App* study = app.add_subcommand("study", "whole studies, from rig data to a report");
  study->require_subcommand(1);
  auto a = std::make_shared<StudyArgs>();
  CLI::App* paper = study->add_subcommand(
      "paper", "the paper's whole study: collect, calibrate, sweep, choose, drive, report");
  PaperStudyOptions& o = a->options;
  paper->add_option("--out", o.out_dir, "directory for the report and every file of the study")->required();
  paper->add_option("--data", o.samples_path, "real grid samples (CSV): no collection; needs --elongation");
  paper->add_option("--elongation", o.elongation_path, "real elongation run (CSV), with --data");
  AddRigArgs(paper, &a->rig, false);
  AddSeedOption(paper, &o.seed);
  AddThreadsOption(paper, &o.threads);
  paper->add_flag("--quick", a->quick, "small sweeps, short path: a first look in seconds (and the tests)");
  paper->add_option("--repeats", a->repeats, "trainings per hidden size and trainer (Fig. 5; default 20)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--from", a->from, "smallest hidden size (default 3)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--to", a->to, "largest hidden size (default 13)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--trainers", a->trainers, "trainers of Fig. 5: lm,gd")->delimiter(',');
  paper->add_option("--lrs", a->lrs, "learning rates of Fig. 6 (default 0.0001,0.001,0.01,0.1,1)")->delimiter(',');
  paper->add_option("--epochs", a->epochs, "N_T: iterations at most per training (default 500)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--goal", o.training.goal_mse, "N_P: goal training MSE, standardised")->capture_default_str();
  paper->add_option("--waypoints", a->waypoints, "figure-8 waypoints (default 41)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--levels", a->levels, "grid levels MIN:MAX:STEP or a,b,c kPa (default: six evenly spaced across the "
                    "limits, 0:200:40 on 0:200)");
  paper->add_option("--grid-repeats", a->grid_repeats, "passes over the grid (default 5)")
      ->check(CLI::NonNegativeNumber);
  paper->add_option("--validation", o.validation_fraction, "share of training rows held out to choose")
      ->capture_default_str();
  paper->add_option("--cap-mm", o.cap_mm, "analytical model's rigid tip cap, mm (0: the paper's model)")
      ->capture_default_str();
  paper->add_flag("--fit-d", o.fit_chamber_offset,
                  "fit the analytical model's chamber offset d to the grid data even on --rig sim (other "
                  "rigs always do: their geometry is not known)");
  paper->add_option("--gd-mode", o.training.gd_mode, "gradient descent: online | batch")->capture_default_str();
  paper->add_option("--input-decay", o.training.input_decay,
                    "L2 penalty on the networks' input->hidden weights (0: none, the paper's training)")
      ->capture_default_str();
  paper->add_option("--gnuplot", o.gnuplot, "gnuplot executable")->capture_default_str();
  paper->add_flag("--no-pointer", a->no_pointer,
                  "do not record this study as the one `softik drive --model best` uses");
  paper->callback([a, paper] {
    PaperStudyOptions& o = a->options;
    // Recorded data and no rig named: nothing is driven (offline estimates).
    o.offline = !o.samples_path.empty() && paper->count("--rig") == 0 && paper->count("--rig-config") == 0 &&
                paper->count("--cameras") == 0;
    if (a->quick) o.MakeQuick();
    if (a->repeats >= 0) o.hidden.repeats = a->repeats;
    if (a->from >= 0) o.hidden.from = a->from;
    if (a->to >= 0) o.hidden.to = a->to;
    if (!a->trainers.empty()) o.hidden.trainers = a->trainers;
    if (!a->lrs.empty()) o.lr.lrs = a->lrs;
    if (a->epochs >= 0) o.training.max_iterations = a->epochs;
    if (a->waypoints >= 0) o.figure8.waypoints = a->waypoints;
    if (a->grid_repeats >= 0) o.grid_repeats = o.elongation_repeats = a->grid_repeats;
    if (!a->levels.empty()) o.grid_levels_kpa = ParseLevels(a->levels, "--levels");
    o.rig = MakeRigOptions(a->rig, o.seed);
    o.pointer_path = a->no_pointer ? "" : DefaultPointerPath();
    const PaperStudyResult r = RunPaperStudy(o);
    for (const std::string& w : r.warnings) std::cerr << "softik: warning: " << w << "\n";
    std::cout << (r.offline ? "Table 1, offline estimates through a surrogate fitted to --data (no rig was driven):\n"
                            : "Table 1 (position error along the figure-8; test-row pressure accuracy):\n");
    std::cout << "  model                  mean_mm  max_mm  std_mm  %length  MAPE%  maxAPE%  R^2\n";
    for (const auto& row : r.table1) {
      char line[256];
      std::snprintf(line, sizeof(line), "  %-22s %7s %7s %7s %8s %6s %8s %7s\n", row.model.c_str(),
                    Fixed(row.position.mean_mm, 2).c_str(), Fixed(row.position.max_mm, 2).c_str(),
                    Fixed(row.position.std_mm, 2).c_str(), Fixed(row.position.mean_pct_length, 2).c_str(),
                    Fixed(row.pressure.mape_pct, 2).c_str(), Fixed(row.pressure.max_ape_pct, 2).c_str(),
                    Fixed(row.pressure.r2, 4).c_str());
      std::cout << line;
    }
    std::cout << "  (the paper: bp 5.17 / 9.35 mm, 2.46 %; analytical 6.34 / 12.96 mm, 3.09 %; R^2 0.9767)\n";
    std::cout << "study finished in " << Fixed(r.seconds, 1) << " s\n";
    std::cout << "report: " << r.out_dir << "/report.html (and report.md, table1.csv, metrics.json)\n";
    std::cout << "best model: " << r.best_model << ", " << r.best_path << " (softik drive --model best)\n";
    if (!r.pointer_error.empty()) {
      std::cerr << "softik: warning: could not record the study for --model best: " << r.pointer_error << "\n";
    }
  });
}

}  // namespace

void RegisterStudyCommands(CLI::App& app) {
  RegisterTrajectory(app);
  RegisterDrive(app);
  RegisterSweeps(app);
  RegisterStudy(app);
}

}  // namespace softik::app
