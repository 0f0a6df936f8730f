// RunPaperStudy: the paper study as named stages over one PaperStudy
// (studies/internal/paper_study.h), each filling in its part for the ones
// after it. The report is written by paper_report.cc and paper_metrics.cc;
// the options' checks and the "best" pointer are study_paper_options.cc's.
#include "studies/study_paper.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration/elongation_fit.h"
#include "calibration/offset_fit.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "hw/collect.h"
#include "models/analytical_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "solvers/train_bp.h"
#include "studies/analytical_geometry.h"
#include "studies/figures.h"
#include "studies/internal/paper_study.h"
#include "studies/internal/staging.h"
#include "studies/reach_oracle.h"
#include "studies/study_data_check.h"

namespace softik {
namespace paper_study {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ojson = nlohmann::ordered_json;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// 1. Data: the user's files (copied to data/), or collected on a rig of its
// own, closed before the drive rig is made.
void ReadOrCollect(PaperStudy& s) {
  const PaperStudyOptions& options = s.options;
  if (!options.samples_path.empty()) {
    s.samples = ReadSamples(options.samples_path);
    s.elongation = ReadElongation(options.elongation_path);
    WriteFileAtomic(s.Work(s.samples_name), ReadFileOrThrow(options.samples_path));
    WriteFileAtomic(s.Work(s.elongation_name), ReadFileOrThrow(options.elongation_path));
    s.inputs.push_back(
        {"samples (--data)", options.samples_path, Sha256OfFile(options.samples_path)});
    s.inputs.push_back({"elongation run (--elongation)", options.elongation_path,
                        Sha256OfFile(options.elongation_path)});
    s.data_source = "files given with --data and --elongation (copied to data/)";
    return;
  }
  RigOptions rig_options = options.rig;
  rig_options.seed = options.seed;
  std::unique_ptr<Rig> rig = MakeRig(rig_options);
  s.limits = rig->limits();
  s.grid_levels = options.grid_levels_kpa.empty() ? GridLevels(s.limits) : options.grid_levels_kpa;
  ElongationProtocol eo;
  eo.repeats = options.elongation_repeats;
  // Eleven levels across the limits, as the paper's 0..200 kPa step 20.
  eo.step_kpa = s.limits.span_kpa() / 10.0;
  s.elongation = CollectElongation(*rig, eo);
  GridProtocol go;
  go.levels_kpa = s.grid_levels;
  go.repeats = options.grid_repeats;
  s.samples = CollectGrid(*rig, go);
  WriteSamples(s.Work(s.elongation_name), s.elongation);
  WriteSamples(s.Work(s.samples_name), s.samples);
  s.inputs.push_back({"samples (collected)", s.samples_name, Sha256OfFile(s.Work(s.samples_name))});
  s.inputs.push_back(
      {"elongation run (collected)", s.elongation_name, Sha256OfFile(s.Work(s.elongation_name))});
  s.data_source = "collected by this study on the rig `" + rig->Describe() + "`";
}

void MakeDriveRig(PaperStudy& s) {
  const PaperStudyOptions& options = s.options;
  // The drives get a rig of their own (the same build, a noise stream
  // seeded apart), so they do not depend on what collection did before:
  // the study on given files drives exactly as the one that collected them.
  RigOptions drive_rig_options = options.rig;
  drive_rig_options.seed = DeriveSeed(options.seed, 200);
  s.rig = MakeRig(drive_rig_options);
  const PressureLimits& rig_limits = s.rig->limits();
  if (rig_limits.min_kpa > s.limits.min_kpa || rig_limits.max_kpa < s.limits.max_kpa) {
    // Given data, or a rig whose limits changed between the two connections:
    // the models keep to what the drive rig allows.
    s.limits = PressureLimits{std::max(s.limits.min_kpa, rig_limits.min_kpa),
                              std::min(s.limits.max_kpa, rig_limits.max_kpa)};
    std::string why;
    if (!s.limits.IsValid(&why)) {
      throw InputError("the drive rig's limits " + rig_limits.ToString() + " leave nothing of " +
                       options.rig.limits.ToString());
    }
  }
}

void Collect(PaperStudy& s) {
  const PaperStudyOptions& options = s.options;
  s.limits = options.rig.limits;
  ReadOrCollect(s);
  if (!options.rig.config_path.empty()) {
    s.inputs.push_back({"rig config (--rig-config)", options.rig.config_path,
                        Sha256OfFile(options.rig.config_path)});
  }
  if (!options.rig.cameras_path.empty()) {
    s.inputs.push_back(
        {"cameras (--cameras)", options.rig.cameras_path, Sha256OfFile(options.rig.cameras_path)});
  }
  if (options.offline) {
    MakeOfflineRig(s);
  } else {
    MakeDriveRig(s);
    if (!options.samples_path.empty()) NoteDataRig(s);
  }
  if (s.grid_levels.empty()) {
    s.grid_levels =
        options.grid_levels_kpa.empty() ? GridLevels(s.limits) : options.grid_levels_kpa;
  }
  const StudyDataCheck check = CheckStudyData(s.samples, s.elongation, s.limits, options.validation_fraction);
  if (!options.samples_path.empty() && check.grid.is_grid()) s.grid_levels = check.grid.levels;
  s.data_notes = check.notes;
}

// The paper's split, validation rows drawn from the training rows.
void SplitRows(PaperStudy& s) {
  s.pairs = AverageRepetitions(s.samples);
  s.data = MakeSweepData(s.pairs, SplitKind::kPaper, s.options.validation_fraction,
                         DeriveSeed(s.options.seed, 100), s.limits);
}

// 2. Calibration of the analytical model (Fig. 9): k and l0 from the
// elongation run; d and eq. (22)'s areas from where `softik calibrate`
// takes them (studies/analytical_geometry.h): the simulated rig's
// configuration, or for any other rig d fitted to the fit rows.
void Calibrate(PaperStudy& s) {
  const PaperStudyOptions& options = s.options;
  s.geometry = ResolveAnalyticalGeometry(options.offline ? "offline" : options.rig.spec,
                                         options.rig.config_path, options.cap_mm, options.fit_chamber_offset);
  if (options.offline) {
    s.geometry.source = "the grid data (d fitted: no rig is connected, so nothing states the actuator's "
                        "geometry or chamber areas, and mu0 is not derived)";
  }
  s.calibration_options.geometry = s.geometry.parameters;
  std::string why;
  if (!s.calibration_options.IsValid(&why)) throw InputError(why);
  s.cal = CalibrateElongation(s.elongation, s.calibration_options);
  if (s.geometry.fit_d) {
    s.offset_fit = FitChamberOffset(s.data.fit.pressures_kpa, s.data.fit.tips_mm, s.cal.parameters);
    s.cal.parameters.d_mm = s.offset_fit->d_mm;
    s.cal.parameters.rotation_deg = s.offset_fit->rotation_deg;
  }
  s.analytical = std::make_unique<AnalyticalInverseModel>(s.cal.parameters, s.limits);
}

// 3. Sweeps and the choice, on validation rows (Figs. 5, 6).
void SweepHidden(PaperStudy& s) {
  s.train = MakeBpTrainCallback(s.options.training, s.limits);
  const auto specs = HiddenSweepSpecs(s.options.hidden, DeriveSeed(s.options.seed, 101));
  s.hidden_runs = RunSweep(specs, s.data, s.train, s.options.threads, "sweep hidden");
  s.hidden_choice = ChooseHidden(s.hidden_runs);
}

void SweepLr(PaperStudy& s) {
  LrSweepOptions lr_options = s.options.lr;
  lr_options.hidden = s.hidden_choice.hidden;
  const auto specs = LrSweepSpecs(lr_options, DeriveSeed(s.options.seed, 102));
  s.lr_runs = RunSweep(specs, s.data, s.train, s.options.threads, "sweep lr");
  s.lr_choice = ChooseLr(s.lr_runs, "gd");
}

// 4. The inversion baselines: a BP forward network (same rows, same
// trainer settings as the chosen inverse network) and the calibrated
// analytical forward model, each inverted with NLopt.
void FitInversionBaselines(PaperStudy& s) {
  TrainerOptions& fo = s.forward_options;
  fo.hidden = s.hidden_choice.hidden;
  fo.solver = TrainerKind::kLevenbergMarquardt;
  fo.max_iterations = s.options.training.max_iterations;
  fo.goal_mse = 0.0;  // a strong baseline: no early stop at the inverse's goal
  fo.seed = DeriveSeed(s.options.seed, 103);
  fo.restarts = s.options.training.restarts;
  fo.input_decay = s.options.training.input_decay;
  TrainingSummary forward_summary;
  std::unique_ptr<ForwardModel> forward_bp = TrainBpForward(s.data.fit, fo, &forward_summary);
  s.inversion_bp =
      std::make_unique<InversionModel>(std::move(forward_bp), InversionOptions{}, s.limits);
  s.inversion_analytical = std::make_unique<InversionModel>(
      std::make_unique<AnalyticalForwardModel>(s.cal.parameters), InversionOptions{}, s.limits);
  s.models = {
      {"bp", s.chosen().trained.model.get(), "models/bp.json"},
      {"analytical", s.analytical.get(), "models/analytical.json"},
      {"inversion-bp", s.inversion_bp.get(), "models/inversion-bp.json"},
      {"inversion-analytical", s.inversion_analytical.get(), "models/inversion-analytical.json"},
  };
}

// 5. The figure-8, checked reachable on the rig's model: the simulated
// rig's noise-free equilibrium, or the calibrated analytical forward model
// for any other rig.
void PlanFigure8(PaperStudy& s) {
  const ReachOracle oracle = MakeReachOracle(s.rig.get(), &s.cal.parameters);
  s.oracle_name = oracle.name;
  s.figure8 = MakeFigure8(s.options.figure8, oracle.tip, s.limits);
  WriteTargets(s.Work("data/figure8.csv"), ToTargets(s.figure8), s.figure8.comments);
}

// 6. Plans and test-row evaluations in parallel, then the drives in
// sequence on the one rig.
void DriveFigure8(PaperStudy& s) {
  const std::size_t n = s.models.size();
  std::vector<std::vector<Prediction>> plans(n);
  s.evals.assign(n, {});
  ParallelFor(2 * n, s.options.threads, [&](std::size_t i) {
    const std::size_t m = i / 2;
    if (i % 2 == 0) {
      plans[m] = s.models[m].model->PredictPath(s.figure8.targets_mm);
    } else {
      const Pairs& test = s.data.test;
      const std::vector<Prediction> p = s.models[m].model->PredictBatch(test.tips_mm);
      for (std::size_t k = 0; k < p.size(); ++k) {
        s.evals[m].push_back({test.tips_mm[k], test.pressures_kpa[k], p[k]});
      }
    }
  });
  s.runs.assign(n, {});
  Progress bar("drive", n * s.figure8.targets_mm.size());
  for (std::size_t m = 0; m < n; ++m) {
    s.runs[m] = DrivePlan(s.figure8.targets_mm, plans[m], *s.rig, s.options.drive, &bar);
  }
}

// 6b. Beyond the paper (issue 8, studies/beyond.h): every model driven
// closed-loop, the hysteresis-aware inverse, the ensemble, and
// global-search initialisation raced against multi-start LM.
void BeyondThePaper(PaperStudy& s) {
  BeyondInputs in;
  for (const auto& m : s.models) in.models.push_back({m.name, m.model});
  in.samples = &s.samples;
  in.data = &s.data;
  in.bp = TrainerOptionsOf(s.chosen().spec, s.options.training);
  in.hidden_from = s.options.hidden.from;
  in.hidden_to = s.options.hidden.to;
  in.targets_mm = s.figure8.targets_mm;
  in.rig = s.rig.get();
  in.bp_open_loop = s.runs[0];
  in.threads = s.options.threads;
  s.beyond = RunBeyond(in, s.options.beyond);
}

// 6c. The best model for the rig: every model driven to the measured tips
// of the validation rows (held out of every fit; never the test rows or
// the figure-8), in their order as one path (PredictPath, so a
// history-aware model knows where the rig comes from), the lowest mean
// position error wins, ties to the first.
void ChooseBestModel(PaperStudy& s) {
  const std::size_t n = s.models.size();
  const std::vector<Vec3>& targets = s.data.validation.tips_mm;
  std::vector<std::vector<Prediction>> plans(n);
  ParallelFor(n, s.options.threads,
              [&](std::size_t m) { plans[m] = s.models[m].model->PredictPath(targets); });
  s.validation_mean_mm.assign(n, 0.0);
  s.best_index = 0;
  Progress bar("validation drive", n * targets.size());
  for (std::size_t m = 0; m < n; ++m) {
    const std::vector<RunRow> run = DrivePlan(targets, plans[m], s.validation_rig(), s.options.drive, &bar);
    double sum = 0.0;
    for (const RunRow& row : run) sum += row.error_mm;
    s.validation_mean_mm[m] = run.empty() ? 0.0 : sum / static_cast<double>(run.size());
    if (s.validation_mean_mm[m] < s.validation_mean_mm[s.best_index]) s.best_index = m;
  }
}

// 7. Files: models, runs, evaluations, sweeps; Table 1 from them.

// The options a model file records in its provenance.
std::string ModelOptionsJson(const PaperStudy& s, const std::string& name) {
  if (std::string softik = SoftikModelOptionsJson(s, name); !softik.empty()) return softik;
  ojson o;
  o["study"] = "paper";
  o["model"] = name;
  if (name == "bp") {
    const SweepRunSpec& spec = s.chosen().spec;
    o["trainer"] = spec.trainer;
    o["hidden"] = spec.hidden;
    o["lr"] = spec.lr;
    o["run_seed"] = spec.seed;
    o["training"] = ojson::parse(s.options.training.ToJsonString());
    o["rows"] = "fit rows of the paper split (validation rows held out)";
  } else if (name == "inversion-bp") {
    o["forward_trainer"] = "lm";
    o["forward_hidden"] = s.forward_options.hidden;
    o["forward_seed"] = s.forward_options.seed;
    o["forward_goal_mse"] = 0.0;
    o["forward_max_iterations"] = s.forward_options.max_iterations;
    o["rows"] = "fit rows of the paper split";
  } else {
    o["calibration_loss"] = ToString(s.calibration_options.loss);
    o["cap_mm"] = s.calibration_options.geometry.cap_mm;
  }
  return o.dump();
}

void WriteModelFiles(const PaperStudy& s) {
  if (!s.test_runs.empty()) MakeDirectories(s.Work("runs/test"));
  for (std::size_t m = 0; m < s.models.size(); ++m) {
    const ModelEntry& entry = s.models[m];
    Provenance prov;
    const bool from_elongation = entry.name == "analytical" || entry.name == "inversion-analytical";
    prov.data_path = from_elongation ? s.elongation_name : s.samples_name;
    prov.data_sha256 = from_elongation ? s.inputs[1].sha256 : s.inputs[0].sha256;
    prov.seed = s.options.seed;
    prov.options_json = ModelOptionsJson(s, entry.name);
    SaveModel(s.Work(entry.file), *entry.model, prov);
    std::vector<std::string> comments = DriveComments(*entry.model, *s.rig);
    comments.push_back("targets data/figure8.csv");
    WriteRun(s.Work("runs/" + entry.name + ".csv"), s.runs[m], comments);
    if (!s.test_runs.empty()) {
      std::vector<std::string> test = DriveComments(*entry.model, *s.test_surrogate);
      test.push_back("targets: the measured tips of the test rows of " + s.samples_name + ", in collection order");
      WriteRun(s.Work("runs/test/" + entry.name + ".csv"), s.test_runs[m], test);
    }
    WriteFileAtomic(
        s.Work("eval/" + entry.name + ".csv"),
        FormatEval(s.evals[m], s.limits,
                   {"model " + entry.name + ": test rows of the paper split, " + s.samples_name}));
  }
  WriteFileAtomic(s.Work("best.json"), ReadFileOrThrow(s.Work(s.models[s.best_index].file)));
}

void WriteFiles(PaperStudy& s) {
  WriteModelFiles(s);
  MakeDirectories(s.Work("beyond"));
  for (const auto& [name, text] : s.beyond.files) WriteFileAtomic(s.Work(name), text);
  const auto json = [](const ojson& j) { return j.dump(1) + "\n"; };
  WriteFileAtomic(s.Work("sweeps/hidden.json"),
                  json(SweepJson("hidden", s.hidden_runs, HiddenBestJson(s), false)));
  WriteFileAtomic(s.Work("sweeps/hidden-runs.csv"), SweepRunsCsv(s.hidden_runs));
  WriteFileAtomic(s.Work("sweeps/lr.json"), json(SweepJson("lr", s.lr_runs, LrBestJson(s), false)));
  WriteFileAtomic(s.Work("sweeps/lr-runs.csv"), SweepRunsCsv(s.lr_runs));
  WriteFileAtomic(s.Work("sweeps/lr-losses.csv"), SweepLossesCsv(s.lr_runs));
  // Table 1 is computed from the files just written, as anyone can redo it.
  std::vector<std::string> names;
  for (const ModelEntry& m : s.models) names.push_back(m.name);
  s.table1 = Table1FromFiles(s.Work(""), names);
}

// 8. Figures.
void RenderFigures(PaperStudy& s) {
  const PaperStudyOptions& options = s.options;
  s.fig_models.resize(s.models.size());
  for (std::size_t m = 0; m < s.models.size(); ++m) {
    s.fig_models[m] = {s.models[m].name, s.runs[m], s.evals[m]};
  }
  const ElongationCurve curve = MakeElongationCurve(s.cal);
  std::vector<std::pair<PlotSpec, std::string>> specs = {
      {MakeFig5(s.hidden_runs),
       "Fig. 5: test R^2 of " + std::to_string(options.hidden.repeats) +
           " trainings per hidden size and trainer (box: quartiles; whiskers: "
           "min and max; cross: median; dot: mean). The choice uses validation R^2."},
      {MakeFig6a(s.lr_runs),
       "Fig. 6a: training loss (standardised MSE) every 10 iterations for each "
       "learning rate of gradient descent, and the LM trainer for reference."},
      {MakeFig6b(s.lr_runs[s.lr_choice.run], options.training.goal_mse),
       "Fig. 6b: convergence of the chosen learning rate (gd, lr = " +
           FormatDouble(s.lr_choice.lr) + "), loss every 10 iterations, with the goal."},
      {MakeFig7(s.fig_models, s.limits),
       "Fig. 7: predicted against true pressures on the test rows, every model."},
      {MakeFig9(curve.data_pressure_kpa, curve.data_length_mm, curve.curve_pressure_kpa,
                curve.curve_length_mm,
                "fit: k = " + Fixed(s.cal.parameters.k_per_mpa, 3) + " MPa^-1"),
       "Fig. 9: the elongation run and the fitted law of eqs. (19)-(21)."},
  };
  for (const auto& fm : s.fig_models) {
    specs.push_back({MakeFig10(fm), "Fig. 10 (" + fm.model +
                                        "): input pressures, and the target "
                                        "and reached paths in top and side views."});
  }
  specs.push_back(
      {MakeFig11(s.fig_models), "Fig. 11: position error at every waypoint of the figure-8."});
  specs.push_back({s.beyond.figure, s.beyond.figure_caption});
  s.figures.resize(specs.size());
  ParallelFor(specs.size(), options.threads, [&](std::size_t i) {
    const PlotSpec& spec = specs[i].first;
    s.figures[i] = {spec.name, "figures/" + spec.name + ".svg", specs[i].second,
                    s.plotter.Render(spec)};
  });
  for (const auto& f : s.figures) WriteFileAtomic(s.Work(f.file), f.svg);
}

// timing.json: the wall times, outside the byte-for-byte promise.
void WriteTiming(const PaperStudy& s, const PaperStudyResult& result) {
  ojson timing;
  timing["note"] = "wall times: not covered by the byte-for-byte promise";
  timing["seconds_total"] = result.seconds;
  for (const auto& [name, seconds] : result.stage_seconds) timing["stages"][name] = seconds;
  timing["threads"] = ResolveThreads(s.options.threads);
  timing["beyond"] = s.beyond.timing;
  WriteFileAtomic(s.Work("timing.json"), timing.dump(1) + "\n");
}

// The study itself is done; a pointer that cannot be written is a warning.
void RecordPointer(const PaperStudyOptions& options, PaperStudyResult* result) {
  if (options.pointer_path.empty()) return;
  try {
    std::error_code ec;
    const fs::path abs = fs::absolute(options.out_dir, ec);
    MakeDirectories(fs::path(options.pointer_path).parent_path().string());
    WriteFileAtomic(options.pointer_path,
                    (ec ? fs::path(options.out_dir) : abs).lexically_normal().string() + "\n");
  } catch (const Error& e) {
    result->pointer_error = e.what();
  }
}

}  // namespace
}  // namespace paper_study

PaperStudyResult RunPaperStudy(const PaperStudyOptions& options) {
  using namespace paper_study;
  const Clock::time_point t0 = Clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  PaperStudyResult result;
  result.out_dir = options.out_dir;
  auto stage = [&, last = Clock::now()](const std::string& name) mutable {
    result.stage_seconds.emplace_back(name, SecondsSince(last));
    last = Clock::now();
  };

  PaperStudy s(options);
  s.gnuplot_version = s.plotter.Version();  // fails early without gnuplot
  Staging staging(options.out_dir);
  s.work_dir = staging.path();
  Collect(s);
  stage("data");
  SplitRows(s);
  FitSurrogates(s);
  Calibrate(s);
  stage("calibration");
  SweepHidden(s);
  stage("sweep hidden");
  SweepLr(s);
  stage("sweep lr");
  FitInversionBaselines(s);
  stage("inversion baselines");
  TrainSoftikModels(s);
  stage("softik models");
  PlanFigure8(s);
  stage("figure-8");
  DriveFigure8(s);
  DriveTestRows(s);
  stage("drive");
  BeyondThePaper(s);
  stage("beyond");
  ChooseBestModel(s);
  stage("best model");
  WriteFiles(s);
  stage("files");
  RenderFigures(s);
  stage("figures");
  WriteReport(s);
  stage("report");

  result.seconds = SecondsSince(t0);
  WriteTiming(s, result);
  staging.Commit({"report.md", "report.html"});
  result.table1 = s.table1;
  result.best_model = s.best_model();
  result.offline = options.offline;
  result.warnings = s.warnings;
  result.best_path = options.out_dir + "/best.json";
  RecordPointer(options, &result);
  return result;
}

}  // namespace softik
