#include "studies/closed_loop.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/csv.h"
#include "core/error.h"

namespace softik {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Vec3 MeasureMean(Rig& rig, int n) {
  Vec3 sum = Vec3::Zero();
  for (int m = 0; m < n; ++m) sum += rig.MeasureTip();
  return sum / n;
}

// d tip / d p from d p / d tip: the pseudo-inverse, so a model whose answer
// is clipped in one direction (a zero column) still gives a usable map.
Mat3 ForwardFromInverse(const Mat3& dp_dtip) {
  Eigen::JacobiSVD<Mat3> svd(dp_dtip, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vec3 s = svd.singularValues();
  Vec3 inv = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    if (s[i] > 1e-9 * std::max(1.0, s[0])) inv[i] = 1.0 / s[i];
  }
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

bool ClosedLoopOptions::IsValid(std::string* error) const {
  if (max_iterations < 0 || max_iterations > 1000) {
    *error = "closed loop: max iterations must be in [0, 1000] (got " +
             std::to_string(max_iterations) + ")";
    return false;
  }
  if (!(tolerance_mm >= 0.0) || !std::isfinite(tolerance_mm)) {
    *error = "closed loop: tolerance must be a finite number >= 0 mm";
    return false;
  }
  if (!(damping >= 0.0) || !std::isfinite(damping)) {
    *error = "closed loop: damping must be a finite number >= 0";
    return false;
  }
  if (!(max_step_kpa >= 0.0) || !std::isfinite(max_step_kpa)) {
    *error = "closed loop: max step must be a finite number >= 0 kPa (0: an eighth of the span)";
    return false;
  }
  if (!(jacobian_step_mm > 0.0) || !std::isfinite(jacobian_step_mm)) {
    *error = "closed loop: Jacobian step must be a finite number > 0 mm";
    return false;
  }
  if (measurements_per_iteration < 1 || measurements_per_iteration > 1000) {
    *error = "closed loop: measurements per iteration must be in [1, 1000]";
    return false;
  }
  if (!(broyden_min_step_fraction >= 0.0) || !(broyden_min_step_fraction <= 1.0)) {
    *error = "closed loop: Broyden minimum step must be a fraction of the span in [0, 1]";
    return false;
  }
  return true;
}

std::vector<double> ClosedLoopRun::MeanErrorByIteration(int max_iterations) const {
  std::vector<double> mean(static_cast<std::size_t>(std::max(0, max_iterations)) + 1, 0.0);
  if (waypoints.empty()) return mean;
  for (const ClosedLoopWaypoint& w : waypoints) {
    const std::size_t last = w.error_history_mm.empty() ? 0 : w.error_history_mm.size() - 1;
    for (std::size_t k = 0; k < mean.size(); ++k) {
      // From its last correction on, a waypoint rests at its final error.
      mean[k] += k < last ? w.error_history_mm[k] : w.row.error_mm;
    }
  }
  for (double& m : mean) m /= static_cast<double>(waypoints.size());
  return mean;
}

std::vector<RunRow> ClosedLoopRun::Rows() const {
  std::vector<RunRow> rows;
  rows.reserve(waypoints.size());
  for (const auto& w : waypoints) rows.push_back(w.row);
  return rows;
}

double ClosedLoopRun::MeanIterations() const {
  if (waypoints.empty()) return 0.0;
  double s = 0.0;
  for (const auto& w : waypoints) s += w.iterations;
  return s / static_cast<double>(waypoints.size());
}

double ClosedLoopRun::MeanCommands() const {
  if (waypoints.empty()) return 0.0;
  double s = 0.0;
  for (const auto& w : waypoints) s += w.commands;
  return s / static_cast<double>(waypoints.size());
}

Mat3 InverseJacobian(const InverseModel& model, const Vec3& tip_mm, double step_mm) {
  if (const std::optional<Mat3> analytic = model.Jacobian(tip_mm)) return *analytic;
  Mat3 j;
  for (int c = 0; c < 3; ++c) {
    Vec3 plus = tip_mm, minus = tip_mm;
    plus[c] += step_mm;
    minus[c] -= step_mm;
    j.col(c) = (model.Predict(plus).pressures_kpa - model.Predict(minus).pressures_kpa) /
               (2.0 * step_mm);
  }
  return j;
}

Vec3 CorrectionStep(const Mat3& j_mm_per_kpa, const Vec3& error_mm, const Vec3& p_kpa,
                    const PressureLimits& limits, double damping, double max_step_kpa) {
  const Mat3 jtj = j_mm_per_kpa.transpose() * j_mm_per_kpa;
  const double lambda2 = damping * std::max(jtj.trace() / 3.0, 1e-12);
  Vec3 dp = Vec3::Zero();
  bool held[3] = {false, false, false};
  // Active set: hold a chamber at its limit when the step would leave the
  // box, and re-solve for the others; at most three passes.
  for (int pass = 0; pass < 3; ++pass) {
    Vec3 rhs = error_mm;
    int free_idx[3];
    int n_free = 0;
    for (int i = 0; i < 3; ++i) {
      if (held[i]) {
        rhs -= j_mm_per_kpa.col(i) * dp[i];
      } else {
        free_idx[n_free++] = i;
      }
    }
    if (n_free == 0) break;
    Eigen::MatrixXd jf(3, n_free);
    for (int k = 0; k < n_free; ++k) jf.col(k) = j_mm_per_kpa.col(free_idx[k]);
    Eigen::MatrixXd a = jf.transpose() * jf;
    a.diagonal().array() += lambda2;
    const Eigen::VectorXd x = a.ldlt().solve(jf.transpose() * rhs);
    bool changed = false;
    for (int k = 0; k < n_free; ++k) {
      const int i = free_idx[k];
      dp[i] = std::isfinite(x[k]) ? x[k] : 0.0;
      if (p_kpa[i] + dp[i] > limits.max_kpa) {
        dp[i] = limits.max_kpa - p_kpa[i];
        held[i] = true;
        changed = true;
      } else if (p_kpa[i] + dp[i] < limits.min_kpa) {
        dp[i] = limits.min_kpa - p_kpa[i];
        held[i] = true;
        changed = true;
      }
    }
    if (!changed) break;
  }
  const double largest = dp.cwiseAbs().maxCoeff();
  if (largest > max_step_kpa) dp *= max_step_kpa / largest;
  return dp;
}

ClosedLoopRun DriveClosedLoop(const InverseModel& model, Rig& rig,
                              const std::vector<Vec3>& targets_mm,
                              const ClosedLoopOptions& options, const ForwardModel* forward,
                              Progress* progress) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (targets_mm.empty()) throw InputError("closed-loop drive: no targets");
  // Commands must satisfy both the rig's and the model's limits.
  PressureLimits box;
  box.min_kpa = std::max(rig.limits().min_kpa, model.limits().min_kpa);
  box.max_kpa = std::min(rig.limits().max_kpa, model.limits().max_kpa);
  if (!box.IsValid(&why)) {
    throw InputError("closed-loop drive: the model's limits " + model.limits().ToString() +
                     " and the rig's " + rig.limits().ToString() + " do not overlap");
  }
  // Step sizes in proportion to the span the drive works in.
  const double max_step_kpa =
      options.max_step_kpa > 0.0 ? options.max_step_kpa : box.span_kpa() / 8.0;
  const double broyden_min_step_kpa = options.broyden_min_step_fraction * box.span_kpa();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Prediction> plan = model.PredictPath(targets_mm);
  const double plan_seconds = SecondsSince(start) / static_cast<double>(targets_mm.size());

  ClosedLoopRun run;
  run.waypoints.reserve(targets_mm.size());
  if (options.vent_before) rig.Vent();
  for (std::size_t i = 0; i < targets_mm.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ClosedLoopWaypoint w;
    w.row.target_mm = targets_mm[i];
    w.row.status = plan[i].status;
    Vec3 p = box.Clamp(plan[i].pressures_kpa);
    if ((p - plan[i].pressures_kpa).cwiseAbs().maxCoeff() > 1e-9 &&
        w.row.status == PredictionStatus::kOk) {
      w.row.status = PredictionStatus::kClamped;
    }
    rig.SetPressures(box.Clamp(p));
    ++w.commands;
    Vec3 tip = MeasureMean(rig, options.measurements_per_iteration);
    double err = (tip - targets_mm[i]).norm();
    w.error_before_mm = err;
    w.error_history_mm.push_back(err);
    Vec3 best_p = p;
    double best_err = err;

    Mat3 j = Mat3::Zero();
    bool have_j = false;
    for (int k = 0; k < options.max_iterations && err > options.tolerance_mm; ++k) {
      if (forward != nullptr) {
        forward->Tip(p, &j);
        have_j = true;
      } else if (!have_j) {
        j = ForwardFromInverse(InverseJacobian(model, targets_mm[i], options.jacobian_step_mm));
        have_j = true;
      }
      if (!j.allFinite()) break;
      const Vec3 dp = CorrectionStep(j, targets_mm[i] - tip, p, box, options.damping, max_step_kpa);
      if (dp.cwiseAbs().maxCoeff() < 1e-6) break;  // nothing left to change within the box
      const Vec3 p_next = box.Clamp(p + dp);
      rig.SetPressures(p_next);
      ++w.commands;
      const Vec3 tip_next = MeasureMean(rig, options.measurements_per_iteration);
      const Vec3 step = p_next - p;
      if (forward == nullptr && broyden_min_step_kpa > 0.0 &&
          step.cwiseAbs().maxCoeff() >= broyden_min_step_kpa) {
        const Mat3 updated =
            j + ((tip_next - tip) - j * step) * step.transpose() / step.squaredNorm();
        if (updated.allFinite()) j = updated;
      }
      p = p_next;
      tip = tip_next;
      err = (tip - targets_mm[i]).norm();
      ++w.iterations;
      w.error_history_mm.push_back(err);
      if (err < best_err) {
        best_err = err;
        best_p = p;
      }
    }
    if (options.return_to_best && best_err < err) {
      p = best_p;
      rig.SetPressures(box.Clamp(p));
      ++w.commands;
      tip = MeasureMean(rig, options.measurements_per_iteration);
      err = (tip - targets_mm[i]).norm();
    }
    w.row.commanded_kpa = p;
    w.row.measured_mm = tip;
    w.row.error_mm = err;
    w.row.true_mm = rig.TrueTip();
    if (w.row.true_mm) w.row.true_error_mm = (*w.row.true_mm - targets_mm[i]).norm();
    w.seconds = SecondsSince(t0) + plan_seconds;
    run.waypoints.push_back(std::move(w));
    if (progress != nullptr) progress->Tick();
  }
  if (options.vent_after) rig.Vent();
  run.seconds = SecondsSince(start);
  return run;
}

std::string FormatClosedLoopRun(const ClosedLoopRun& run, const std::vector<std::string>& comments) {
  std::vector<std::string> columns = {"x_mm",     "y_mm",       "z_mm",           "p1_kpa",
                                      "p2_kpa",   "p3_kpa",     "mx_mm",          "my_mm",
                                      "mz_mm",    "error_mm",   "status",         "iterations",
                                      "commands", "error_before_mm"};
  const bool truth = RunHasTrueTip(run.Rows());
  if (truth) {
    for (const char* c : {"true_x_mm", "true_y_mm", "true_z_mm", "true_error_mm"}) {
      columns.emplace_back(c);
    }
  }
  CsvWriter w(columns);
  for (const auto& c : comments) w.Comment(c);
  for (const auto& wp : run.waypoints) {
    const RunRow& r = wp.row;
    w.Add(r.target_mm[0]).Add(r.target_mm[1]).Add(r.target_mm[2]);
    w.Add(r.commanded_kpa[0]).Add(r.commanded_kpa[1]).Add(r.commanded_kpa[2]);
    w.Add(r.measured_mm[0]).Add(r.measured_mm[1]).Add(r.measured_mm[2]);
    w.Add(r.error_mm).Add(ToString(r.status));
    w.Add(wp.iterations).Add(wp.commands).Add(wp.error_before_mm);
    if (truth) {
      w.Add((*r.true_mm)[0]).Add((*r.true_mm)[1]).Add((*r.true_mm)[2]);
      w.Add(r.true_error_mm);
    }
    w.EndRow();
  }
  return w.str();
}

}  // namespace softik
