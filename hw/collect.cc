#include "hw/collect.h"

#include <charconv>
#include <cmath>

#include "core/csv.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/version.h"

namespace softik {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

double ParseNumber(std::string_view s, std::string_view what, std::string_view whole) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    throw InputError(std::string(what) + ": '" + std::string(whole) +
                     "' is not MIN:MAX:STEP or a comma-separated list of kPa");
  }
  return v;
}

std::string LevelsText(const std::vector<double>& levels) {
  std::string s;
  for (double v : levels) s += (s.empty() ? "" : ",") + FormatDouble(v);
  return s;
}

void CheckWithin(const Rig& rig, const std::vector<double>& levels, const std::string& what) {
  for (double v : levels) {
    if (v < rig.limits().min_kpa || v > rig.limits().max_kpa) {
      throw InputError(what + ": level " + FormatDouble(v) + " kPa is outside the limits " +
                       rig.limits().ToString());
    }
  }
}

// Rows to skip (already in the sink) and where new rows go.
struct Resume {
  CollectSink* sink = nullptr;
  std::size_t skip = 0;
  std::size_t index = 0;  // rows visited so far, skipped ones included
  bool replayed = true;   // every skipped row so far was replayed by the rig
};

void Measure(Rig& rig, const Vec3& p_kpa, long rep, SampleFile* out, Progress* bar,
             Resume* resume) {
  if (resume->index++ < resume->skip) {
    if (resume->replayed) resume->replayed = rig.Replay(p_kpa);
    if (resume->index == resume->skip && resume->replayed) resume->sink->ClockContinues();
    bar->Tick();
    return;
  }
  rig.SetPressures(p_kpa);
  SampleRow row;
  row.pressures_kpa = p_kpa;
  row.tip_mm = rig.MeasureTip();
  row.measured_kpa = rig.ReadPressures();
  row.rep = rep;
  row.t_s = rig.ElapsedSeconds();
  if (resume->sink != nullptr) resume->sink->Row(row);
  out->rows.push_back(row);
  bar->Tick();
}

// A computed level (min + k * step, k >= 1) rounded to 1e-9 kPa, so that the
// floating-point residue of the sum (1.6000000000000014 for -20 + 21.6) is
// not written; a level on whole kPa comes out exactly as computed. The first
// level of a series is the given minimum itself and is not rounded.
double CleanLevel(double v) { return std::round(v * 1e9) / 1e9; }

std::vector<std::string> Provenance(const Rig& rig, const std::string& protocol) {
  return {"source: " + rig.Describe(), std::string("softik ") + kVersion + " (" + GitRevision() + ")",
          "protocol: " + protocol};
}

}  // namespace

bool ElongationProtocol::IsValid(std::string* error) const {
  if (!std::isfinite(step_kpa) || step_kpa <= 0.0) return Fail(error, "step_kpa must be > 0");
  if (repeats < 1 || repeats > 1000) return Fail(error, "repeats must be in [1, 1000]");
  return true;
}

bool GridProtocol::IsValid(std::string* error) const {
  if (levels_kpa.empty() && (level_count < 2 || level_count > 100)) {
    return Fail(error, "level count: need 2 to 100 levels");
  }
  if (levels_kpa.size() > 100) return Fail(error, "levels: need 1 to 100 levels");
  for (std::size_t i = 0; i < levels_kpa.size(); ++i) {
    if (!std::isfinite(levels_kpa[i])) return Fail(error, "levels must be finite");
    if (i > 0 && levels_kpa[i] <= levels_kpa[i - 1]) return Fail(error, "levels must increase");
  }
  if (repeats < 1 || repeats > 1000) return Fail(error, "repeats must be in [1, 1000]");
  return true;
}

std::vector<double> GridProtocol::LevelsFor(const PressureLimits& limits) const {
  return levels_kpa.empty() ? GridLevels(limits, level_count) : levels_kpa;
}

std::vector<double> GridLevels(const PressureLimits& limits, int count) {
  if (count < 2) throw InputError("grid levels: need at least two levels");
  std::vector<double> out;
  for (int k = 0; k < count; ++k) {
    // The ends exactly; the interior by interpolation, rounded to 1e-9 kPa.
    if (k == 0 || k == count - 1) {
      out.push_back(k == 0 ? limits.min_kpa : limits.max_kpa);
    } else {
      out.push_back(CleanLevel(limits.min_kpa + limits.span_kpa() * k / (count - 1)));
    }
  }
  return out;
}

std::vector<double> ParseLevels(std::string_view text, std::string_view what) {
  std::vector<double> out;
  if (text.find(':') != std::string_view::npos) {
    std::vector<double> parts;
    std::string_view rest = text;
    for (;;) {
      const std::size_t c = rest.find(':');
      parts.push_back(ParseNumber(rest.substr(0, c), what, text));
      if (c == std::string_view::npos) break;
      rest.remove_prefix(c + 1);
    }
    if (parts.size() != 3) {
      throw InputError(std::string(what) + ": '" + std::string(text) + "' is not MIN:MAX:STEP");
    }
    const double lo = parts[0], hi = parts[1], step = parts[2];
    if (!(step > 0.0) || hi < lo) {
      throw InputError(std::string(what) + ": need MIN <= MAX and STEP > 0 in '" +
                       std::string(text) + "'");
    }
    const double n = std::floor((hi - lo) / step + 1e-9);
    if (n > 99) throw InputError(std::string(what) + ": more than 100 levels");
    for (int k = 0; k <= static_cast<int>(n); ++k) {
      out.push_back(k == 0 ? lo : CleanLevel(lo + k * step));
    }
  } else {
    std::string_view rest = text;
    for (;;) {
      const std::size_t c = rest.find(',');
      out.push_back(ParseNumber(rest.substr(0, c), what, text));
      if (c == std::string_view::npos) break;
      rest.remove_prefix(c + 1);
    }
  }
  GridProtocol check;
  check.levels_kpa = out;
  std::string error;
  if (!check.IsValid(&error)) throw InputError(std::string(what) + ": " + error);
  return out;
}

std::vector<double> ElongationLevels(const PressureLimits& limits, const ElongationProtocol& p) {
  std::vector<double> out;
  for (int k = 0;; ++k) {
    const double v = k == 0 ? limits.min_kpa : CleanLevel(limits.min_kpa + k * p.step_kpa);
    if (v > limits.max_kpa - 1e-9 * std::max(1.0, limits.span_kpa())) break;
    out.push_back(v);
  }
  out.push_back(limits.max_kpa);
  return out;
}

std::vector<Vec3> SerpentineGrid(const std::vector<double>& levels) {
  const int n = static_cast<int>(levels.size());
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(n) * n * n);
  int sweep2 = 0, sweep3 = 0;  // how many inner sweeps have run: odd ones run backwards
  for (int i = 0; i < n; ++i) {
    for (int jj = 0; jj < n; ++jj, ++sweep3) {
      const int j = (sweep2 % 2 == 0) ? jj : n - 1 - jj;
      for (int kk = 0; kk < n; ++kk) {
        const int k = (sweep3 % 2 == 0) ? kk : n - 1 - kk;
        out.emplace_back(levels[i], levels[j], levels[k]);
      }
    }
    ++sweep2;
  }
  return out;
}

SampleFile CollectElongation(Rig& rig, const ElongationProtocol& protocol, CollectSink* sink) {
  std::string error;
  if (!protocol.IsValid(&error)) throw InputError("collect elongation: " + error);
  const std::vector<double> levels = ElongationLevels(rig.limits(), protocol);
  SampleFile out;
  out.comments = Provenance(rig, "elongation levels=" + LevelsText(levels) + " repeats=" +
                                     std::to_string(protocol.repeats) +
                                     " order=ramp-up, vented between repetitions");
  Resume resume{sink, sink != nullptr ? sink->Begin(out.comments) : 0, 0};
  Progress bar("collect elongation", levels.size() * protocol.repeats);
  for (int rep = 1; rep <= protocol.repeats; ++rep) {
    rig.Vent();
    for (double p : levels) Measure(rig, Vec3::Constant(p), rep, &out, &bar, &resume);
  }
  rig.Vent();
  return out;
}

SampleFile CollectGrid(Rig& rig, const GridProtocol& protocol, CollectSink* sink) {
  std::string error;
  if (!protocol.IsValid(&error)) throw InputError("collect grid: " + error);
  const std::vector<double> levels = protocol.LevelsFor(rig.limits());
  CheckWithin(rig, levels, "collect grid");
  const std::vector<Vec3> order = SerpentineGrid(levels);
  SampleFile out;
  out.comments = Provenance(rig, "grid levels=" + LevelsText(levels) +
                                     " repeats=" + std::to_string(protocol.repeats) +
                                     " order=serpentine (p1 slowest), vented between passes");
  out.rows.reserve(order.size() * protocol.repeats);
  Resume resume{sink, sink != nullptr ? sink->Begin(out.comments) : 0, 0};
  Progress bar("collect grid", order.size() * protocol.repeats);
  for (int rep = 1; rep <= protocol.repeats; ++rep) {
    rig.Vent();
    for (const Vec3& p : order) Measure(rig, p, rep, &out, &bar, &resume);
  }
  rig.Vent();
  return out;
}

}  // namespace softik
