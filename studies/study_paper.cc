#include "studies/study_paper.h"

#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "calibration/elongation_fit.h"
#include "calibration/offset_fit.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "core/version.h"
#include "hw/collect.h"
#include "hw/rig_config.h"
#include "hw/sim_rig.h"
#include "models/analytical_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"
#include "solvers/train_bp.h"
#include "studies/analytical_geometry.h"
#include "studies/figures.h"
#include "studies/plot.h"
#include "studies/provenance.h"
#include "studies/reach_oracle.h"
#include "studies/report.h"

namespace softik {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using ojson = nlohmann::ordered_json;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

ojson Num(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

// The study's work directory, DIR/.partial-XXXXXX, moved into DIR by Commit().
// If the study fails first it is removed, and so are DIR and any of its
// parents that this class created (a DIR that existed before is left as it
// was).
class Staging {
 public:
  explicit Staging(const std::string& out_dir) : out_dir_(out_dir) {
    // The directories MakeDirectories is about to create, deepest first.
    std::error_code ec;
    for (fs::path p = fs::path(out_dir_); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
      created_.push_back(p);
      if (p == p.parent_path()) break;
    }
    try {
      MakeDirectories(out_dir_);
      std::string pattern = (fs::path(out_dir_) / ".partial-XXXXXX").string();
      if (::mkdtemp(pattern.data()) == nullptr) {
        throw RuntimeError("cannot create a work directory in " + out_dir_);
      }
      path_ = pattern;
      for (const char* sub : {"data", "models", "runs", "eval", "sweeps", "figures"}) {
        MakeDirectories(path_ + "/" + sub);
      }
    } catch (...) {
      Discard();
      throw;
    }
  }
  ~Staging() { Discard(); }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;

  std::string operator/(const std::string& rel) const { return path_ + "/" + rel; }

  // Moves every entry into DIR, replacing what is there (each entry is whole
  // at all times: a rename). Report files last, so a report never points at
  // figures that are not there yet.
  void Commit(const std::vector<std::string>& last) {
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(path_)) entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    std::stable_partition(entries.begin(), entries.end(), [&](const fs::path& p) {
      return std::find(last.begin(), last.end(), p.filename().string()) == last.end();
    });
    for (const fs::path& from : entries) {
      const fs::path to = fs::path(out_dir_) / from.filename();
      std::error_code ec;
      if (fs::is_directory(to, ec)) fs::remove_all(to, ec);
      fs::rename(from, to, ec);
      if (ec) throw RuntimeError("cannot move " + from.string() + " to " + to.string() + ": " + ec.message());
    }
    created_.clear();  // DIR now holds the study: keep it
  }

 private:
  // Removes the work directory, then each directory in created_ that is
  // empty (fs::remove leaves a non-empty one alone).
  void Discard() noexcept {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
    for (const fs::path& p : created_) fs::remove(p, ec);
  }

  std::string out_dir_;
  std::string path_;
  std::vector<fs::path> created_;  // deepest first
};

struct InputFile {
  std::string role;  // "samples", "elongation", "rig config", ...
  std::string path;  // as the report names it
  std::string sha256;
};

struct ModelEntry {
  std::string name;  // Table 1's model column
  const InverseModel* model = nullptr;
  std::string file;  // models/NAME.json
};

std::string Join(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + FormatDouble(v[i]);
  return s;
}

std::string JoinStrings(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

}  // namespace

const std::vector<std::string>& Table1Models() {
  static const std::vector<std::string> models = {"bp", "analytical", "inversion-bp",
                                                  "inversion-analytical"};
  return models;
}

bool PaperStudyOptions::IsValid(std::string* error) const {
  if (out_dir.empty()) {
    *error = "--out DIR is required";
    return false;
  }
  if (samples_path.empty() != elongation_path.empty()) {
    *error = "--data and --elongation go together (real rig data, no collection)";
    return false;
  }
  if (!grid_levels_kpa.empty() && grid_levels_kpa.size() < 2) {
    *error = "--levels: at least two pressure levels";
    return false;
  }
  for (double l : grid_levels_kpa) {
    if (!rig.limits.Contains(Vec3::Constant(l))) {
      *error = "--levels: level " + FormatDouble(l) + " kPa is outside the limits " +
               rig.limits.ToString();
      return false;
    }
  }
  if (grid_repeats < 1 || grid_repeats > 100 || elongation_repeats < 1 || elongation_repeats > 100) {
    *error = "--grid-repeats and --elongation-repeats must be in [1, 100]";
    return false;
  }
  if (threads < 0) {
    *error = "--threads must be >= 0";
    return false;
  }
  if (!(validation_fraction > 0.0 && validation_fraction <= 0.5)) {
    *error = "--validation must be in (0, 0.5]";
    return false;
  }
  if (std::find(lr.trainers.begin(), lr.trainers.end(), "gd") == lr.trainers.end()) {
    *error = "the learning-rate sweep needs the gd trainer";
    return false;
  }
  std::string why;
  if (!rig.limits.IsValid(&why) || !hidden.IsValid(&why) || !lr.IsValid(&why) ||
      !training.IsValid(&why) || !figure8.IsValid(&why) || !drive.IsValid(&why) ||
      !beyond.IsValid(&why)) {
    *error = why;
    return false;
  }
  return true;
}

void PaperStudyOptions::MakeQuick() {
  hidden.from = 11;
  hidden.to = 13;
  hidden.repeats = 3;
  lr.lrs = {0.001, 0.01, 0.1};
  training.max_iterations = 150;
  figure8.waypoints = 21;
  grid_repeats = 2;
  elongation_repeats = 2;
  beyond.MakeQuick();
}

std::string DefaultPointerPath() {
  const auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v != nullptr ? std::string(v) : std::string();
  };
  if (const std::string s = env("SOFTIK_STATE_DIR"); !s.empty()) return s + "/last-study";
  if (const std::string s = env("XDG_STATE_HOME"); !s.empty()) return s + "/softik/last-study";
  if (const std::string s = env("HOME"); !s.empty()) return s + "/.local/state/softik/last-study";
  return "";
}

std::string ResolveModelPath(const std::string& spec, const std::string& pointer_path) {
  std::error_code ec;
  if (spec == "best") {
    if (pointer_path.empty() || !fs::exists(pointer_path, ec)) {
      throw InputError("--model best: no study has chosen a model yet (no pointer file " +
                       (pointer_path.empty() ? std::string("(no HOME)") : pointer_path) +
                       "); run `softik study paper --out DIR` first, or pass --model DIR");
    }
    std::string dir = ReadFileOrThrow(pointer_path);
    while (!dir.empty() && (dir.back() == '\n' || dir.back() == '\r')) dir.pop_back();
    const std::string best = dir + "/best.json";
    if (!fs::exists(best, ec)) {
      throw InputError("--model best: the last study (" + dir + ", from " + pointer_path +
                       ") has no best.json any more");
    }
    return best;
  }
  if (fs::is_directory(spec, ec)) {
    const std::string best = spec + "/best.json";
    if (!fs::exists(best, ec)) throw InputError("--model " + spec + ": no best.json in that directory");
    return best;
  }
  return spec;
}

PaperStudyResult RunPaperStudy(const PaperStudyOptions& options) {
  const Clock::time_point t0 = Clock::now();
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  PaperStudyResult result;
  result.out_dir = options.out_dir;
  auto stage = [&, last = Clock::now()](const std::string& name) mutable {
    result.stage_seconds.emplace_back(name, SecondsSince(last));
    last = Clock::now();
  };

  PlotterOptions po;
  po.gnuplot = options.gnuplot;
  const Plotter plotter(po);
  const std::string gnuplot_version = plotter.Version();  // fails early without gnuplot
  // The limits every step works within: --limits, narrowed to what the rig
  // itself allows (a protocol rig reports its own; the rig enforces the
  // intersection), once a rig is made.
  PressureLimits limits = options.rig.limits;
  std::vector<double> grid_levels;

  Staging staging(options.out_dir);
  RigOptions rig_options = options.rig;
  rig_options.seed = options.seed;

  // 1. Data: collected on the rig, or the user's files.
  std::vector<InputFile> inputs;
  SampleFile samples, elongation;
  std::string samples_name = "data/samples.csv", elongation_name = "data/elongation.csv";
  std::string data_source;
  if (!options.samples_path.empty()) {
    samples = ReadSamples(options.samples_path);
    elongation = ReadElongation(options.elongation_path);
    WriteFileAtomic(staging / samples_name, ReadFileOrThrow(options.samples_path));
    WriteFileAtomic(staging / elongation_name, ReadFileOrThrow(options.elongation_path));
    inputs.push_back({"samples (--data)", options.samples_path, Sha256OfFile(options.samples_path)});
    inputs.push_back({"elongation run (--elongation)", options.elongation_path,
                      Sha256OfFile(options.elongation_path)});
    data_source = "files given with --data and --elongation (copied to data/)";
  } else {
    std::unique_ptr<Rig> rig = MakeRig(rig_options);
    limits = rig->limits();
    grid_levels = options.grid_levels_kpa.empty() ? GridLevels(limits) : options.grid_levels_kpa;
    ElongationProtocol eo;
    eo.repeats = options.elongation_repeats;
    // Eleven levels across the limits, as the paper's 0..200 kPa step 20.
    eo.step_kpa = limits.span_kpa() / 10.0;
    elongation = CollectElongation(*rig, eo);
    GridProtocol go;
    go.levels_kpa = grid_levels;
    go.repeats = options.grid_repeats;
    samples = CollectGrid(*rig, go);
    WriteSamples(staging / elongation_name, elongation);
    WriteSamples(staging / samples_name, samples);
    inputs.push_back({"samples (collected)", samples_name, Sha256OfFile(staging / samples_name)});
    inputs.push_back({"elongation run (collected)", elongation_name,
                      Sha256OfFile(staging / elongation_name)});
    data_source = "collected by this study on the rig `" + rig->Describe() + "`";
  }
  if (!options.rig.config_path.empty()) {
    inputs.push_back({"rig config (--rig-config)", options.rig.config_path,
                      Sha256OfFile(options.rig.config_path)});
  }
  if (!options.rig.cameras_path.empty()) {
    inputs.push_back({"cameras (--cameras)", options.rig.cameras_path,
                      Sha256OfFile(options.rig.cameras_path)});
  }
  // The drives get a rig of their own (the same build, a noise stream
  // seeded apart), so they do not depend on what collection did before:
  // the study on given files drives exactly as the one that collected them.
  RigOptions drive_rig_options = rig_options;
  drive_rig_options.seed = DeriveSeed(options.seed, 200);
  std::unique_ptr<Rig> rig = MakeRig(drive_rig_options);
  if (rig->limits().min_kpa > limits.min_kpa || rig->limits().max_kpa < limits.max_kpa) {
    // Given data, or a rig whose limits changed between the two connections:
    // the models keep to what the drive rig allows.
    limits = PressureLimits{std::max(limits.min_kpa, rig->limits().min_kpa),
                            std::min(limits.max_kpa, rig->limits().max_kpa)};
    if (!limits.IsValid(&why)) throw InputError("the drive rig's limits " + rig->limits().ToString() +
                                                " leave nothing of " + options.rig.limits.ToString());
  }
  if (grid_levels.empty()) {
    grid_levels = options.grid_levels_kpa.empty() ? GridLevels(limits) : options.grid_levels_kpa;
  }
  stage("data");

  // The paper's split, validation rows drawn from the training rows.
  const Pairs pairs = AverageRepetitions(samples);
  const SweepData data =
      MakeSweepData(pairs, SplitKind::kPaper, options.validation_fraction, DeriveSeed(options.seed, 100), limits);

  // 2. Calibration of the analytical model (Fig. 9): k and l0 from the
  // elongation run; d and eq. (22)'s areas from where `softik calibrate`
  // takes them (studies/analytical_geometry.h): the simulated rig's
  // configuration, or for any other rig d fitted to the fit rows.
  const AnalyticalGeometry geometry = ResolveAnalyticalGeometry(options.rig.spec, options.rig.config_path,
                                                                options.cap_mm, options.fit_chamber_offset);
  CalibrationOptions co;
  co.geometry = geometry.parameters;
  if (!co.IsValid(&why)) throw InputError(why);
  CalibrationResult cal = CalibrateElongation(elongation, co);
  std::optional<OffsetFitResult> offset_fit;
  if (geometry.fit_d) {
    offset_fit = FitChamberOffset(data.fit.pressures_kpa, data.fit.tips_mm, cal.parameters);
    cal.parameters.d_mm = offset_fit->d_mm;
    cal.parameters.rotation_deg = offset_fit->rotation_deg;
  }
  const AnalyticalInverseModel analytical(cal.parameters, limits);
  stage("calibration");

  // 3. Sweeps and the choice, on validation rows (Figs. 5, 6).
  const TrainCallback train = MakeBpTrainCallback(options.training, limits);
  const auto hidden_specs = HiddenSweepSpecs(options.hidden, DeriveSeed(options.seed, 101));
  const std::vector<SweepRunResult> hidden_runs =
      RunSweep(hidden_specs, data, train, options.threads, "sweep hidden");
  const HiddenChoice hidden_choice = ChooseHidden(hidden_runs);
  stage("sweep hidden");
  LrSweepOptions lr_options = options.lr;
  lr_options.hidden = hidden_choice.hidden;
  const auto lr_specs = LrSweepSpecs(lr_options, DeriveSeed(options.seed, 102));
  const std::vector<SweepRunResult> lr_runs =
      RunSweep(lr_specs, data, train, options.threads, "sweep lr");
  const LrChoice lr_choice = ChooseLr(lr_runs, "gd");
  stage("sweep lr");
  const SweepRunResult& chosen = hidden_runs[hidden_choice.run];
  const InverseModel& bp = *chosen.trained.model;

  // 4. The inversion baselines: a BP forward network (same rows, same
  // trainer settings as the chosen inverse network) and the calibrated
  // analytical forward model, each inverted with NLopt.
  TrainerOptions fo;
  fo.hidden = hidden_choice.hidden;
  fo.solver = TrainerKind::kLevenbergMarquardt;
  fo.max_iterations = options.training.max_iterations;
  fo.goal_mse = 0.0;  // a strong baseline: no early stop at the inverse's goal
  fo.seed = DeriveSeed(options.seed, 103);
  fo.restarts = options.training.restarts;
  fo.input_decay = options.training.input_decay;
  TrainingSummary forward_summary;
  std::unique_ptr<ForwardModel> forward_bp = TrainBpForward(data.fit, fo, &forward_summary);
  const InversionModel inversion_bp(std::move(forward_bp), InversionOptions{}, limits);
  const InversionModel inversion_analytical(std::make_unique<AnalyticalForwardModel>(cal.parameters),
                                            InversionOptions{}, limits);
  stage("inversion baselines");
  const std::vector<ModelEntry> models = {
      {"bp", &bp, "models/bp.json"},
      {"analytical", &analytical, "models/analytical.json"},
      {"inversion-bp", &inversion_bp, "models/inversion-bp.json"},
      {"inversion-analytical", &inversion_analytical, "models/inversion-analytical.json"},
  };

  // 5. The figure-8, checked reachable on the rig's model: the simulated
  // rig's noise-free equilibrium, or the calibrated analytical forward model
  // for any other rig.
  const ReachOracle oracle = MakeReachOracle(rig.get(), &cal.parameters);
  const std::string& oracle_name = oracle.name;
  const Figure8 figure8 = MakeFigure8(options.figure8, oracle.tip, limits);
  WriteTargets(staging / "data/figure8.csv", ToTargets(figure8), figure8.comments);
  stage("figure-8");

  // 6. Plans and test-row evaluations in parallel, then the drives in
  // sequence on the one rig.
  std::vector<std::vector<Prediction>> plans(models.size());
  std::vector<std::vector<EvalRow>> evals(models.size());
  ParallelFor(2 * models.size(), options.threads, [&](std::size_t i) {
    const std::size_t m = i / 2;
    if (i % 2 == 0) {
      plans[m] = models[m].model->PredictPath(figure8.targets_mm);
    } else {
      const std::vector<Prediction> p = models[m].model->PredictBatch(data.test.tips_mm);
      for (std::size_t k = 0; k < p.size(); ++k) {
        evals[m].push_back({data.test.tips_mm[k], data.test.pressures_kpa[k], p[k]});
      }
    }
  });
  std::vector<std::vector<RunRow>> runs(models.size());
  {
    Progress bar("drive", models.size() * figure8.targets_mm.size());
    for (std::size_t m = 0; m < models.size(); ++m) {
      runs[m] = DrivePlan(figure8.targets_mm, plans[m], *rig, options.drive, &bar);
    }
  }
  stage("drive");

  // 6b. Beyond the paper (issue 8, studies/beyond.h): every model driven
  // closed-loop, the hysteresis-aware inverse, the bootstrap ensemble, and
  // global-search initialisation raced against multi-start LM.
  BeyondInputs beyond_inputs;
  for (const auto& m : models) beyond_inputs.models.push_back({m.name, m.model});
  beyond_inputs.samples = &samples;
  beyond_inputs.data = &data;
  beyond_inputs.bp = TrainerOptionsOf(chosen.spec, options.training);
  beyond_inputs.hidden_from = options.hidden.from;
  beyond_inputs.hidden_to = options.hidden.to;
  beyond_inputs.targets_mm = figure8.targets_mm;
  beyond_inputs.rig = rig.get();
  beyond_inputs.bp_open_loop = runs[0];
  beyond_inputs.threads = options.threads;
  const BeyondResult beyond = RunBeyond(beyond_inputs, options.beyond);
  stage("beyond");

  // 6c. The best model for the rig: every model driven to the measured tips
  // of the validation rows (held out of every fit; never the test rows or
  // the figure-8), the lowest mean position error wins, ties to the first.
  std::vector<double> validation_mean_mm(models.size(), 0.0);
  std::size_t best_index = 0;
  {
    const std::vector<Vec3>& targets = data.validation.tips_mm;
    std::vector<std::vector<Prediction>> vplans(models.size());
    ParallelFor(models.size(), options.threads,
                [&](std::size_t m) { vplans[m] = models[m].model->PredictBatch(targets); });
    Progress bar("validation drive", models.size() * targets.size());
    for (std::size_t m = 0; m < models.size(); ++m) {
      const std::vector<RunRow> run = DrivePlan(targets, vplans[m], *rig, options.drive, &bar);
      double sum = 0.0;
      for (const RunRow& row : run) sum += row.error_mm;
      validation_mean_mm[m] = run.empty() ? 0.0 : sum / static_cast<double>(run.size());
      if (validation_mean_mm[m] < validation_mean_mm[best_index]) best_index = m;
    }
  }
  const std::string best_model = models[best_index].name;
  stage("best model");

  // 7. Files: models, runs, evaluations, sweeps; Table 1 from them.
  const std::string samples_sha = inputs[0].sha256, elongation_sha = inputs[1].sha256;
  for (std::size_t m = 0; m < models.size(); ++m) {
    Provenance prov;
    const bool from_elongation = models[m].name == "analytical" || models[m].name == "inversion-analytical";
    prov.data_path = from_elongation ? elongation_name : samples_name;
    prov.data_sha256 = from_elongation ? elongation_sha : samples_sha;
    prov.seed = options.seed;
    ojson o;
    o["study"] = "paper";
    o["model"] = models[m].name;
    if (models[m].name == "bp") {
      o["trainer"] = chosen.spec.trainer;
      o["hidden"] = chosen.spec.hidden;
      o["lr"] = chosen.spec.lr;
      o["run_seed"] = chosen.spec.seed;
      o["training"] = ojson::parse(options.training.ToJsonString());
      o["rows"] = "fit rows of the paper split (validation rows held out)";
    } else if (models[m].name == "inversion-bp") {
      o["forward_trainer"] = "lm";
      o["forward_hidden"] = fo.hidden;
      o["forward_seed"] = fo.seed;
      o["forward_goal_mse"] = 0.0;
      o["forward_max_iterations"] = fo.max_iterations;
      o["rows"] = "fit rows of the paper split";
    } else {
      o["calibration_loss"] = ToString(co.loss);
      o["cap_mm"] = co.geometry.cap_mm;
    }
    prov.options_json = o.dump();
    SaveModel(staging / models[m].file, *models[m].model, prov);
    std::vector<std::string> comments = DriveComments(*models[m].model, *rig);
    comments.push_back("targets data/figure8.csv");
    WriteRun(staging / ("runs/" + models[m].name + ".csv"), runs[m], comments);
    WriteFileAtomic(staging / ("eval/" + models[m].name + ".csv"),
                    FormatEval(evals[m], limits,
                               {"model " + models[m].name + ": test rows of the paper split, " +
                                samples_name}));
  }
  WriteFileAtomic(staging / "best.json", ReadFileOrThrow(staging / models[best_index].file));
  MakeDirectories(staging / "beyond");
  for (const auto& [name, text] : beyond.files) WriteFileAtomic(staging / name, text);
  ojson hidden_best = {{"trainer", hidden_choice.trainer}, {"hidden", hidden_choice.hidden},
                       {"run", hidden_choice.run},
                       {"median_validation_r2", Num(hidden_choice.median_validation_r2)},
                       {"mean_validation_r2", Num(hidden_choice.mean_validation_r2)},
                       {"test_r2", Num(chosen.test.r2)}, {"rule", "highest median validation R^2"}};
  ojson lr_best = {{"trainer", lr_choice.trainer}, {"lr", lr_choice.lr}, {"run", lr_choice.run},
                   {"mean_validation_loss", Num(lr_choice.mean_validation_loss)},
                   {"test_r2", Num(lr_runs[lr_choice.run].test.r2)},
                   {"rule", "lowest mean final validation loss"}};
  WriteFileAtomic(staging / "sweeps/hidden.json", SweepJson("hidden", hidden_runs, hidden_best, false).dump(1) + "\n");
  WriteFileAtomic(staging / "sweeps/hidden-runs.csv", SweepRunsCsv(hidden_runs));
  WriteFileAtomic(staging / "sweeps/lr.json", SweepJson("lr", lr_runs, lr_best, false).dump(1) + "\n");
  WriteFileAtomic(staging / "sweeps/lr-runs.csv", SweepRunsCsv(lr_runs));
  WriteFileAtomic(staging / "sweeps/lr-losses.csv", SweepLossesCsv(lr_runs));
  // Table 1 is computed from the files just written, as anyone can redo it.
  const std::vector<Table1Row> table1 = Table1FromFiles(staging / "", Table1Models());
  stage("files");

  // 8. Figures.
  std::vector<ModelFigureData> fig_models(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) fig_models[m] = {models[m].name, runs[m], evals[m]};
  const ElongationCurve curve = MakeElongationCurve(cal);
  std::vector<std::pair<PlotSpec, std::string>> specs = {
      {MakeFig5(hidden_runs), "Fig. 5: test R^2 of " + std::to_string(options.hidden.repeats) +
                                  " trainings per hidden size and trainer (box: quartiles; whiskers: "
                                  "min and max; cross: median; dot: mean). The choice uses validation R^2."},
      {MakeFig6a(lr_runs), "Fig. 6a: training loss (standardised MSE) every 10 iterations for each "
                           "learning rate of gradient descent, and the LM trainer for reference."},
      {MakeFig6b(lr_runs[lr_choice.run], options.training.goal_mse),
       "Fig. 6b: convergence of the chosen learning rate (gd, lr = " + FormatDouble(lr_choice.lr) +
           "), loss every 10 iterations, with the goal."},
      {MakeFig7(fig_models, limits), "Fig. 7: predicted against true pressures on the test rows, "
                                     "every model."},
      {MakeFig9(curve.data_pressure_kpa, curve.data_length_mm, curve.curve_pressure_kpa,
                curve.curve_length_mm, "fit: k = " + Fixed(cal.parameters.k_per_mpa, 3) + " MPa^-1"),
       "Fig. 9: the elongation run and the fitted law of eqs. (19)-(21)."},
  };
  for (const auto& fm : fig_models) {
    specs.push_back({MakeFig10(fm), "Fig. 10 (" + fm.model + "): input pressures, and the target "
                                    "and reached paths in top and side views."});
  }
  specs.push_back({MakeFig11(fig_models), "Fig. 11: position error at every waypoint of the figure-8."});
  specs.push_back({beyond.figure, beyond.figure_caption});
  std::vector<ReportFigure> figures(specs.size());
  ParallelFor(specs.size(), options.threads, [&](std::size_t i) {
    const PlotSpec& s = specs[i].first;
    figures[i] = {s.name, "figures/" + s.name + ".svg", specs[i].second, plotter.Render(s)};
  });
  for (const auto& f : figures) WriteFileAtomic(staging / f.file, f.svg);
  stage("figures");

  // 9. The report.
  StudyReport report;
  report.title = "softik: the paper's study, reproduced";
  report.figures = figures;
  report.table1 = table1;
  const auto paper = PaperTable1();
  const auto row_of = [&](const std::string& name) -> const Table1Row& {
    for (const auto& r : table1) {
      if (r.model == name) return r;
    }
    throw RuntimeError("Table 1 lacks " + name);
  };
  const bool bp_ahead = row_of("bp").position.mean_mm < row_of("analytical").position.mean_mm;
  const double length_mm = rig->length_at_rest_mm();
  {
    ReportSection s;
    s.title = "Summary";
    s.Paragraph("Every model was driven open loop along a " + std::to_string(figure8.targets_mm.size()) +
                "-waypoint figure-8 on the rig `" + rig->Describe() + "`; data " + data_source + ".");
    s.Paragraph(std::string("The BP network (3-") + std::to_string(hidden_choice.hidden) + "-3, " +
                hidden_choice.trainer + " trainer, chosen on validation rows) reached a mean position error of " +
                Fixed(row_of("bp").position.mean_mm, 2) + " mm against the analytical model's " +
                Fixed(row_of("analytical").position.mean_mm, 2) + " mm: the BP network is " +
                (bp_ahead ? "ahead of the analytical model, as in the paper"
                          : "NOT ahead of the analytical model, unlike the paper") +
                " (5.17 mm against 6.34 mm).");
    {
      std::string driven;
      for (std::size_t m = 0; m < models.size(); ++m) {
        driven += (m == 0 ? "" : ", ") + models[m].name + " " + Fixed(validation_mean_mm[m], 2) + " mm";
      }
      s.Paragraph("The best model for the rig is " + best_model + ", in `best.json` (drive with it by "
                  "`softik drive --model best`): chosen by driving every model to the measured tips of the " +
                  std::to_string(data.validation.size()) +
                  " validation rows, held out of every fit, and taking the lowest mean position error (" +
                  driven + "); the test rows and the figure-8 play no part in the choice.");
    }
    const bool truth = !table1.empty() && std::all_of(table1.begin(), table1.end(), [](const Table1Row& r) {
      return r.true_position.has_value();
    });
    ReportTable t;
    t.header = {"model", "mean (mm)", "max (mm)", "std (mm)", "mean (% of length)", "MAPE (%)",
                "max APE (%)", "R^2"};
    if (truth) t.header.insert(t.header.begin() + 4, {"true mean (mm)", "true max (mm)"});
    for (const auto& r : table1) {
      std::vector<std::string> cells = {r.model, Fixed(r.position.mean_mm, 2), Fixed(r.position.max_mm, 2),
                                        Fixed(r.position.std_mm, 2), Fixed(r.position.mean_pct_length, 2),
                                        Fixed(r.pressure.mape_pct, 2), Fixed(r.pressure.max_ape_pct, 2),
                                        Fixed(r.pressure.r2, 4)};
      if (truth) {
        cells.insert(cells.begin() + 4, {Fixed(r.true_position->mean_mm, 2), Fixed(r.true_position->max_mm, 2)});
      }
      t.rows.push_back(std::move(cells));
    }
    s.Paragraph("Table 1 (this study; `table1.csv`). Position error over the figure-8's waypoints, as the "
                "rig measured it; mean as % of the length at rest, " + Fixed(length_mm, 1) + " mm. " +
                (truth ? "True mean and max: the distance of the noise-free tip (the simulated rig's state, "
                         "hysteresis included, without pressure ripple or camera noise) from each waypoint; "
                         "the measured error adds the measurement's noise to it. "
                       : "") +
                "MAPE, max APE and R^2: pressure prediction on the test rows of the paper's split (" +
                std::to_string(data.test.size()) + " pairs; MAPE leaves out the pairs whose true pressure "
                "is 0 kPa).");
    s.Table(t);
    ReportTable p;
    p.header = {"model", "mean (mm)", "max (mm)", "mean (% of length)", "MAPE (%)", "max APE (%)", "R^2"};
    for (const auto& v : paper) {
      p.rows.push_back({v.model, Fixed(v.mean_mm, 2), Fixed(v.max_mm, 2), Fixed(v.mean_pct_length, 2),
                        std::isfinite(v.mape_pct_bound) ? "< " + Fixed(v.mape_pct_bound, 0) : "n/a",
                        std::isfinite(v.max_ape_pct_bound) ? "< " + Fixed(v.max_ape_pct_bound, 0) : "n/a",
                        Fixed(v.r2, 4)});
    }
    s.Paragraph("The paper's values (Ma et al., Table 1 and Fig. 7), quoted for comparison, not computed "
                "here: measured on their physical actuator. The paper's 'standard deviation 0.38' is left "
                "out (NOTES.md erratum 8), and it states MAPE and max APE only as bounds.");
    s.Table(p);
    report.sections.push_back(s);
  }
  {
    ReportSection s;
    s.title = "The figure-8 and the drives (Figs. 10, 11)";
    s.Paragraph("A lemniscate of Gerono in the xy projection, x = " + Fixed(figure8.centre_x_mm, 2) +
                " + " + Fixed(figure8.half_width_x_mm, 2) + " sin t, y = " +
                Fixed(figure8.centre_y_mm, 2) + " + " + Fixed(figure8.half_width_y_mm, 2) +
                " sin 2t mm" +
                (figure8.sized_from_workspace
                     ? " (sized to the workspace: " + FormatDouble(100.0 * options.figure8.workspace_fill) +
                           " % of the largest such figure-8, x half width " +
                           Fixed(figure8.workspace_half_width_mm, 2) +
                           " mm, that stays inside the safe band at the mean pressure; centred on the tip at "
                           "equal pressures)"
                     : std::string()) +
                ", " + std::to_string(figure8.targets_mm.size()) + " waypoints from t = 0 to 2 pi "
                "(the first and last coincide); z follows the workspace: the tip z of the pressures with mean " +
                FormatDouble(figure8.mean_pressure_kpa) + " kPa that reach each (x, y). Every waypoint "
                "was checked reachable within the limits " + limits.ToString() + " kPa on " + oracle_name +
                ": worst residual " + Fixed(figure8.max_residual_mm, 4) + " mm; the pressures span [" +
                Fixed(figure8.min_pressure_kpa.minCoeff(), 1) + ", " + Fixed(figure8.max_pressure_kpa.maxCoeff(), 1) +
                "] kPa. Targets: `data/figure8.csv`.");
    s.Paragraph("Each model's pressures were computed along the path in order (warm starts for the "
                "inversion models), commanded waypoint by waypoint through the rig's limit-checked "
                "interface from vented chambers, and the tip measured " +
                std::to_string(options.drive.measurements_per_waypoint) +
                " time(s) per waypoint (averaged). Run files: `runs/MODEL.csv` (DATA.md's run format).");
    ReportTable t;
    t.header = {"model", "ok", "clamped", "unreachable"};
    for (std::size_t m = 0; m < models.size(); ++m) {
      int n[3] = {0, 0, 0};
      for (const auto& r : runs[m]) ++n[static_cast<int>(r.status)];
      t.rows.push_back({models[m].name, std::to_string(n[0]), std::to_string(n[1]), std::to_string(n[2])});
    }
    s.Table(t);
    for (const auto& fm : fig_models) s.Figure("fig10-" + fm.model);
    s.Figure("fig11");
    report.sections.push_back(s);
  }
  {
    ReportSection s;
    s.title = "Choosing the network (Figs. 5, 6a, 6b)";
    s.Paragraph("Rows: the paper's split of the " + std::to_string(pairs.size()) + " pairs (repetitions "
                "averaged): " + std::to_string(data.fit.size() + data.validation.size()) +
                " training pairs, of which " + std::to_string(data.validation.size()) +
                " were drawn (seeded) as validation rows and held out; " + std::to_string(data.fit.size()) +
                " fit the networks; the " + std::to_string(data.test.size()) +
                " test pairs are never used to choose.");
    s.Paragraph("Hidden sizes " + std::to_string(options.hidden.from) + " to " + std::to_string(options.hidden.to) +
                ", " + std::to_string(options.hidden.repeats) + " seeded trainings each with the trainers " +
                JoinStrings(options.hidden.trainers) + " (gd at lr = " + FormatDouble(options.hidden.lr) + "), " +
                std::to_string(options.training.max_iterations) + " iterations at most, goal MSE " +
                FormatDouble(options.training.goal_mse) +
                (options.training.input_decay > 0.0
                     ? ", input-weight decay " + FormatDouble(options.training.input_decay)
                     : std::string()) +
                ". Chosen: the trainer and size with the highest "
                "median validation R^2, " + hidden_choice.trainer + " 3-" + std::to_string(hidden_choice.hidden) +
                "-3 (median validation R^2 " + Fixed(hidden_choice.median_validation_r2, 4) +
                "), and its run with the best validation R^2 (run " + std::to_string(hidden_choice.run) +
                ", test R^2 " + Fixed(chosen.test.r2, 4) + ").");
    s.Figure("fig5");
    s.Paragraph("Learning rates " + Join(options.lr.lrs) + " for gradient descent at 3-" +
                std::to_string(hidden_choice.hidden) + "-3; the LM trainer has no learning rate and is drawn "
                "as the reference. Chosen: the lowest mean final validation loss, lr = " +
                FormatDouble(lr_choice.lr) + " (validation MSE " + Fixed(lr_choice.mean_validation_loss, 4) + ").");
    s.Figure("fig6a");
    s.Figure("fig6b");
    report.sections.push_back(s);
  }
  {
    ReportSection s;
    s.title = "Pressure prediction on the test rows (Fig. 7)";
    ReportTable t;
    t.header = {"model", "(row, chamber) pairs", "MAPE (%)", "left out (T = 0)", "max APE (%)", "R^2", "RMSE (kPa)",
                "RMSE (% of span)"};
    for (const auto& r : table1) {
      t.rows.push_back({r.model, std::to_string(r.pressure.n_pairs), Fixed(r.pressure.mape_pct, 2),
                        std::to_string(r.pressure.n_zero_excluded), Fixed(r.pressure.max_ape_pct, 2),
                        Fixed(r.pressure.r2, 4), Fixed(r.pressure.rmse_kpa, 2), Fixed(r.pressure.rmse_pct_span, 2)});
    }
    s.Table(t);
    s.Paragraph("Per-row predictions: `eval/MODEL.csv`. Note that the paper's split tests chamber-1 levels "
                "that include the top level, outside the training range (NOTES.md erratum 4).");
    s.Figure("fig7");
    report.sections.push_back(s);
  }
  {
    ReportSection s;
    s.title = "Calibrating the analytical model (Fig. 9)";
    s.Paragraph("Eqs. (19)-(21) fitted to the elongation run (" + std::to_string(cal.n) + " rows) with Ceres, " +
                ToString(co.loss) + " loss: k = " + Fixed(cal.parameters.k_per_mpa, 4) + " +- " +
                Fixed(cal.k_stderr_per_mpa, 4) + " MPa^-1, l0 = " + Fixed(cal.parameters.l0_mm, 3) + " +- " +
                Fixed(cal.l0_stderr_mm, 3) + " mm, " +
                (std::isfinite(cal.mu0_mpa)
                     ? "mu0 = " + Fixed(cal.mu0_mpa, 4) + " +- " + Fixed(cal.mu0_stderr_mpa, 4) + " MPa (eq. 22)"
                     : std::string("mu0 not derived (eq. 22 needs the chamber areas, unknown for this rig)")) +
                "; RMS residual " + Fixed(cal.rms_residual_kpa, 3) +
                " kPa. The paper's fit on its actuator: k = 2.128 MPa^-1, mu0 = 1.197 MPa.");
    s.Paragraph("Geometry: chamber offset d = " + Fixed(cal.parameters.d_mm, 3) + " mm" +
                (offset_fit ? " (fitted to the " + std::to_string(offset_fit->n) +
                                  " fit rows' tips: RMS tip error " + Fixed(offset_fit->rms_tip_error_mm, 3) +
                                  " mm" + (offset_fit->at_bound ? ", at the search bound: not identified" : "") +
                                  ")"
                            : std::string()) +
                (cal.parameters.rotation_deg != 0.0
                     ? ", the body turned by " + Fixed(cal.parameters.rotation_deg, 2) +
                           " deg about its axis (chambers at 90, 210, 330 deg plus that angle" +
                           (offset_fit ? ", fitted with d" : "") + ")"
                     : std::string()) +
                (std::isfinite(cal.mu0_mpa) ? ", areas A = " + Fixed(cal.parameters.chamber_area_mm2, 2) +
                                                  " mm^2 and A' = " + Fixed(cal.parameters.projected_area_mm2, 2) +
                                                  " mm^2"
                                            : std::string()) +
                ", rigid cap " + Fixed(cal.parameters.cap_mm, 1) + " mm; from " + geometry.source + ".");
    s.Figure("fig9");
    report.sections.push_back(s);
  }
  report.sections.push_back(beyond.section);
  {
    ReportSection s;
    s.title = "Reproducibility";
    s.Paragraph("Every file in this directory is regenerated byte for byte by the same command with the "
                "same data and seed, for any --threads: each training is seeded from (seed, run index) and "
                "stored by index. The one exception is `timing.json`, which holds wall times and is "
                "outside that promise; no other file holds a time.");
    s.List({"`report.md`, `report.html` (self-contained: figures embedded), `table1.csv`, `metrics.json`",
            "`best.json`: the best model for the rig, chosen on the validation rows' drives (`softik drive "
            "--model best` or `--model DIR`)",
            "`models/`: every model file; `runs/`: the drives; `eval/`: test-row predictions",
            "`sweeps/`: every training of Figs. 5 and 6 (`hidden.json`, `lr.json`, CSV)",
            "`data/`: samples, elongation run, figure-8 targets; `figures/`: the SVG figures (gnuplot)",
            "Table 1 is recomputed from `runs/` and `eval/` alone (studies/table1.h Table1FromFiles)"});
    report.sections.push_back(s);
  }
  {
    ReportSection s;
    s.title = "Provenance";
    std::vector<std::string> items;
    for (const auto& [name, version] : BuildVersions()) items.push_back(name + " " + version);
    items.push_back(gnuplot_version + " (figures, SVG terminal)");
    s.Paragraph("Built with:");
    s.List(items);
    s.Paragraph("Seed " + std::to_string(options.seed) + " (collection: seed; validation rows: DeriveSeed(seed, 100); "
                "sweeps: DeriveSeed(DeriveSeed(seed, 101 or 102), run); forward network: DeriveSeed(seed, 103); "
                "the drives' rig noise: DeriveSeed(seed, 200)). Drive rig: `" +
                rig->Describe() + "`, length at rest " + Fixed(length_mm, 1) + " mm.");
    ReportTable t;
    t.header = {"input", "file", "SHA-256"};
    for (const auto& in : inputs) t.rows.push_back({in.role, "`" + in.path + "`", "`" + in.sha256 + "`"});
    s.Paragraph("Inputs:");
    s.Table(t);
    ojson o;
    o["rig"] = options.rig.spec;
    o["rig_config"] = options.rig.config_path;
    o["limits_kpa"] = limits.ToString();
    o["limits_requested_kpa"] = options.rig.limits.ToString();
    o["seed"] = options.seed;
    o["grid_levels_kpa"] = grid_levels;
    o["grid_repeats"] = options.grid_repeats;
    o["elongation_repeats"] = options.elongation_repeats;
    o["hidden"] = {{"from", options.hidden.from}, {"to", options.hidden.to}, {"repeats", options.hidden.repeats},
                   {"trainers", options.hidden.trainers}, {"lr", options.hidden.lr}};
    o["lr"] = {{"lrs", options.lr.lrs}, {"repeats", options.lr.repeats}, {"trainers", options.lr.trainers}};
    o["training"] = ojson::parse(options.training.ToJsonString());
    o["validation_fraction"] = options.validation_fraction;
    o["analytical_cap_mm"] = options.cap_mm;
    o["fit_chamber_offset"] = options.fit_chamber_offset;
    o["figure8"] = {{"waypoints", options.figure8.waypoints},
                    {"half_width_x_mm", Num(options.figure8.half_width_x_mm)},
                    {"half_width_y_mm", Num(options.figure8.half_width_y_mm)},
                    {"centre_mm", {Num(options.figure8.centre_x_mm), Num(options.figure8.centre_y_mm)}},
                    {"workspace_fill", options.figure8.workspace_fill},
                    {"mean_pressure_kpa", Num(options.figure8.mean_pressure_kpa)},
                    {"margin_pct", options.figure8.margin_pct}};
    o["measurements_per_waypoint"] = options.drive.measurements_per_waypoint;
    s.Paragraph("Options (the thread count and output directory are left out: neither changes a result):");
    s.Code(o.dump(2));
    if (const auto* sim = dynamic_cast<const SimRig*>(rig.get()); sim != nullptr) {
      // The simulated actuator in full: every parameter, defaults included.
      const ojson config = ojson::parse(RigConfigToJson(sim->config()));
      s.Paragraph("The simulated rig's parameters (" +
                  (options.rig.config_path.empty() ? std::string("the defaults")
                                                   : "the defaults overridden by `" + options.rig.config_path + "`") +
                  "; hw/README.md):");
      s.Code(config.dump(2));
      report.metrics["rig_config"] = config;
    }
    report.sections.push_back(s);
    report.metrics["options"] = o;
  }

  // metrics.json
  ojson& j = report.metrics;
  j["softik_version"] = kVersion;
  j["git_revision"] = GitRevision();
  j["seed"] = options.seed;
  j["rig"] = rig->Describe();
  j["length_at_rest_mm"] = length_mm;
  j["data_source"] = data_source;
  j["inputs"] = ojson::array();
  for (const auto& in : inputs) j["inputs"].push_back({{"role", in.role}, {"path", in.path}, {"sha256", in.sha256}});
  j["calibration"] = {{"k_per_mpa", cal.parameters.k_per_mpa}, {"k_stderr", Num(cal.k_stderr_per_mpa)},
                      {"l0_mm", cal.parameters.l0_mm}, {"l0_stderr", Num(cal.l0_stderr_mm)},
                      {"mu0_mpa", Num(cal.mu0_mpa)}, {"mu0_stderr", Num(cal.mu0_stderr_mpa)},
                      {"rms_residual_kpa", Num(cal.rms_residual_kpa)}, {"n", cal.n},
                      {"d_mm", cal.parameters.d_mm}, {"cap_mm", cal.parameters.cap_mm},
                      {"rotation_deg", cal.parameters.rotation_deg},
                      {"chamber_area_mm2", cal.parameters.chamber_area_mm2},
                      {"projected_area_mm2", cal.parameters.projected_area_mm2},
                      {"geometry_source", geometry.source},
                      {"d_fitted", offset_fit.has_value()},
                      {"d_fit_rms_tip_error_mm", offset_fit ? Num(offset_fit->rms_tip_error_mm) : ojson()}};
  j["split"] = {{"pairs", pairs.size()}, {"fit", data.fit.size()}, {"validation", data.validation.size()},
                {"test", data.test.size()}};
  j["sweep_hidden"] = {{"runs", hidden_runs.size()}, {"best", hidden_best}};
  j["sweep_lr"] = {{"runs", lr_runs.size()}, {"best", lr_best}};
  j["figure8"] = {{"waypoints", figure8.targets_mm.size()}, {"max_reach_residual_mm", figure8.max_residual_mm},
                  {"half_width_x_mm", figure8.half_width_x_mm}, {"half_width_y_mm", figure8.half_width_y_mm},
                  {"centre_mm", {figure8.centre_x_mm, figure8.centre_y_mm}},
                  {"sized_from_workspace", figure8.sized_from_workspace},
                  {"workspace_half_width_mm", Num(figure8.workspace_half_width_mm)},
                  {"min_pressure_kpa", figure8.min_pressure_kpa.minCoeff()},
                  {"max_pressure_kpa", figure8.max_pressure_kpa.maxCoeff()}, {"checked_on", oracle_name}};
  j["table1"] = ojson::array();
  for (const auto& r : table1) {
    j["table1"].push_back({{"model", r.model}, {"mean_mm", Num(r.position.mean_mm)},
                           {"max_mm", Num(r.position.max_mm)}, {"std_mm", Num(r.position.std_mm)},
                           {"mean_pct_length", Num(r.position.mean_pct_length)},
                           {"mape_pct", Num(r.pressure.mape_pct)}, {"n_zero_excluded", r.pressure.n_zero_excluded},
                           {"max_ape_pct", Num(r.pressure.max_ape_pct)}, {"r2", Num(r.pressure.r2)},
                           {"rmse_kpa", Num(r.pressure.rmse_kpa)}, {"rmse_pct_span", Num(r.pressure.rmse_pct_span)}});
    if (r.true_position) {
      j["table1"].back()["true_mean_mm"] = Num(r.true_position->mean_mm);
      j["table1"].back()["true_max_mm"] = Num(r.true_position->max_mm);
      j["table1"].back()["true_std_mm"] = Num(r.true_position->std_mm);
    }
  }
  j["paper"] = ojson::array();
  for (const auto& v : paper) {
    j["paper"].push_back({{"model", v.model}, {"mean_mm", v.mean_mm}, {"max_mm", v.max_mm},
                          {"mean_pct_length", v.mean_pct_length}, {"mape_pct_below", Num(v.mape_pct_bound)},
                          {"max_ape_pct_below", Num(v.max_ape_pct_bound)}, {"r2", Num(v.r2)}});
  }
  j["bp_ahead_of_analytical"] = bp_ahead;
  j["best_model"] = best_model;
  for (std::size_t m = 0; m < models.size(); ++m) {
    j["best_model_validation_mean_mm"][models[m].name] = Num(validation_mean_mm[m]);
  }
  j["best_file"] = "best.json";
  j["beyond"] = beyond.metrics;
  for (const std::string& format : ReporterFormats()) {
    const auto reporter = MakeReporter(format);
    WriteFileAtomic(staging / reporter->file_name(), reporter->Render(report));
  }
  stage("report");

  result.seconds = SecondsSince(t0);
  ojson timing;
  timing["note"] = "wall times: not covered by the byte-for-byte promise";
  timing["seconds_total"] = result.seconds;
  for (const auto& [name, s] : result.stage_seconds) timing["stages"][name] = s;
  timing["threads"] = ResolveThreads(options.threads);
  timing["beyond"] = beyond.timing;
  WriteFileAtomic(staging / "timing.json", timing.dump(1) + "\n");
  staging.Commit({"report.md", "report.html"});

  result.table1 = table1;
  result.best_model = best_model;
  result.best_path = options.out_dir + "/best.json";
  if (!options.pointer_path.empty()) {
    // The study itself is done; a pointer that cannot be written is a warning.
    try {
      std::error_code ec;
      const fs::path abs = fs::absolute(options.out_dir, ec);
      MakeDirectories(fs::path(options.pointer_path).parent_path().string());
      WriteFileAtomic(options.pointer_path,
                      (ec ? fs::path(options.out_dir) : abs).lexically_normal().string() + "\n");
    } catch (const Error& e) {
      result.pointer_error = e.what();
    }
  }
  return result;
}

}  // namespace softik
