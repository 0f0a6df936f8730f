// RunBeyond's state (studies/beyond.h), private to studies/ and not
// installed: the stages (beyond.cc) fill it in order, the files, the
// figure, the metrics and the report's section (beyond_report.cc) read it.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/metrics.h"
#include "models/bp_model.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "solvers/train_beyond.h"
#include "studies/beyond.h"
#include "studies/closed_loop.h"
#include "studies/report.h"

namespace softik::beyond_internal {

using ojson = nlohmann::ordered_json;

// A finite number, or JSON null.
inline ojson Num(double v) { return std::isfinite(v) ? ojson(v) : ojson(nullptr); }

inline double MeanError(const std::vector<RunRow>& run) {
  if (run.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (const auto& r : run) s += r.error_mm;
  return s / static_cast<double>(run.size());
}

inline std::string Pct(double part, double whole) { return Fixed(100.0 * part / whole, 0) + " %"; }

// RunBeyond's state, filled stage by stage.
struct BeyondRun {
  BeyondRun(const BeyondInputs& inputs, const BeyondOptions& opts)
      : in(inputs),
        options(opts),
        rig(*inputs.rig),
        data(*inputs.data),
        limits(data.limits),
        length_mm(rig.length_at_rest_mm()),
        max_it(opts.closed_loop.max_iterations) {}

  const BeyondInputs& in;
  const BeyondOptions& options;
  Rig& rig;
  const SweepData& data;
  const PressureLimits& limits;
  const double length_mm;
  const int max_it;
  const InverseModel* bp = nullptr;
  BeyondResult r;
  ojson timing, metrics;

  struct ClosedLoopEntry {
    std::string name;
    ClosedLoopRun run;
    double rig_s_per_waypoint = 0.0;
    PressureMetrics pressure;
  };
  std::vector<ClosedLoopEntry> closed;
  std::vector<RunRow> bp_open;

  TrainerOptions bo;
  HysteresisSummary hs;
  std::unique_ptr<HysteresisModel> hyst;
  std::unique_ptr<BpInverseModel> control;
  double hyst_seconds = 0.0, control_seconds = 0.0, open_rig_s = 0.0;
  std::vector<RunRow> hyst_run, control_run;

  EnsembleOptions eo;
  EnsembleSummary es;
  std::unique_ptr<EnsembleModel> ensemble;
  double ensemble_seconds = 0.0;
  std::vector<RunRow> ens_run;
  int flagged_path = 0, flagged_test = 0;
  double path_unc = 0.0;

  // The stages, in order (beyond.cc).
  void ClosedLoop();
  void Hysteresis();
  void Ensemble();
  void GlobalInit();
  // beyond_report.cc: the files, the figure, metrics.json's part and the
  // report's section, from what the stages left.
  void Files();
  void Figure();
  void Metrics();
  void Section();
};

}  // namespace softik::beyond_internal
