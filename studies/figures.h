// The paper's figures as gnuplot plots (studies/plot.h): each Make* function
// turns a study's results into a PlotSpec (script and data files); Plotter
// renders it to SVG. Pure functions of their inputs, so figures are
// byte-reproducible.
//
//   std::string svg = Plotter().Render(MakeFig11(drives));
#pragma once

#include <string>
#include <vector>

#include "core/dataset.h"
#include "studies/plot.h"
#include "studies/sweep.h"
#include "studies/table1.h"

namespace softik {

// Fig. 5: box plots of test R^2 per hidden size and trainer (box: quartiles,
// whiskers: min and max, line: median, point: mean).
PlotSpec MakeFig5(const std::vector<SweepRunResult>& hidden_sweep);
// Fig. 6a: training loss every 10 iterations for each learning rate (gd)
// and the LM reference, log scale.
PlotSpec MakeFig6a(const std::vector<SweepRunResult>& lr_sweep);
// Fig. 6b: the chosen run's training loss every 10 iterations, with the goal.
PlotSpec MakeFig6b(const SweepRunResult& chosen, double goal_mse);

// One model's driven path and its test-row predictions.
struct ModelFigureData {
  std::string model;           // "bp", "analytical", ...
  std::vector<RunRow> run;     // the figure-8 drive
  std::vector<EvalRow> eval;   // test rows: true and predicted pressures
};
// Fig. 7: predicted against true pressures on the test rows, one panel per model.
PlotSpec MakeFig7(const std::vector<ModelFigureData>& models, const PressureLimits& limits);
// Fig. 9: elongation data (length against pressure) and the fitted curve.
PlotSpec MakeFig9(const std::vector<double>& data_pressure_kpa,
                  const std::vector<double>& data_length_mm,
                  const std::vector<double>& curve_pressure_kpa,
                  const std::vector<double>& curve_length_mm, const std::string& fit_label);
// Fig. 10 for one model: commanded pressures per waypoint, and target and
// reached paths in top (x-y) and side (x-z) views.
PlotSpec MakeFig10(const ModelFigureData& model);
// Fig. 11: position error per waypoint, every model.
PlotSpec MakeFig11(const std::vector<ModelFigureData>& models);

// Iteration number of loss_history[k] for a run of `iterations` iterations
// (0, 10, 20, ..., and the last iteration for the final entry).
std::vector<int> LossIterations(std::size_t history_size, int iterations);

}  // namespace softik
