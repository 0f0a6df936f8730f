// Table 1: each model driven along the figure-8 (position error: mean, max,
// standard deviation in mm, mean as % of the length at rest) beside its
// pressure-prediction accuracy on the test rows (MAPE, max APE, R^2, Fig. 7).
// Everything is recomputable from the files a study writes: the run files
// (runs/MODEL.csv) and the test-row evaluations (eval/MODEL.csv).
//
//   Table1Row row = MakeTable1Row("bp", run_rows, length_mm, pressure_metrics);
//   WriteFileAtomic("table1.csv", FormatTable1Csv(rows));
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/metrics.h"

namespace softik {

struct Table1Row {
  std::string model;  // "bp", "analytical", "inversion-bp", "inversion-analytical", ...
  PositionMetrics position;
  PressureMetrics pressure;
  // The same metrics over the noise-free tips, when the rig knew them (the
  // simulated rig: run files with true_x_mm ... true_error_mm).
  std::optional<PositionMetrics> true_position;
  // A study on recorded data without a rig: the test rows' measured tips
  // driven as a path on the offline surrogate fitted without the test rows
  // (runs/test/MODEL.csv), the error of the surrogate's noise-free tip.
  std::optional<PositionMetrics> test_position;
};

Table1Row MakeTable1Row(const std::string& model, const std::vector<RunRow>& run,
                        double length_at_rest_mm, const PressureMetrics& pressure);

// CLI.md's table1.csv: model,mean_mm,max_mm,std_mm,mean_pct_length,mape_pct,
// max_ape_pct,r2 (shortest round-trip numbers; NaN written as "nan"), then,
// when every row has it, true_mean_mm,true_max_mm,true_std_mm, then, when
// every row has it, test_tip_mean_mm,test_tip_max_mm (offline estimates).
std::string FormatTable1Csv(const std::vector<Table1Row>& rows);

// The paper's own Table 1 and Fig. 7 values, quoted for comparison (NaN
// where the paper gives none).
struct PaperValues {
  std::string model;
  double mean_mm, max_mm, mean_pct_length;
  double mape_pct_bound, max_ape_pct_bound;  // the paper states upper bounds: "< 5 %", "< 6 %"
  double r2;
};
const std::vector<PaperValues>& PaperTable1();

// One test row's true and predicted pressures (eval/MODEL.csv).
struct EvalRow {
  Vec3 tip_mm = Vec3::Zero();
  Vec3 true_kpa = Vec3::Zero();
  Prediction predicted;
};
// Columns x_mm,y_mm,z_mm,p1_kpa,p2_kpa,p3_kpa (predicted),status,
// true_p1_kpa,true_p2_kpa,true_p3_kpa: a pressures.csv (DATA.md) with the
// truth beside it; `limits` goes in a comment line for recomputation.
std::string FormatEval(const std::vector<EvalRow>& rows, const PressureLimits& limits,
                       const std::vector<std::string>& comments);
struct EvalFile {
  std::vector<EvalRow> rows;
  PressureLimits limits;
};
EvalFile ReadEval(const std::string& path);
PressureMetrics EvalMetrics(const EvalFile& eval);

// Recomputes Table 1 from DIR/runs/MODEL.csv and DIR/eval/MODEL.csv for each
// of `models`, in that order, and DIR/runs/test/MODEL.csv where it exists;
// the length at rest comes from each run file's comments.
std::vector<Table1Row> Table1FromFiles(const std::string& dir, const std::vector<std::string>& models);

}  // namespace softik
