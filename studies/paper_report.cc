// The paper study's report: its sections, from the study's state once every
// other stage has run (internal/paper_study.h), rendered as report.md and
// report.html, with metrics.json from paper_metrics.cc.
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/rig_config.h"
#include "hw/sim_rig.h"
#include "solvers/train_beyond.h"
#include "studies/internal/paper_study.h"
#include "studies/provenance.h"

namespace softik::paper_study {
namespace {

using ojson = nlohmann::ordered_json;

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

bool HasTruth(const std::vector<Table1Row>& table1) {
  return !table1.empty() && std::all_of(table1.begin(), table1.end(), [](const Table1Row& r) {
    return r.true_position.has_value();
  });
}

// Table 1 of this study; with the noise-free columns when every row has them,
// and an offline study's test tip columns.
ReportTable Table1Table(const std::vector<Table1Row>& table1, bool truth) {
  const bool test = !table1.empty() && table1.front().test_position.has_value();
  ReportTable t;
  t.header = {"model",    "mean (mm)",   "max (mm)", "std (mm)", "mean (% of length)",
              "MAPE (%)", "max APE (%)", "R^2"};
  if (truth) t.header.insert(t.header.begin() + 4, {"true mean (mm)", "true max (mm)"});
  if (test) t.header.insert(t.header.end(), {"test tip mean (mm)", "test tip max (mm)"});
  for (const auto& r : table1) {
    std::vector<std::string> cells = {r.model,
                                      Fixed(r.position.mean_mm, 2),
                                      Fixed(r.position.max_mm, 2),
                                      Fixed(r.position.std_mm, 2),
                                      Fixed(r.position.mean_pct_length, 2),
                                      Fixed(r.pressure.mape_pct, 2),
                                      Fixed(r.pressure.max_ape_pct, 2),
                                      Fixed(r.pressure.r2, 4)};
    if (truth) {
      cells.insert(cells.begin() + 4,
                   {Fixed(r.true_position->mean_mm, 2), Fixed(r.true_position->max_mm, 2)});
    }
    if (test && r.test_position) {
      cells.insert(cells.end(), {Fixed(r.test_position->mean_mm, 2), Fixed(r.test_position->max_mm, 2)});
    }
    t.rows.push_back(std::move(cells));
  }
  return t;
}

// The paper's Table 1, quoted.
ReportTable PaperTable() {
  ReportTable p;
  p.header = {"model",    "mean (mm)",   "max (mm)", "mean (% of length)",
              "MAPE (%)", "max APE (%)", "R^2"};
  for (const auto& v : PaperTable1()) {
    p.rows.push_back(
        {v.model, Fixed(v.mean_mm, 2), Fixed(v.max_mm, 2), Fixed(v.mean_pct_length, 2),
         std::isfinite(v.mape_pct_bound) ? "< " + Fixed(v.mape_pct_bound, 0) : "n/a",
         std::isfinite(v.max_ape_pct_bound) ? "< " + Fixed(v.max_ape_pct_bound, 0) : "n/a",
         Fixed(v.r2, 4)});
  }
  return p;
}

// When test pressures lie within 5 % of the limits' span of 0 kPa (but not
// at it), a sentence on why MAPE is large there; else "".
std::string NearZeroNote(const PaperStudy& s) {
  double smallest = std::numeric_limits<double>::infinity();
  for (const Vec3& p : s.data.test.pressures_kpa) {
    for (int i = 0; i < 3; ++i) {
      if (p[i] != 0.0) smallest = std::min(smallest, std::abs(p[i]));
    }
  }
  if (!(smallest < 0.05 * s.limits.span_kpa())) return "";
  return " Some test pressures lie close to 0 kPa (the smallest " + FormatDouble(smallest) +
         " kPa), where a percentage error is large for any model: there R^2" +
         std::string(s.surrogate ? " and the test tip columns are" : " is") + " the fairer measure.";
}

ReportSection SummarySection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "Summary";
  if (s.options.offline) {
    sec.Paragraph("**Offline estimates: no rig was driven.** Every model's pressures along a " +
                  std::to_string(s.figure8.targets_mm.size()) + "-waypoint figure-8 were taken through `" +
                  s.rig->Describe() + "`, a forward surrogate fitted to the recorded data (see \"Offline "
                  "estimates\" below); data " + s.data_source + ".");
  } else {
    sec.Paragraph("Every model was driven open loop along a " +
                  std::to_string(s.figure8.targets_mm.size()) + "-waypoint figure-8 on the rig `" +
                  s.rig->Describe() + "`; data " + s.data_source + ".");
  }
  if (!s.rig_note.empty()) sec.Paragraph(s.rig_note);
  if (!s.data_notes.empty()) sec.List(s.data_notes);
  sec.Paragraph(std::string("The BP network (3-") + std::to_string(s.hidden_choice.hidden) +
                "-3, " + s.hidden_choice.trainer +
                " trainer, chosen on validation rows) reached a mean position error of " +
                Fixed(RowOf(s, "bp").position.mean_mm, 2) + " mm against the analytical model's " +
                Fixed(RowOf(s, "analytical").position.mean_mm, 2) + " mm: the BP network is " +
                (BpAhead(s) ? "ahead of the analytical model, as in the paper"
                            : "NOT ahead of the analytical model, unlike the paper") +
                " (5.17 mm against 6.34 mm).");
  {
    std::string driven;
    for (std::size_t m = 0; m < s.models.size(); ++m) {
      driven +=
          (m == 0 ? "" : ", ") + s.models[m].name + " " + Fixed(s.validation_mean_mm[m], 2) + " mm";
    }
    sec.Paragraph(
        "The best model for the rig is " + s.best_model() +
        ", in `best.json` (drive with it by "
        "`softik drive --model best`): chosen by driving every model to the measured tips of the " +
        std::to_string(s.data.validation.size()) +
        " validation rows, held out of every fit, and taking the lowest mean position error (" +
        driven + "); the test rows and the figure-8 play no part in the choice.");
  }
  const bool truth = HasTruth(s.table1);
  sec.Paragraph(
      "Table 1 (this study; `table1.csv`). Position error over the figure-8's waypoints, as the "
      "rig measured it; mean as % of the length at rest, " +
      Fixed(s.rig->length_at_rest_mm(), 1) + " mm. " +
      (!truth ? ""
       : s.surrogate
           ? "True mean and max: the distance of the surrogate's tip without its measurement noise (its play "
             "operators' state included) from each waypoint; the measured error adds that noise to it. "
           : "True mean and max: the distance of the noise-free tip (the simulated rig's state, "
             "hysteresis included, without pressure ripple or camera noise) from each waypoint; "
             "the measured error adds the measurement's noise to it. ") +
      "MAPE, max APE and R^2: pressure prediction on the test rows of the paper's split (" +
      std::to_string(s.data.test.size()) +
      " pairs; MAPE leaves out the pairs whose true pressure is 0 kPa)." + NearZeroNote(s) + " The first four rows are the "
      "paper's models trained as the paper did: the reproduction. The softik rows are what `softik "
      "train` gives by default, on the same fit rows: BP with softik's recipe (" +
      "input decay " + FormatDouble(s.softik.choice.input_decay) + ", " +
      std::to_string(s.softik.choice.iterations) + " iterations, chosen on validation rows drawn from the fit "
      "rows), bp-hysteresis (" +
      (s.softik.hysteresis_form == "play"
           ? "play form: a play-operator model of each valve fitted to the commanded and measured pressures of "
             "the samples in collection order"
           : "offset form: the samples carry no measured pressures") +
      "), an ensemble of " + std::to_string(EnsembleOptions{}.members) +
      (EnsembleOptions{}.bootstrap ? " bootstrap networks" : " networks from different initialisations") +
      " and the spline inversion; every network trains with the recipe's choice.");
  sec.Table(Table1Table(s.table1, truth));
  sec.Paragraph(
      "The paper's values (Ma et al., Table 1 and Fig. 7), quoted for comparison, not computed "
      "here: measured on their physical actuator. The paper's 'standard deviation 0.38' is left "
      "out (NOTES.md erratum 8), and it states MAPE and max APE only as bounds.");
  sec.Table(PaperTable());
  return sec;
}

ReportSection DrivesSection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "The figure-8 and the drives (Figs. 10, 11)";
  sec.Paragraph(
      "A lemniscate of Gerono in the xy projection, x = " + Fixed(s.figure8.centre_x_mm, 2) +
      " + " + Fixed(s.figure8.half_width_x_mm, 2) + " sin t, y = " +
      Fixed(s.figure8.centre_y_mm, 2) + " + " + Fixed(s.figure8.half_width_y_mm, 2) + " sin 2t mm" +
      (s.figure8.sized_from_workspace
           ? " (sized to the workspace: " + FormatDouble(100.0 * s.options.figure8.workspace_fill) +
                 " % of the largest such figure-8, x half width " +
                 Fixed(s.figure8.workspace_half_width_mm, 2) +
                 " mm, that stays inside the safe band at the mean pressure; centred on the tip at "
                 "equal pressures)"
           : std::string()) +
      ", " + std::to_string(s.figure8.targets_mm.size()) +
      " waypoints from t = 0 to 2 pi "
      "(the first and last coincide); z follows the workspace: the tip z of the pressures with "
      "mean " +
      FormatDouble(s.figure8.mean_pressure_kpa) +
      " kPa that reach each (x, y). Every waypoint was checked reachable within the limits " +
      s.limits.ToString() + " kPa on " + s.oracle_name + ": worst residual " +
      Fixed(s.figure8.max_residual_mm, 4) + " mm; the pressures span [" +
      Fixed(s.figure8.min_pressure_kpa.minCoeff(), 1) + ", " +
      Fixed(s.figure8.max_pressure_kpa.maxCoeff(), 1) + "] kPa. Targets: `data/figure8.csv`.");
  sec.Paragraph(
      "Each model's pressures were computed along the path in order (warm starts for the "
      "inversion models), commanded waypoint by waypoint through the rig's limit-checked "
      "interface from vented chambers, and the tip measured " +
      std::to_string(s.options.drive.measurements_per_waypoint) +
      " time(s) per waypoint (averaged). Run files: `runs/MODEL.csv` (DATA.md's run format).");
  ReportTable t;
  t.header = {"model", "ok", "clamped", "unreachable"};
  for (std::size_t m = 0; m < s.models.size(); ++m) {
    int n[3] = {0, 0, 0};
    for (const auto& r : s.runs[m]) ++n[static_cast<int>(r.status)];
    t.rows.push_back(
        {s.models[m].name, std::to_string(n[0]), std::to_string(n[1]), std::to_string(n[2])});
  }
  sec.Table(t);
  for (const auto& fm : s.fig_models) sec.Figure("fig10-" + fm.model);
  sec.Figure("fig11");
  return sec;
}

ReportSection ChoosingSection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "Choosing the network (Figs. 5, 6a, 6b)";
  sec.Paragraph("Rows: the paper's split of the " + std::to_string(s.pairs.size()) +
                " pairs (repetitions averaged): " +
                std::to_string(s.data.fit.size() + s.data.validation.size()) +
                " training pairs, of which " + std::to_string(s.data.validation.size()) +
                " were drawn (seeded) as validation rows and held out; " +
                std::to_string(s.data.fit.size()) + " fit the networks; the " +
                std::to_string(s.data.test.size()) + " test pairs are never used to choose.");
  sec.Paragraph(
      "Hidden sizes " + std::to_string(s.options.hidden.from) + " to " +
      std::to_string(s.options.hidden.to) + ", " + std::to_string(s.options.hidden.repeats) +
      " seeded trainings each with the trainers " + JoinStrings(s.options.hidden.trainers) +
      " (gd at lr = " + FormatDouble(s.options.hidden.lr) + "), " +
      std::to_string(s.options.training.max_iterations) + " iterations at most, goal MSE " +
      FormatDouble(s.options.training.goal_mse) +
      (s.options.training.input_decay > 0.0
           ? ", input-weight decay " + FormatDouble(s.options.training.input_decay)
           : std::string()) +
      ". Chosen: the trainer and size with the highest median validation R^2, " +
      s.hidden_choice.trainer + " 3-" + std::to_string(s.hidden_choice.hidden) +
      "-3 (median validation R^2 " + Fixed(s.hidden_choice.median_validation_r2, 4) +
      "), and its run with the best validation R^2 (run " + std::to_string(s.hidden_choice.run) +
      ", test R^2 " + Fixed(s.chosen().test.r2, 4) + ").");
  sec.Figure("fig5");
  sec.Paragraph("Learning rates " + Join(s.options.lr.lrs) + " for gradient descent at 3-" +
                std::to_string(s.hidden_choice.hidden) +
                "-3; the LM trainer has no learning rate and is drawn "
                "as the reference. Chosen: the lowest mean final validation loss, lr = " +
                FormatDouble(s.lr_choice.lr) + " (validation MSE " +
                Fixed(s.lr_choice.mean_validation_loss, 4) + ").");
  sec.Figure("fig6a");
  sec.Figure("fig6b");
  return sec;
}

ReportSection PressureSection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "Pressure prediction on the test rows (Fig. 7)";
  ReportTable t;
  t.header = {"model", "(row, chamber) pairs", "MAPE (%)",        "left out (T = 0)", "max APE (%)",
              "R^2",   "RMSE (kPa)",           "RMSE (% of span)"};
  for (const auto& r : s.table1) {
    t.rows.push_back({r.model, std::to_string(r.pressure.n_pairs), Fixed(r.pressure.mape_pct, 2),
                      std::to_string(r.pressure.n_zero_excluded), Fixed(r.pressure.max_ape_pct, 2),
                      Fixed(r.pressure.r2, 4), Fixed(r.pressure.rmse_kpa, 2),
                      Fixed(r.pressure.rmse_pct_span, 2)});
  }
  sec.Table(t);
  sec.Paragraph(
      "Per-row predictions: `eval/MODEL.csv`. Note that the paper's split tests chamber-1 levels "
      "that include the top level, outside the training range (NOTES.md erratum 4).");
  sec.Figure("fig7");
  return sec;
}

ReportSection CalibrationSection(const PaperStudy& s) {
  ReportSection sec;
  sec.title = "Calibrating the analytical model (Fig. 9)";
  sec.Paragraph(
      "Eqs. (19)-(21) fitted to the elongation run (" + std::to_string(s.cal.n) +
      " rows) with Ceres, " + ToString(s.calibration_options.loss) +
      " loss: k = " + Fixed(s.cal.parameters.k_per_mpa, 4) + " +- " +
      Fixed(s.cal.k_stderr_per_mpa, 4) + " MPa^-1, l0 = " + Fixed(s.cal.parameters.l0_mm, 3) +
      " +- " + Fixed(s.cal.l0_stderr_mm, 3) + " mm, " +
      (std::isfinite(s.cal.mu0_mpa)
           ? "mu0 = " + Fixed(s.cal.mu0_mpa, 4) + " +- " + Fixed(s.cal.mu0_stderr_mpa, 4) +
                 " MPa (eq. 22)"
           : std::string(
                 "mu0 not derived (eq. 22 needs the chamber areas, unknown for this rig)")) +
      "; RMS residual " + Fixed(s.cal.rms_residual_kpa, 3) +
      " kPa. The paper's fit on its actuator: k = 2.128 MPa^-1, mu0 = 1.197 MPa.");
  sec.Paragraph(
      "Geometry: chamber offset d = " + Fixed(s.cal.parameters.d_mm, 3) + " mm" +
      (s.offset_fit
           ? " (fitted to the " + std::to_string(s.offset_fit->n) +
                 " fit rows' tips: RMS tip error " + Fixed(s.offset_fit->rms_tip_error_mm, 3) +
                 " mm" + (s.offset_fit->at_bound ? ", at the search bound: not identified" : "") +
                 ")"
           : std::string()) +
      (s.cal.parameters.rotation_deg != 0.0
           ? ", the body turned by " + Fixed(s.cal.parameters.rotation_deg, 2) +
                 " deg about its axis (chambers at 90, 210, 330 deg plus that angle" +
                 (s.offset_fit ? ", fitted with d" : "") + ")"
           : std::string()) +
      (std::isfinite(s.cal.mu0_mpa)
           ? ", areas A = " + Fixed(s.cal.parameters.chamber_area_mm2, 2) +
                 " mm^2 and A' = " + Fixed(s.cal.parameters.projected_area_mm2, 2) + " mm^2"
           : std::string()) +
      ", rigid cap " + Fixed(s.cal.parameters.cap_mm, 1) + " mm; from " + s.geometry.source + ".");
  sec.Figure("fig9");
  return sec;
}

ReportSection ReproducibilitySection() {
  ReportSection sec;
  sec.title = "Reproducibility";
  sec.Paragraph(
      "Every file in this directory is regenerated byte for byte by the same command with the "
      "same data and seed, for any --threads: each training is seeded from (seed, run index) and "
      "stored by index. The one exception is `timing.json`, which holds wall times and is "
      "outside that promise; no other file holds a time.");
  sec.List(
      {"`report.md`, `report.html` (self-contained: figures embedded), `table1.csv`, "
       "`metrics.json`",
       "`best.json`: the best model for the rig, chosen on the validation rows' drives (`softik "
       "drive --model best` or `--model DIR`)",
       "`models/`: every model file; `runs/`: the drives; `eval/`: test-row predictions",
       "`sweeps/`: every training of Figs. 5 and 6 (`hidden.json`, `lr.json`, CSV)",
       "`data/`: samples, elongation run, figure-8 targets; `figures/`: the SVG figures (gnuplot)",
       "Table 1 is recomputed from `runs/` and `eval/` alone (studies/table1.h Table1FromFiles)"});
  return sec;
}

// Sets (*metrics)["rig_config"] on the simulated rig.
ReportSection ProvenanceSection(const PaperStudy& s, const ojson& options, ojson* metrics) {
  ReportSection sec;
  sec.title = "Provenance";
  std::vector<std::string> items;
  for (const auto& [name, version] : BuildVersions()) items.push_back(name + " " + version);
  items.push_back(s.gnuplot_version + " (figures, SVG terminal)");
  sec.Paragraph("Built with:");
  sec.List(items);
  sec.Paragraph("Seed " + std::to_string(s.options.seed) +
                " (collection: seed; validation rows: DeriveSeed(seed, 100); "
                "sweeps: DeriveSeed(DeriveSeed(seed, 101 or 102), run); forward network: "
                "DeriveSeed(seed, 103); "
                "the drives' rig noise: DeriveSeed(seed, 200)). Drive rig: `" +
                s.rig->Describe() + "`, length at rest " + Fixed(s.rig->length_at_rest_mm(), 1) +
                " mm.");
  ReportTable t;
  t.header = {"input", "file", "SHA-256"};
  for (const auto& in : s.inputs)
    t.rows.push_back({in.role, "`" + in.path + "`", "`" + in.sha256 + "`"});
  sec.Paragraph("Inputs:");
  sec.Table(t);
  sec.Paragraph(
      "Options (the thread count and output directory are left out: neither changes a result):");
  sec.Code(options.dump(2));
  if (const auto* sim = dynamic_cast<const SimRig*>(s.rig.get()); sim != nullptr) {
    // The simulated actuator in full: every parameter, defaults included.
    const ojson config = ojson::parse(RigConfigToJson(sim->config()));
    sec.Paragraph("The simulated rig's parameters (" +
                  (s.options.rig.config_path.empty()
                       ? std::string("the defaults")
                       : "the defaults overridden by `" + s.options.rig.config_path + "`") +
                  "; hw/README.md):");
    sec.Code(config.dump(2));
    (*metrics)["rig_config"] = config;
  }
  return sec;
}

}  // namespace

const Table1Row& RowOf(const PaperStudy& s, const std::string& name) {
  for (const auto& r : s.table1) {
    if (r.model == name) return r;
  }
  throw RuntimeError("Table 1 lacks " + name);
}

bool BpAhead(const PaperStudy& s) {
  return RowOf(s, "bp").position.mean_mm < RowOf(s, "analytical").position.mean_mm;
}

void WriteReport(const PaperStudy& s) {
  StudyReport report;
  report.title = "softik: the paper's study, reproduced";
  report.figures = s.figures;
  report.table1 = s.table1;
  report.sections.push_back(SummarySection(s));
  if (s.options.offline) report.sections.push_back(OfflineSection(s));
  report.sections.push_back(DrivesSection(s));
  report.sections.push_back(ChoosingSection(s));
  report.sections.push_back(PressureSection(s));
  report.sections.push_back(CalibrationSection(s));
  report.sections.push_back(s.beyond.section);
  report.sections.push_back(ReproducibilitySection());
  const ojson options = OptionsJson(s);
  report.sections.push_back(ProvenanceSection(s, options, &report.metrics));
  report.metrics["options"] = options;
  AddMetrics(s, &report.metrics);
  if (s.options.offline) AddOfflineMetrics(s, &report.metrics);
  for (const std::string& format : ReporterFormats()) {
    const auto reporter = MakeReporter(format);
    WriteFileAtomic(s.Work(reporter->file_name()), reporter->Render(report));
  }
}

}  // namespace softik::paper_study
