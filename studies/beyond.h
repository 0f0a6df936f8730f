// Beyond the paper (issue 8), as a stage of the study: closed-loop driving of
// every Table 1 model, the hysteresis-aware inverse, the ensemble
// with its uncertainty, and global-search initialisation raced against
// multi-start LM. RunBeyond drives and trains; the result carries its Table 1
// rows, files, figure, report section and metrics, all deterministic in the
// data and seed; wall times go to `timing` only (outside the byte-for-byte
// promise).
//
//   BeyondResult b = RunBeyond(inputs, BeyondOptions{});
//   for (auto& [name, text] : b.files) WriteFileAtomic(dir / name, text);
//   report.sections.push_back(b.section);   // refers to figure b.figure.name
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dataset.h"
#include "hw/rig.h"
#include "models/inverse_model.h"
#include "solvers/global_init.h"
#include "solvers/train_beyond.h"
#include "solvers/trainer.h"
#include "studies/bp_training.h"
#include "studies/closed_loop.h"
#include "studies/plot.h"
#include "studies/report.h"
#include "studies/sweep.h"
#include "studies/table1.h"

namespace softik {

struct BeyondOptions {
  ClosedLoopOptions closed_loop;
  EnsembleOptions ensemble;
  HysteresisOptions hysteresis;
  bool init_comparison = true;    // race global-search init against multi-start LM
  int init_lm_restarts = 4;       // multi-start LM's starts per hidden size
  // The search; its budget is set per size (equal operations), capped here.
  GlobalInitOptions global = [] {
    GlobalInitOptions g;
    g.max_evaluations = 200000;
    return g;
  }();
  double r2_tolerance = 1e-3;
  bool IsValid(std::string* error) const;
  // Fewer corrections, members and starts (for --quick and tests).
  void MakeQuick();
};

struct BeyondModel {
  std::string name;                     // Table 1's name: "bp", "analytical", ...
  const InverseModel* model = nullptr;
};

struct BeyondInputs {
  std::vector<BeyondModel> models;      // driven closed-loop, in this order; must include "bp"
  const SampleFile* samples = nullptr;  // the grid in collection order (history for bp-hysteresis)
  const SweepData* data = nullptr;      // fit, validation and test pairs and the limits
  TrainerOptions bp;                    // the plain BP network's training (hidden, solver, seed, ...)
  int hidden_from = 3;                  // the hidden-size sweep's range (init comparison)
  int hidden_to = 13;
  std::vector<Vec3> targets_mm;         // the figure-8
  Rig* rig = nullptr;                   // every drive, in sequence
  std::vector<RunRow> bp_open_loop;     // the study's open-loop BP run (reference); empty: drive it
  int threads = 0;                      // ensemble members in parallel; never changes a result
};

struct BeyondResult {
  // Table 1's extra rows: closed-loop-MODEL for each model, bp-hysteresis, ensemble.
  std::vector<Table1Row> rows;
  std::vector<std::pair<std::string, std::string>> files;  // relative path -> contents
  PlotSpec figure;                      // error against correction iterations ("fig-closed-loop")
  std::string figure_caption;
  ReportSection section;                // refers to figure.name
  nlohmann::ordered_json metrics;       // deterministic
  nlohmann::ordered_json timing;        // wall times
  // The must-show numbers (mean position error along the figure-8, mm).
  double bp_open_loop_mm = 0.0;
  double bp_closed_loop_mm = 0.0;
  double hysteresis_mm = 0.0;
  double hysteresis_control_mm = 0.0;   // plain BP, same rows and options as bp-hysteresis
  double ensemble_mm = 0.0;
  InitComparison init;
};


// Throws an input Error for invalid options or missing inputs; rig and
// training errors propagate.
BeyondResult RunBeyond(const BeyondInputs& inputs, const BeyondOptions& options);

// Excitation run for hysteresis: from vented, a seeded random walk of
// `steps` commands per chamber with step sizes log-uniform in [0.5, 20] % of
// the limits' span (1 to 40 kPa on 0:200) and random signs, kept within [lo, hi] = limits shrunk by margin_pct of the
// span; per command one tip measurement and the sensors' pressures
// (measured_kpa, which train the play form of bp-hysteresis) at the rig's
// clock (t_s). Rows in measurement order, rep 1.
SampleFile CollectExcitation(Rig& rig, int steps, std::uint64_t seed, double margin_pct = 5.0);

}  // namespace softik
