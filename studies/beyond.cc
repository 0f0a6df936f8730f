#include "studies/beyond.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "core/csv.h"
#include "core/error.h"
#include "core/metrics.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "models/model_file.h"
#include "solvers/train_bp.h"
#include "studies/drive.h"
#include "studies/internal/beyond_run.h"

namespace softik {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}



PressureMetrics TestMetrics(const InverseModel& model, const SweepData& data) {
  const std::vector<Prediction> p = model.PredictBatch(data.test.tips_mm);
  std::vector<Vec3> predicted;
  predicted.reserve(p.size());
  for (const auto& x : p) predicted.push_back(x.pressures_kpa);
  return ComputePressureMetrics(predicted, data.test.pressures_kpa, data.limits);
}

// The rows of `samples` whose commanded pressures are among `fit`'s pairs,
// each with its history over the whole sequence (vented at each new pass).
std::vector<HistorySample> FitRowsWithHistory(const SampleFile& samples, const Pairs& fit,
                                              const PressureLimits& limits) {
  std::set<std::array<double, 3>> keep;
  for (const Vec3& p : fit.pressures_kpa) keep.insert({p[0], p[1], p[2]});
  const std::vector<HistorySample> all = WithHistory(samples, limits);
  std::vector<HistorySample> out;
  for (const HistorySample& h : all) {
    if (keep.count({h.commanded_kpa[0], h.commanded_kpa[1], h.commanded_kpa[2]}) != 0) {
      out.push_back(h);
    }
  }
  return out;
}


}  // namespace

bool BeyondOptions::IsValid(std::string* error) const {
  if (!closed_loop.IsValid(error) || !ensemble.IsValid(error) || !hysteresis.IsValid(error) ||
      !global.IsValid(error)) {
    return false;
  }
  if (init_lm_restarts < 2 || init_lm_restarts > 1000) {
    *error = "beyond: init comparison restarts must be in [2, 1000]";
    return false;
  }
  if (!(r2_tolerance >= 0.0) || !std::isfinite(r2_tolerance)) {
    *error = "beyond: R^2 tolerance must be a finite number >= 0";
    return false;
  }
  return true;
}

void BeyondOptions::MakeQuick() {
  closed_loop.max_iterations = 3;
  ensemble.members = 3;
  init_lm_restarts = 2;
}

SampleFile CollectExcitation(Rig& rig, int steps, std::uint64_t seed, double margin_pct) {
  if (steps < 1 || steps > 1000000) throw InputError("excitation: steps must be in [1, 1000000]");
  if (!(margin_pct >= 0.0 && margin_pct < 50.0)) {
    throw InputError("excitation: margin must be in [0, 50) %");
  }
  const PressureLimits& limits = rig.limits();
  const double lo = limits.min_kpa + margin_pct / 100.0 * limits.span_kpa();
  const double hi = limits.max_kpa - margin_pct / 100.0 * limits.span_kpa();
  std::mt19937_64 rng(seed);  // output sequence fixed by the standard
  const auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  SampleFile file;
  file.comments.push_back("excitation steps=" + std::to_string(steps) + " seed=" +
                          std::to_string(seed) + " rig " + rig.Describe());
  rig.Vent();
  Vec3 p = Vec3::Constant(std::clamp(limits.safe_kpa(), lo, hi));
  for (int n = 0; n < steps; ++n) {
    for (int i = 0; i < 3; ++i) {
      // 0.5 .. 20 % of the span, log-uniform.
      const double size = 0.005 * limits.span_kpa() * std::exp(uniform() * std::log(40.0));
      double next = p[i] + (uniform() < 0.5 ? -size : size);
      if (next > hi || next < lo) next = p[i] - (next - p[i]);  // reflect at the band
      p[i] = std::clamp(next, lo, hi);
    }
    const Vec3 command = limits.Clamp(p);
    rig.SetPressures(command);
    SampleRow row;
    row.pressures_kpa = command;
    row.tip_mm = rig.MeasureTip();
    row.measured_kpa = rig.ReadPressures();
    row.rep = 1;
    row.t_s = rig.ElapsedSeconds();
    file.rows.push_back(row);
  }
  rig.Vent();
  return file;
}

namespace beyond_internal {

// 1. Closed-loop driving of every model, and the open-loop reference.
void BeyondRun::ClosedLoop() {
  for (const auto& m : in.models) {
    ClosedLoopEntry e;
    e.name = m.name;
    const double t0 = rig.ElapsedSeconds();
    e.run = DriveClosedLoop(*m.model, rig, in.targets_mm, options.closed_loop);
    e.rig_s_per_waypoint = (rig.ElapsedSeconds() - t0) / static_cast<double>(in.targets_mm.size());
    e.pressure = TestMetrics(*m.model, data);
    r.rows.push_back(MakeTable1Row("closed-loop-" + m.name, e.run.Rows(), length_mm, e.pressure));
    std::vector<std::string> comments = DriveComments(*m.model, rig);
    comments.push_back("closed loop: max_iterations=" + std::to_string(max_it) +
                       " tolerance_mm=" + FormatDouble(options.closed_loop.tolerance_mm) +
                       "; targets data/figure8.csv");
    r.files.push_back(
        {"runs/closed-loop-" + m.name + ".csv", FormatClosedLoopRun(e.run, comments)});
    timing["closed_loop"][m.name] = {
        {"seconds", e.run.seconds},
        {"seconds_per_waypoint", e.run.seconds / static_cast<double>(in.targets_mm.size())}};
    closed.push_back(std::move(e));
  }

  // Open-loop reference: the study's BP run, or one driven here.
  bp_open = in.bp_open_loop;
  if (bp_open.empty()) bp_open = Drive(*bp, rig, in.targets_mm, DriveOptions{});
  r.bp_open_loop_mm = MeanError(bp_open);
  for (const auto& e : closed) {
    if (e.name == "bp") r.bp_closed_loop_mm = MeanError(e.run.Rows());
  }
}

void BeyondRun::Hysteresis() {
  // 2. The hysteresis-aware inverse on the fit rows in collection order, and
  // a plain BP network with the same rows and options as its control.
  const std::vector<HistorySample> hrows = FitRowsWithHistory(*in.samples, data.fit, limits);
  if (hrows.empty()) throw InputError("beyond: no sample rows match the fit pairs");
  bo = in.bp;
  bo.num_threads = 1;
  auto t_h = Clock::now();
  hyst = TrainHysteresisModel(hrows, options.hysteresis, bo, limits, &hs);
  hyst_seconds = SecondsSince(t_h);
  Pairs control_rows;
  for (const auto& h : hrows) {
    control_rows.pressures_kpa.push_back(h.commanded_kpa);
    control_rows.tips_mm.push_back(h.tip_mm);
    control_rows.repetitions.push_back(1);
  }
  auto t_c = Clock::now();
  TrainingSummary control_summary;
  control = TrainBpInverse(control_rows, bo, limits, &control_summary);
  control_seconds = SecondsSince(t_c);
  const double t_open = rig.ElapsedSeconds();
  hyst_run = Drive(*hyst, rig, in.targets_mm, DriveOptions{});
  open_rig_s = (rig.ElapsedSeconds() - t_open) / static_cast<double>(in.targets_mm.size());
  control_run = Drive(*control, rig, in.targets_mm, DriveOptions{});
  r.hysteresis_mm = MeanError(hyst_run);
  r.hysteresis_control_mm = MeanError(control_run);
  r.rows.push_back(MakeTable1Row("bp-hysteresis", hyst_run, length_mm, TestMetrics(*hyst, data)));
}

void BeyondRun::Ensemble() {
  // 3. The ensemble on the fit pairs.
  eo = options.ensemble;
  eo.num_threads = in.threads;
  auto t_e = Clock::now();
  ensemble = TrainEnsemble(data.fit, eo, bo, limits, &es);
  ensemble_seconds = SecondsSince(t_e);
  ens_run = Drive(*ensemble, rig, in.targets_mm, DriveOptions{});
  r.ensemble_mm = MeanError(ens_run);
  r.rows.push_back(MakeTable1Row("ensemble", ens_run, length_mm, TestMetrics(*ensemble, data)));
  for (const Vec3& t : in.targets_mm) {
    const EnsemblePrediction u = ensemble->PredictWithUncertainty(t);
    flagged_path += u.high_uncertainty;
    path_unc += u.uncertainty_kpa.maxCoeff();
  }
  path_unc /= static_cast<double>(in.targets_mm.size());
  for (const Vec3& t : data.test.tips_mm)
    flagged_test += ensemble->PredictWithUncertainty(t).high_uncertainty;
}

void BeyondRun::GlobalInit() {
  // 4. Global-search initialisation against multi-start LM, equal modelled operations.
  if (options.init_comparison) {
    InitComparisonOptions io;
    io.from = in.hidden_from;
    io.to = in.hidden_to;
    io.lm_restarts = options.init_lm_restarts;
    io.budget = InitBudget::kEqualOperations;
    io.global = options.global;
    io.lm = bo;
    io.lm.solver = TrainerKind::kLevenbergMarquardt;
    io.r2_tolerance = options.r2_tolerance;
    r.init = CompareInitialisation(data.fit, data.validation, io, limits);
  }
}

}  // namespace beyond_internal

using beyond_internal::BeyondRun;

BeyondResult RunBeyond(const BeyondInputs& in, const BeyondOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (in.rig == nullptr || in.samples == nullptr || in.data == nullptr) {
    throw InputError("beyond: rig, samples and sweep data are required");
  }
  if (in.targets_mm.empty()) throw InputError("beyond: no targets");
  const InverseModel* bp = nullptr;
  for (const auto& m : in.models) {
    if (m.model == nullptr) throw InputError("beyond: model '" + m.name + "' is missing");
    if (m.name == "bp") bp = m.model;
  }
  if (bp == nullptr) throw InputError("beyond: the models must include 'bp'");
  BeyondRun w(in, options);
  w.bp = bp;
  w.ClosedLoop();
  w.Hysteresis();
  w.Ensemble();
  w.GlobalInit();
  w.Files();
  w.Figure();
  w.Metrics();
  w.Section();
  return std::move(w.r);
}

}  // namespace softik
