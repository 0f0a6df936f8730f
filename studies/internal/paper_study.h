// The state of one `softik study paper` run (studies/study_paper.h), private
// to studies/ and not installed (SoftikTargets.cmake installs a library's
// top-level *.h only). RunPaperStudy (study_paper.cc) runs the stages in
// order, each filling in its part for the stages after it: collect, split,
// calibrate, sweep hidden, sweep lr, the inversion baselines, the figure-8,
// the drives, beyond, the best model, the files, the figures; the report
// (paper_report.cc, paper_metrics.cc) reads it all.
#pragma once

#include <cstddef>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calibration/elongation_fit.h"
#include "calibration/offset_fit.h"
#include "core/dataset.h"
#include "core/types.h"
#include "hw/rig.h"
#include "models/analytical_model.h"
#include "models/inverse_model.h"
#include "models/inversion_model.h"
#include "solvers/recipe.h"
#include "solvers/trainer.h"
#include "studies/analytical_geometry.h"
#include "studies/beyond.h"
#include "studies/figure8.h"
#include "studies/figures.h"
#include "studies/plot.h"
#include "studies/report.h"
#include "studies/study_paper.h"
#include "studies/surrogate_rig.h"
#include "studies/sweep.h"
#include "studies/table1.h"

namespace softik::paper_study {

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

// softik's own models beside the paper's: BP with softik's recipe, the
// history-aware inverse, the ensemble and the spline inversion, all trained
// on the fit rows (the validation rows stay held out for the best model).
struct SoftikModels {
  std::unique_ptr<InverseModel> bp, hysteresis, ensemble, spline;
  RecipeChoice choice;          // the recipe's choice for the BP network
  TrainerOptions options;       // the recipe's options as chosen (the other networks train with them)
  std::string hysteresis_form;  // "play" (the samples carry the sensors' pressures) or "offset"
  double spline_smoothing = 0.0;
};

struct PaperStudy {
  explicit PaperStudy(const PaperStudyOptions& o) : options(o), plotter(PlotterOf(o)) {}
  PaperStudy(const PaperStudy&) = delete;
  PaperStudy& operator=(const PaperStudy&) = delete;

  // The file `rel` of the study in the work directory.
  std::string Work(const std::string& rel) const { return work_dir + "/" + rel; }

  const PaperStudyOptions& options;
  const Plotter plotter;
  std::string gnuplot_version;  // read first: the study fails early without gnuplot
  std::string work_dir;         // DIR/.partial-XXXXXX, moved into DIR at the end

  // Collect: the data, where they come from, and the drive rig.
  // The limits every step works within: --limits, narrowed to what the rigs
  // themselves allow.
  PressureLimits limits;
  std::vector<double> grid_levels;
  std::vector<InputFile> inputs;  // [0] the samples, [1] the elongation run, then the rig's files
  SampleFile samples, elongation;
  std::string samples_name = "data/samples.csv", elongation_name = "data/elongation.csv";
  std::string data_source;
  std::vector<std::string> data_notes;  // CheckStudyData's, one line each
  std::unique_ptr<Rig> rig;  // the drives' rig (a noise stream of its own); offline, `surrogate`
  std::string rig_note;      // with --data and a rig: why its drives stand for the data's actuator
  std::vector<std::string> warnings;

  // Offline (options.offline): the surrogates, each fitted without the rows
  // it scores. `surrogate` (== rig) is fitted to every row and drives the
  // figure-8; `validation_surrogate`, fitted to the fit rows, drives the
  // validation rows that choose best.json; `test_surrogate`, fitted to the
  // training rows, scores the test rows (test_runs). The accuracies are on
  // the rows each left out.
  SurrogateRig* surrogate = nullptr;
  std::unique_ptr<SurrogateRig> validation_surrogate, test_surrogate;
  SurrogateAccuracy validation_accuracy, test_accuracy;
  std::vector<std::vector<RunRow>> test_runs;  // per model (models' order), runs/test/MODEL.csv
  Vec3 data_tip_min_mm = Vec3::Zero(), data_tip_max_mm = Vec3::Zero();  // the samples' tips
  Rig& validation_rig() const { return validation_surrogate ? *validation_surrogate : *rig; }

  // Split: the paper's, validation rows drawn from the training rows.
  Pairs pairs;
  SweepData data;

  // Calibrate: the analytical model (Fig. 9).
  AnalyticalGeometry geometry;
  CalibrationOptions calibration_options;
  CalibrationResult cal;
  std::optional<OffsetFitResult> offset_fit;
  std::unique_ptr<AnalyticalInverseModel> analytical;

  // Sweeps and the choice, on validation rows (Figs. 5, 6).
  TrainCallback train;  // the BP trainer of both sweeps
  std::vector<SweepRunResult> hidden_runs, lr_runs;
  HiddenChoice hidden_choice;
  LrChoice lr_choice;
  const SweepRunResult& chosen() const { return hidden_runs[hidden_choice.run]; }

  // The inversion baselines, and every model of Table 1 in its order.
  TrainerOptions forward_options;
  std::unique_ptr<InversionModel> inversion_bp, inversion_analytical;
  // softik's models (paper_softik.cc), after the paper's in Table 1.
  SoftikModels softik;
  std::vector<ModelEntry> models;

  // The figure-8 and its drives; per model (models' order) the test-row
  // evaluations and the run.
  std::string oracle_name;  // what the figure-8 was checked reachable on
  Figure8 figure8;
  std::vector<std::vector<EvalRow>> evals;
  std::vector<std::vector<RunRow>> runs;
  BeyondResult beyond;

  // The best model: mean position error driven to the validation rows' tips.
  std::vector<double> validation_mean_mm;
  std::size_t best_index = 0;
  const std::string& best_model() const { return models[best_index].name; }

  // Files and figures.
  std::vector<Table1Row> table1;  // from the files written
  std::vector<ModelFigureData> fig_models;
  std::vector<ReportFigure> figures;

 private:
  static PlotterOptions PlotterOf(const PaperStudyOptions& o) {
    PlotterOptions po;
    po.gnuplot = o.gnuplot;
    return po;
  }
};

// paper_softik.cc: trains s.softik and appends its models to s.models.
void TrainSoftikModels(PaperStudy& s);
// The provenance options of a softik model's file ("" for a paper model).
std::string SoftikModelOptionsJson(const PaperStudy& s, const std::string& name);

// paper_report.cc: report.md and report.html (and metrics.json, which the
// reporters write from StudyReport::metrics) into the work directory.
void WriteReport(const PaperStudy& s);
// Table 1's row of `model`; a runtime Error when Table 1 lacks it.
const Table1Row& RowOf(const PaperStudy& s, const std::string& model);
// Whether the BP network's mean position error is below the analytical model's.
bool BpAhead(const PaperStudy& s);

// paper_data_rig.cc, stages of a study on recorded data. NoteDataRig: with a
// rig, s.rig_note (and a warning when the samples' provenance names another
// actuator). MakeOfflineRig: without one, the surrogate fitted to every row
// as s.rig, and the recorded tips' extent. FitSurrogates: the validation and
// test surrogates (offline only). DriveTestRows: the test rows' tips as one
// path per model on the test surrogate (offline only).
void NoteDataRig(PaperStudy& s);
void MakeOfflineRig(PaperStudy& s);
void FitSurrogates(PaperStudy& s);
void DriveTestRows(PaperStudy& s);

// paper_offline.cc: an offline study's report section and metrics.json part.
ReportSection OfflineSection(const PaperStudy& s);
void AddOfflineMetrics(const PaperStudy& s, nlohmann::ordered_json* metrics);
// The test surrogate's own error on the rows it left out, the recorded tips'
// noise taken out: sqrt(RMS^2 - |noise sd|^2), mm. Position errors closer
// than this are not told apart offline.
double OfflineResolutionMm(const PaperStudy& s);

// paper_metrics.cc: the study's JSON. The options that can change a result
// (the report's and metrics.json's "options"); the rest of metrics.json,
// added after "options"; the sweeps' choices (sweeps/*.json, metrics.json).
nlohmann::ordered_json OptionsJson(const PaperStudy& s);
void AddMetrics(const PaperStudy& s, nlohmann::ordered_json* metrics);
nlohmann::ordered_json HiddenBestJson(const PaperStudy& s);
nlohmann::ordered_json LrBestJson(const PaperStudy& s);

}  // namespace softik::paper_study
