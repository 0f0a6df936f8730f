#include "studies/surrogate_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "core/csv.h"
#include "core/error.h"
#include "solvers/spline_fit.h"
#include "solvers/train_beyond.h"
#include "studies/report.h"

namespace softik {
namespace {

using Command = std::array<double, 3>;

bool AllSensed(const SampleFile& samples) {
  return !samples.rows.empty() && std::all_of(samples.rows.begin(), samples.rows.end(),
                                              [](const SampleRow& r) { return r.measured_kpa.has_value(); });
}

// The pooled spread of the tips measured for one command, per axis (sample
// variance, n - 1 per command), over the rows with use[n] true.
Vec3 RepetitionSpread(const SampleFile& samples, const std::vector<bool>& use, std::size_t* points) {
  std::map<Command, std::vector<Vec3>> by_command;
  for (std::size_t n = 0; n < samples.rows.size(); ++n) {
    if (!use[n]) continue;
    const Vec3& p = samples.rows[n].pressures_kpa;
    by_command[{p[0], p[1], p[2]}].push_back(samples.rows[n].tip_mm);
  }
  Vec3 ss = Vec3::Zero();
  double dof = 0.0;
  *points = 0;
  for (const auto& [command, tips] : by_command) {
    if (tips.size() < 2) continue;
    Vec3 mean = Vec3::Zero();
    for (const Vec3& t : tips) mean += t;
    mean /= static_cast<double>(tips.size());
    for (const Vec3& t : tips) ss += (t - mean).cwiseAbs2();
    dof += static_cast<double>(tips.size() - 1);
    ++*points;
  }
  return dof > 0.0 ? Vec3((ss / dof).cwiseSqrt()) : Vec3(Vec3::Zero());
}

// The median step of the rows' t_s (the rig's time per command), else 1 s.
double StepSeconds(const SampleFile& samples) {
  std::vector<double> steps;
  for (std::size_t n = 1; n < samples.rows.size(); ++n) {
    const auto& a = samples.rows[n - 1].t_s;
    const auto& b = samples.rows[n].t_s;
    if (a && b && *b > *a && std::isfinite(*b - *a)) steps.push_back(*b - *a);
  }
  if (steps.empty()) return 1.0;
  std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
  return steps[steps.size() / 2];
}

// The operators' output along every row of `samples` (vented at the start
// and at each change of rep), or the commands themselves without operators.
std::vector<Vec3> RealisedAlongRows(const SampleFile& samples, const std::optional<PlayOperators>& play,
                                    double vent_kpa) {
  std::vector<Vec3> out;
  out.reserve(samples.rows.size());
  PlayOperators::State state;
  if (play) state = play->Rest(vent_kpa);
  for (std::size_t n = 0; n < samples.rows.size(); ++n) {
    const SampleRow& r = samples.rows[n];
    if (!play) {
      out.push_back(r.pressures_kpa);
      continue;
    }
    if (n > 0 && r.rep != samples.rows[n - 1].rep) state = play->Rest(vent_kpa);
    out.push_back(play->Apply(r.pressures_kpa, &state));
  }
  return out;
}

}  // namespace

std::vector<double> SurrogateWidths(const PressureLimits& limits, double max_kpa) {
  const double scale = std::max(1.0, limits.span_kpa() / 200.0);
  std::vector<double> widths = {0.0};
  for (double r : {0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0}) {
    if (r <= max_kpa) widths.push_back(r * scale);
  }
  return widths;
}

namespace {

// The widest play operator kept: the candidate whose operators, fitted to
// the other repetitions, predict the left-out repetitions' sensed pressures
// best (each repetition in turn; all candidates fitted to every row without
// repetitions). A wide operator the grid cannot identify loses.
double ChooseMaxWidth(const SampleFile& samples, const std::vector<bool>& use, const PressureLimits& limits) {
  std::set<long> reps;
  for (std::size_t n = 0; n < samples.rows.size(); ++n) {
    if (use[n] && samples.rows[n].rep) reps.insert(*samples.rows[n].rep);
  }
  double best = kSurrogateMaxWidths.back(), best_ss = std::numeric_limits<double>::infinity();
  if (reps.size() < 2) return best;
  for (double max_kpa : kSurrogateMaxWidths) {
    const std::vector<double> widths = SurrogateWidths(limits, max_kpa);
    double ss = 0.0;
    for (long rep : reps) {
      std::vector<bool> fit(use.size()), left(use.size());
      for (std::size_t n = 0; n < use.size(); ++n) {
        const bool in = use[n] && samples.rows[n].rep && *samples.rows[n].rep == rep;
        left[n] = in;
        fit[n] = use[n] && !in;
      }
      const PlayOperators play = FitPlayOperators(samples, fit, limits, widths, nullptr, nullptr);
      const std::vector<Vec3> out = RealisedAlongRows(samples, play, limits.safe_kpa());
      for (std::size_t n = 0; n < use.size(); ++n) {
        if (left[n]) ss += (out[n] - *samples.rows[n].measured_kpa).squaredNorm();
      }
    }
    if (ss < best_ss) {
      best_ss = ss;
      best = max_kpa;
    }
  }
  return best;
}

}  // namespace

std::unique_ptr<SurrogateRig> SurrogateRig::Fit(const SampleFile& samples, const std::vector<bool>& use,
                                                const PressureLimits& limits, const SurrogateOptions& options) {
  if (use.size() != samples.rows.size()) throw InputError("surrogate: one use flag per row");
  const std::string where = samples.path.empty() ? std::string("the samples") : samples.path;
  SurrogateFit fit;
  std::optional<PlayOperators> play;
  if (AllSensed(samples)) {
    fit.form = "play + spline";
    fit.max_width_kpa = ChooseMaxWidth(samples, use, limits);
    play = FitPlayOperators(samples, use, limits, SurrogateWidths(limits, fit.max_width_kpa), &fit.play_rms_kpa,
                            &fit.plain_rms_kpa);
  } else {
    fit.form = "spline";
  }
  const std::vector<Vec3> realised = RealisedAlongRows(samples, play, limits.safe_kpa());
  std::vector<SampleRow> rows;
  for (std::size_t n = 0; n < samples.rows.size(); ++n) {
    if (!use[n]) continue;
    SampleRow r = samples.rows[n];
    r.pressures_kpa = realised[n];
    rows.push_back(r);
  }
  SplineFitOptions so;
  so.threads = options.threads;
  // Noisy tips (a narrow pressure span, a shaky camera) may want more
  // smoothing than the models' candidates reach.
  for (double w : {30.0, 100.0, 300.0, 1000.0}) so.smoothing.push_back(w);
  SplineFitReport report;
  std::unique_ptr<SplineForwardModel> spline;
  try {
    spline = FitSplineForward(rows, limits, so, &report);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kInput) throw;
    throw InputError(where + ": the offline surrogate cannot be fitted: " + e.what());
  }
  fit.rows = rows.size();
  fit.points = report.points;
  fit.smoothing = report.smoothing;
  fit.cross_validation = report.cross_validation;
  fit.cv_rms_mm = *std::min_element(report.cv_rms_mm.begin(), report.cv_rms_mm.end());
  fit.fit_rms_mm = report.fit_rms_mm;
  fit.noise_sd_mm = RepetitionSpread(samples, use, &fit.noise_points);
  return std::unique_ptr<SurrogateRig>(
      new SurrogateRig(limits, std::move(play), std::move(spline), fit, options, StepSeconds(samples)));
}

SurrogateRig::SurrogateRig(const PressureLimits& limits, std::optional<PlayOperators> play,
                           std::unique_ptr<SplineForwardModel> spline, SurrogateFit fit,
                           const SurrogateOptions& options, double step_s)
    : limits_(limits),
      play_(std::move(play)),
      spline_(std::move(spline)),
      fit_(std::move(fit)),
      label_(options.label),
      seed_(options.seed),
      rng_(options.seed),
      step_s_(step_s) {
  rest_length_mm_ = SteadyTip(Vec3::Constant(limits_.safe_kpa())).norm();
  Vent();
  time_s_ = 0.0;
}

Vec3 SurrogateRig::Realise(const Vec3& command_kpa, PlayOperators::State* state) const {
  return play_ ? play_->Apply(command_kpa, state) : command_kpa;
}

Vec3 SurrogateRig::SteadyTip(const Vec3& p_kpa) const {
  if (!play_) return spline_->Tip(p_kpa);
  PlayOperators::State state;
  for (int i = 0; i < 3; ++i) state[static_cast<std::size_t>(i)].assign(play_->widths_kpa.size(), p_kpa[i]);
  return spline_->Tip(play_->Apply(p_kpa, &state));
}

void SurrogateRig::DoSetPressures(const Vec3& p_kpa) {
  realised_kpa_ = Realise(p_kpa, &state_);
  tip_mm_ = spline_->Tip(realised_kpa_);
  time_s_ += step_s_;
}

Vec3 SurrogateRig::MeasureTip() {
  Vec3 noise;
  for (int k = 0; k < 3; ++k) noise[k] = fit_.noise_sd_mm[k] * rng_.Normal();
  return tip_mm_ + noise;
}

void SurrogateRig::Vent() {
  const double vent = limits_.safe_kpa();
  if (play_) state_ = play_->Rest(vent);
  realised_kpa_ = Realise(Vec3::Constant(vent), &state_);
  tip_mm_ = spline_->Tip(realised_kpa_);
  time_s_ += step_s_;
}

bool SurrogateRig::Replay(const Vec3& p_kpa) {
  SetPressures(p_kpa);
  MeasureTip();
  ReadPressures();
  return true;
}

std::string SurrogateRig::Describe() const {
  const Vec3& sd = fit_.noise_sd_mm;
  return "offline surrogate (" + fit_.form + ") of " + (label_.empty() ? std::string("the samples") : label_) +
         ": " + std::to_string(fit_.rows) + " rows, noise sd " + Fixed(sd[0], 3) + "/" + Fixed(sd[1], 3) + "/" +
         Fixed(sd[2], 3) + " mm, seed " + std::to_string(seed_);
}

std::vector<Vec3> SurrogateRig::RowTips(const SampleFile& samples) const {
  std::vector<Vec3> tips = RealisedAlongRows(samples, play_, limits_.safe_kpa());
  for (Vec3& t : tips) t = spline_->Tip(t);
  return tips;
}

SurrogateAccuracy SurrogateAccuracyOn(const SurrogateRig& rig, const SampleFile& samples,
                                      const std::vector<bool>& rows) {
  const std::vector<Vec3> tips = rig.RowTips(samples);
  SurrogateAccuracy a;
  double ss = 0.0, sum = 0.0;
  for (std::size_t n = 0; n < tips.size() && n < rows.size(); ++n) {
    if (!rows[n]) continue;
    const double e = (tips[n] - samples.rows[n].tip_mm).norm();
    ss += e * e;
    sum += e;
    a.max_mm = std::max(a.max_mm, e);
    ++a.rows;
  }
  if (a.rows > 0) {
    a.rms_mm = std::sqrt(ss / static_cast<double>(a.rows));
    a.mean_mm = sum / static_cast<double>(a.rows);
  }
  return a;
}

}  // namespace softik
