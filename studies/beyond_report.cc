// RunBeyond's files, figure, metrics and report section
// (studies/internal/beyond_run.h).
#include <string>
#include <vector>

#include "core/csv.h"
#include "models/model_file.h"
#include "studies/drive.h"
#include "studies/internal/beyond_run.h"
#include "studies/plot.h"
#include "studies/table1.h"

namespace softik::beyond_internal {

void BeyondRun::Files() {
  // Files: models, runs, tables.
  {
    Provenance prov;
    prov.seed = bo.seed;
    ojson o = ojson::parse(bo.ToJsonString());
    o["study"] = "paper (beyond)";
    o["rows"] = "fit rows of the paper split, in collection order";
    o["offset_kpa"] = {hs.offset_kpa[0], hs.offset_kpa[1], hs.offset_kpa[2]};
    prov.options_json = o.dump();
    r.files.push_back({"models/bp-hysteresis.json", FormatModel(*hyst, prov)});
    o = ojson::parse(bo.ToJsonString());
    o["study"] = "paper (beyond)";
    o["members"] = eo.members;
    o["bootstrap"] = eo.bootstrap;
    prov.options_json = o.dump();
    r.files.push_back({"models/ensemble.json", FormatModel(*ensemble, prov)});
    r.files.push_back({"runs/bp-hysteresis.csv", FormatRun(hyst_run, DriveComments(*hyst, rig))});
    r.files.push_back(
        {"runs/bp-control.csv", FormatRun(control_run, DriveComments(*control, rig))});
    r.files.push_back({"runs/ensemble.csv", FormatRun(ens_run, DriveComments(*ensemble, rig))});
    std::vector<Target> targets(in.targets_mm.size());
    for (std::size_t i = 0; i < targets.size(); ++i) targets[i].tip_mm = in.targets_mm[i];
    r.files.push_back({"beyond/ensemble-figure8.csv",
                       FormatEnsemblePredictions(*ensemble, targets, {"the figure-8's targets"})});
    r.files.push_back({"beyond/table1.csv", FormatTable1Csv(r.rows)});
    CsvWriter curve({"iteration", "model", "mean_error_mm"});
    for (const auto& e : closed) {
      const std::vector<double> c = e.run.MeanErrorByIteration(max_it);
      for (std::size_t k = 0; k < c.size(); ++k) {
        curve.Add(static_cast<long>(k)).Add(e.name).Add(c[k]);
        curve.EndRow();
      }
    }
    r.files.push_back({"beyond/closed-loop-curve.csv", curve.str()});
    if (options.init_comparison) {
      CsvWriter ic({"method", "hidden", "validation_r2", "train_mse", "lm_iterations",
                    "evaluations", "operations", "cumulative_operations"});
      for (int pass = 0; pass < 2; ++pass) {
        for (const auto& e : pass == 0 ? r.init.multistart : r.init.global) {
          ic.Add(pass == 0 ? "multistart-lm" : std::string("global-") + options.global.algorithm);
          ic.Add(e.hidden).Add(e.validation_r2).Add(e.train_mse).Add(e.lm_iterations);
          ic.Add(e.evaluations).Add(e.operations).Add(e.cumulative_operations);
          ic.EndRow();
        }
      }
      r.files.push_back({"beyond/init-comparison.csv", ic.str()});
    }
  }
}

void BeyondRun::Figure() {
  // The figure: mean error against correction iterations.
  {
    PlotSpec spec;
    spec.name = "fig-closed-loop";
    std::string plot = "plot ";
    for (std::size_t m = 0; m < closed.size(); ++m) {
      const std::vector<double> c = closed[m].run.MeanErrorByIteration(max_it);
      std::string text = "# iteration mean_error_mm\n";
      for (std::size_t k = 0; k < c.size(); ++k) {
        text += std::to_string(k) + " " + FormatDouble(c[k]) + "\n";
      }
      const std::string file = "cl_" + std::to_string(m) + ".dat";
      spec.data.push_back({file, text});
      static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c",
                                       "#9467bd", "#ff7f0e", "#8c564b"};
      if (m > 0) plot += ", \\\n     ";
      plot += GnuplotQuote(file) + " using 1:2 with linespoints pt 7 ps 0.7 lw 1.5 lc rgb '" +
              kColours[m % 6] + "' title " + GnuplotQuote(closed[m].name);
    }
    spec.script =
        "set grid lc rgb '#dddddd'\nset border lc rgb '#444444'\nset key box opaque\n"
        "set title 'Closed-loop correction: mean error along the figure-8'\n"
        "set xlabel 'corrections per waypoint'\nset ylabel 'mean distance from target to tip "
        "(mm)'\n"
        "set xtics 1\nset yrange [0:*]\nset key top right\n" +
        plot + "\n";
    r.figure = spec;
    r.figure_caption =
        "Beyond the paper: mean position error over the figure-8's waypoints after k "
        "closed-loop corrections, every model (k = 0: the open-loop command; a waypoint "
        "within tolerance stops early and keeps its error).";
  }
}

void BeyondRun::Metrics() {
  // Metrics (deterministic).
  {
    ojson cl = ojson::object();
    for (const auto& e : closed) {
      cl[e.name] = {{"mean_mm", Num(MeanError(e.run.Rows()))},
                    {"mean_before_mm", Num(e.run.MeanErrorByIteration(max_it).front())},
                    {"mean_iterations", Num(e.run.MeanIterations())},
                    {"mean_commands", Num(e.run.MeanCommands())},
                    {"rig_s_per_waypoint", Num(e.rig_s_per_waypoint)}};
    }
    metrics["closed_loop"] = cl;
    metrics["bp_open_loop_mm"] = Num(r.bp_open_loop_mm);
    metrics["bp_closed_loop_mm"] = Num(r.bp_closed_loop_mm);
    metrics["closed_loop_halves_bp"] = r.bp_closed_loop_mm <= 0.5 * r.bp_open_loop_mm;
    metrics["open_loop_rig_s_per_waypoint"] = Num(open_rig_s);
    metrics["hysteresis"] = {{"mean_mm", Num(r.hysteresis_mm)},
                             {"control_mean_mm", Num(r.hysteresis_control_mm)},
                             {"beats_bp", r.hysteresis_mm < r.bp_open_loop_mm},
                             {"beats_control", r.hysteresis_mm < r.hysteresis_control_mm},
                             {"offset_kpa", {hs.offset_kpa[0], hs.offset_kpa[1], hs.offset_kpa[2]}},
                             {"delta_kpa", hs.delta_kpa},
                             {"rows", hs.rows},
                             {"residual_rms_kpa", Num(hs.residual_rms_kpa)},
                             {"without_offset_rms_kpa", Num(hs.plain_rms_kpa)}};
    metrics["ensemble"] = {{"mean_mm", Num(r.ensemble_mm)},
                           {"members", es.members},
                           {"flag_threshold_kpa", Num(es.flag_threshold_kpa)},
                           {"figure8_mean_uncertainty_kpa", Num(path_unc)},
                           {"figure8_flagged", flagged_path},
                           {"test_flagged", flagged_test},
                           {"test_rows", static_cast<int>(data.test.size())}};
    if (options.init_comparison) {
      metrics["init_comparison"] = {
          {"algorithm", options.global.algorithm},
          {"budget", "equal modelled operations per hidden size"},
          {"best_r2", Num(r.init.best_r2)},
          {"multistart_best_r2", Num(r.init.multistart_best_r2)},
          {"global_best_r2", Num(r.init.global_best_r2)},
          {"multistart_operations_to_target", Num(r.init.multistart_operations_to_target)},
          {"global_operations_to_target", Num(r.init.global_operations_to_target)},
          {"global_no_later_in_operations", r.init.global_no_later_operations}};
      timing["init_comparison"] = {
          {"multistart_seconds_to_target", Num(r.init.multistart_seconds_to_target)},
          {"global_seconds_to_target", Num(r.init.global_seconds_to_target)},
          {"global_no_later_in_wall_time", r.init.global_no_later},
          {"multistart_total_seconds",
           Num(r.init.multistart.empty() ? 0.0 : r.init.multistart.back().cumulative_seconds)},
          {"global_total_seconds",
           Num(r.init.global.empty() ? 0.0 : r.init.global.back().cumulative_seconds)}};
    }
  }
  timing["training"] = {{"bp_hysteresis_seconds", hyst_seconds},
                        {"bp_control_seconds", control_seconds},
                        {"ensemble_seconds", ensemble_seconds}};
  r.metrics = metrics;
  r.timing = timing;
}

void BeyondRun::Section() {
  // The report's section: what each extension buys and at what cost.
  {
    ReportSection s;
    s.title = "Beyond the paper: feedback, hysteresis, global search, ensembles";
    const ClosedLoopEntry* cbp = nullptr;
    for (const auto& e : closed) {
      if (e.name == "bp") cbp = &e;
    }
    const bool halves = r.bp_closed_loop_mm <= 0.5 * r.bp_open_loop_mm;
    std::string p =
        "Closed-loop correction (`softik drive --closed-loop`) measures the tip after each "
        "command and "
        "corrects the pressures by a damped, step-limited Gauss-Newton step on the model's own "
        "Jacobian "
        "(at most " +
        std::to_string(max_it) + " corrections per waypoint, tolerance " +
        Fixed(options.closed_loop.tolerance_mm, 2) +
        " mm, every command within the limits). It took the BP "
        "network's mean error along the figure-8 from " +
        Fixed(r.bp_open_loop_mm, 2) + " mm open loop to " + Fixed(r.bp_closed_loop_mm, 2) +
        " mm (" + Pct(r.bp_closed_loop_mm, r.bp_open_loop_mm) + " of it): it " +
        (halves ? "does" : "does NOT") + " at least halve the error. The cost is " +
        Fixed(cbp->run.MeanCommands(), 2) + " commands per waypoint instead of 1, " +
        Fixed(cbp->rig_s_per_waypoint, 2) + " s of rig time per waypoint against " +
        Fixed(open_rig_s, 2) + " s open loop. ";
    p += "The hysteresis-aware inverse (`bp-hysteresis`: the BP network plus a learnt offset of "
         "(" +
         Fixed(hs.offset_kpa[0], 2) + ", " + Fixed(hs.offset_kpa[1], 2) + ", " +
         Fixed(hs.offset_kpa[2], 2) +
         ") kPa in the direction of motion from the previous command, fitted on the " +
         std::to_string(hs.rows) +
         " fit rows in collection order) drove the figure-8 open loop at " +
         Fixed(r.hysteresis_mm, 2) +
         " mm: " + (r.hysteresis_mm < r.bp_open_loop_mm ? "better" : "NOT better") +
         " than the plain BP network's " + Fixed(r.bp_open_loop_mm, 2) + " mm, and " +
         (r.hysteresis_mm < r.hysteresis_control_mm ? "better" : "NOT better") +
         " than a plain BP network trained on the same rows with the same options (" +
         Fixed(r.hysteresis_control_mm, 2) + " mm); its training costs " +
         std::to_string(options.hysteresis.alternations) +
         " network fits instead of 1, and nothing at "
         "run time. ";
    p += "The ensemble of " + std::to_string(es.members) + (eo.bootstrap ? " bootstrap" : "") +
         " BP networks drove at " + Fixed(r.ensemble_mm, 2) + " mm (" + std::to_string(es.members) +
         " trainings); its spread flags " + std::to_string(flagged_path) + " of " +
         std::to_string(in.targets_mm.size()) + " figure-8 waypoints and " +
         std::to_string(flagged_test) + " of " + std::to_string(data.test.size()) +
         " test tips as beyond the largest spread on its training tips (" +
         Fixed(es.flag_threshold_kpa, 2) + " kPa; mean spread on the path " + Fixed(path_unc, 2) +
         " kPa). ";
    if (options.init_comparison) {
      const bool no_later = r.init.global_no_later_operations;
      p += "Global-search initialisation (NLopt " + options.global.algorithm +
           ", then LM) against multi-start LM (" + std::to_string(options.init_lm_restarts) +
           " starts) over hidden sizes " + std::to_string(in.hidden_from) + " to " +
           std::to_string(in.hidden_to) +
           " at equal modelled operations per size: best validation R^2 " +
           Fixed(r.init.global_best_r2, 4) + " against " + Fixed(r.init.multistart_best_r2, 4) +
           "; it " + (no_later ? "reached" : "did NOT reach") + " the sweep's best R^2 (within " +
           FormatDouble(options.r2_tolerance) + ") no later than multi-start LM in operations (" +
           Fixed(r.init.global_operations_to_target / 1e9, 3) + " against " +
           Fixed(r.init.multistart_operations_to_target / 1e9, 3) +
           " Gflop modelled). The wall-time race is in `timing.json` (`beyond.init_comparison`), "
           "outside the byte-for-byte promise.";
    }
    s.Paragraph(p);
    ReportTable t;
    t.header = {"model",    "mean (mm)",   "max (mm)", "std (mm)", "mean (% of length)",
                "MAPE (%)", "max APE (%)", "R^2"};
    for (const auto& row : r.rows) {
      t.rows.push_back({row.model, Fixed(row.position.mean_mm, 2), Fixed(row.position.max_mm, 2),
                        Fixed(row.position.std_mm, 2), Fixed(row.position.mean_pct_length, 2),
                        Fixed(row.pressure.mape_pct, 2), Fixed(row.pressure.max_ape_pct, 2),
                        Fixed(row.pressure.r2, 4)});
    }
    s.Paragraph(
        "Table 1, beyond the paper (`beyond/table1.csv`): the same columns; closed-loop rows "
        "keep their model's pressure accuracy on the test rows (the correction changes only "
        "what is commanded). Runs: `runs/closed-loop-MODEL.csv` (with iterations, commands and "
        "the error before correction per waypoint), `runs/bp-hysteresis.csv`, "
        "`runs/ensemble.csv`; the ensemble's uncertainty along the path: "
        "`beyond/ensemble-figure8.csv`.");
    s.Table(t);
    s.Figure(r.figure.name);
    r.section = s;
  }
}

}  // namespace softik::beyond_internal
