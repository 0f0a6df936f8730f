#include "studies/study_data_check.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "core/csv.h"
#include "core/error.h"

namespace softik {
namespace {

// Missing points listed in a note before "and N more".
constexpr std::size_t kListedPoints = 5;
// The fit rows the study's models need at least (the spline inversion's 8
// distinct commanded pressures).
constexpr std::size_t kMinFitPairs = 8;

std::string Name(const SampleFile& file, const char* fallback) {
  return file.path.empty() ? std::string(fallback) : file.path;
}

std::string Point(const Vec3& p) {
  return "(" + FormatDouble(p[0]) + ", " + FormatDouble(p[1]) + ", " + FormatDouble(p[2]) + ")";
}

// "0, 40, 80 kPa"; more than `most` values: the first few, "...", the last.
std::string LevelList(const std::vector<double>& levels, std::size_t most = 8) {
  if (levels.empty()) return "none";
  std::string s;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (levels.size() > most && i == most - 2) {
      s += ", ...";
      i = levels.size() - 1;
    }
    s += (s.empty() ? "" : ", ") + FormatDouble(levels[i]);
  }
  return s + " kPa";
}

// The first row whose commanded pressures leave `limits`, as an input Error
// naming the file and that row's line, with the file's span and the count.
void CheckWithinLimits(const SampleFile& file, const std::string& name,
                       const PressureLimits& limits) {
  const double tol = 1e-9 * std::max(1.0, limits.span_kpa());
  std::size_t outside = 0, first = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < file.rows.size(); ++i) {
    const Vec3& p = file.rows[i].pressures_kpa;
    lo = std::min(lo, p.minCoeff());
    hi = std::max(hi, p.maxCoeff());
    if (p.minCoeff() < limits.min_kpa - tol || p.maxCoeff() > limits.max_kpa + tol) {
      if (outside++ == 0) first = i;
    }
  }
  if (outside == 0) return;
  const int line = first < file.lines.size() ? file.lines[first] : 0;
  throw FileError(name, line, 0,
                  "commanded pressures " + Point(file.rows[first].pressures_kpa) +
                      " kPa are outside the limits " + limits.ToString() + " kPa (" +
                      std::to_string(outside) + " of " + std::to_string(file.rows.size()) +
                      " rows are); the study keeps every row within its limits: give --limits "
                      "covering the file's " +
                      FormatDouble(lo) + ":" + FormatDouble(hi) + " kPa");
}

void CheckSplit(const Pairs& pairs, const std::string& name, const std::vector<double>& p1_levels,
                double validation_fraction) {
  if (p1_levels.size() < 3) {
    throw FileError(name, 0, 0,
                    "the paper split needs at least three distinct p1 levels (sorted, the 1st, "
                    "3rd, ... train and the 2nd, 4th, ... test; the models need two trained "
                    "levels in every chamber); the file has " +
                        std::to_string(p1_levels.size()) + ": " + LevelList(p1_levels));
  }
  const Split split = MakeSplit(pairs, SplitKind::kPaper);
  for (int c = 1; c < 3; ++c) {
    std::set<double> levels;
    for (std::size_t i : split.train) levels.insert(pairs.pressures_kpa[i][c]);
    if (levels.size() < 2) {
      throw FileError(name, 0, 0,
                      "p" + std::to_string(c + 1) + " has the one level " +
                          FormatDouble(*levels.begin()) +
                          " kPa in the training rows of the paper split; the models need two "
                          "levels or more in every chamber");
    }
  }
  const std::size_t train = split.train.size();
  const std::size_t validation = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(validation_fraction * static_cast<double>(train))));
  if (train < validation + kMinFitPairs) {
    throw FileError(name, 0, 0,
                    "the paper split leaves " + std::to_string(train) +
                        " training pairs (distinct commanded pressures), of which " +
                        std::to_string(validation) +
                        " are held out for validation; the study "
                        "needs at least " +
                        std::to_string(kMinFitPairs) + " beyond them (" +
                        std::to_string(validation + kMinFitPairs) + " training pairs)");
  }
}

std::string GridNote(const GridCoverage& grid, const std::string& name) {
  if (!grid.is_grid()) {
    return name + ": the commanded pressures are not a grid (" + std::to_string(grid.points) +
           " distinct points over " + std::to_string(grid.levels.size()) +
           " levels); the paper split alternates over the sorted distinct p1 levels";
  }
  if (grid.missing.empty()) return "";
  const std::size_t n = grid.levels.size();
  std::string s = name + ": " + std::to_string(grid.missing.size()) + " of the " +
                  std::to_string(grid.expected) + " points of its " + std::to_string(n) + "x" +
                  std::to_string(n) + "x" + std::to_string(n) + " grid (levels " +
                  LevelList(grid.levels) + ") are missing, in kPa: ";
  for (std::size_t i = 0; i < std::min(kListedPoints, grid.missing.size()); ++i) {
    s += (i == 0 ? "" : ", ") + Point(grid.missing[i]);
  }
  if (grid.missing.size() > kListedPoints) {
    s += " and " + std::to_string(grid.missing.size() - kListedPoints) + " more";
  }
  return s + "; the study uses the " + std::to_string(grid.points) + " present";
}

void CheckElongation(const SampleFile& run, const std::string& name) {
  std::set<double> pressures;
  for (const SampleRow& r : run.rows) pressures.insert(r.pressures_kpa[0]);
  if (run.rows.size() < 3 || pressures.size() < 2) {
    throw FileError(name, 0, 0,
                    "the elongation run has " + std::to_string(run.rows.size()) + " row" +
                        (run.rows.size() == 1 ? "" : "s") + " at " +
                        (pressures.empty() ? std::string("no pressure")
                                           : LevelList({pressures.begin(), pressures.end()})) +
                        "; the calibration needs at least 3 rows at two equal pressures or more "
                        "(the paper: 0 to 200 kPa in steps of 20)");
  }
  const auto [shortest, longest] = std::minmax_element(
      run.rows.begin(), run.rows.end(),
      [](const SampleRow& a, const SampleRow& b) { return a.tip_mm.z() < b.tip_mm.z(); });
  if (shortest->tip_mm.z() == longest->tip_mm.z()) {
    throw FileError(name, 0, 0,
                    "z_mm is " + FormatDouble(shortest->tip_mm.z()) +
                        " mm on every row of the elongation run; the calibration needs lengths "
                        "that change with pressure");
  }
}

}  // namespace

GridCoverage FindGridCoverage(const Pairs& pairs) {
  GridCoverage g;
  std::set<std::array<double, 3>> present;
  std::set<double> levels;
  for (const Vec3& p : pairs.pressures_kpa) {
    present.insert({p[0], p[1], p[2]});
    for (int c = 0; c < 3; ++c) levels.insert(p[c]);
  }
  g.levels.assign(levels.begin(), levels.end());
  g.points = present.size();
  const double n = static_cast<double>(g.levels.size());
  if (g.points == 0 || n * n * n > 2.0 * static_cast<double>(g.points)) return g;
  g.expected = g.levels.size() * g.levels.size() * g.levels.size();
  for (double a : g.levels) {
    for (double b : g.levels) {
      for (double c : g.levels) {
        if (present.count({a, b, c}) == 0) g.missing.emplace_back(a, b, c);
      }
    }
  }
  return g;
}

StudyDataCheck CheckStudyData(const SampleFile& samples, const SampleFile& elongation,
                              const PressureLimits& limits, double validation_fraction) {
  const std::string samples_name = Name(samples, "the samples");
  const std::string elongation_name = Name(elongation, "the elongation run");
  CheckWithinLimits(samples, samples_name, limits);
  CheckWithinLimits(elongation, elongation_name, limits);
  StudyDataCheck out;
  const Pairs pairs = AverageRepetitions(samples);
  std::set<double> p1;
  for (const Vec3& p : pairs.pressures_kpa) p1.insert(p[0]);
  out.p1_levels.assign(p1.begin(), p1.end());
  CheckSplit(pairs, samples_name, out.p1_levels, validation_fraction);
  CheckElongation(elongation, elongation_name);

  out.grid = FindGridCoverage(pairs);
  if (std::string note = GridNote(out.grid, samples_name); !note.empty()) {
    out.notes.push_back(note);
  }
  const bool reps = std::all_of(samples.rows.begin(), samples.rows.end(),
                                [](const SampleRow& r) { return r.rep.has_value(); });
  if (!reps) {
    out.notes.push_back(samples_name + ": no rep column: the " +
                        std::to_string(samples.rows.size()) +
                        " rows are averaged by commanded "
                        "pressures into " +
                        std::to_string(pairs.size()) +
                        " pairs, and the history-aware model takes them as one pass");
  }
  double lowest = INFINITY;
  for (const SampleRow& r : elongation.rows) lowest = std::min(lowest, r.pressures_kpa[0]);
  if (lowest > 0.0) {
    out.notes.push_back(elongation_name + ": the elongation run starts at " + FormatDouble(lowest) +
                        " kPa, not at 0 kPa: l0, the length at 0 kPa, "
                        "is the fitted law's extrapolation");
  }
  return out;
}

}  // namespace softik
