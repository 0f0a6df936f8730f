// DATA.md's files as typed records: samples (pressures -> tip, also elongation
// runs), targets, predicted pressures and drive runs; averaging of repetitions
// into pairs, and the paper's split on any grid.
//
//   SampleFile f = ReadSamples("samples.csv");
//   Pairs pairs = AverageRepetitions(f);
//   Split split = MakeSplit(pairs, SplitKind::kPaper);
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace softik {

// One measurement: commanded pressures and the measured tip.
struct SampleRow {
  Vec3 pressures_kpa = Vec3::Zero();          // p1_kpa, p2_kpa, p3_kpa (commanded)
  Vec3 tip_mm = Vec3::Zero();                 // x_mm, y_mm, z_mm
  std::optional<long> rep;                    // rep
  std::optional<Vec3> measured_kpa;           // m1_kpa, m2_kpa, m3_kpa
  std::optional<double> t_s;                  // t_s
};

struct SampleFile {
  std::vector<SampleRow> rows;
  std::vector<std::string> comments;  // provenance lines, without '#'
  // Where the rows were read from (ReadSamples): the file and the 1-based
  // line of each row, so that later checks can name file:line. Empty for
  // rows made in memory (a collection).
  std::string path;
  std::vector<int> lines;
};

// Reads samples (or an elongation run) row by row, holding only the rows
// (about 120 bytes each); throws an input Error naming file:line:col at the
// first malformed line. An empty table (header only) is rejected too: a
// model cannot be made from no data.
SampleFile ReadSamples(const std::string& path);
// Writes atomically; optional columns are written when every row has them.
void WriteSamples(const std::string& path, const SampleFile& file);
// The text WriteSamples would write.
std::string FormatSamples(const SampleFile& file);

// Reads an elongation run: samples with p1 = p2 = p3 on every row (to 1e-6
// kPa), else an input Error naming the row (the first such line).
SampleFile ReadElongation(const std::string& path);

// Commanded pressures -> mean tip, one pair per distinct commanded pressure
// vector, in order of first appearance.
struct Pairs {
  std::vector<Vec3> pressures_kpa;
  std::vector<Vec3> tips_mm;
  std::vector<int> repetitions;  // rows averaged into each pair
  std::size_t size() const { return pressures_kpa.size(); }
};
Pairs AverageRepetitions(const SampleFile& file);
// The pairs at `indices`, in that order.
Pairs Subset(const Pairs& pairs, const std::vector<std::size_t>& indices);
// Which rows of `file` were averaged into `pairs`: rows[n] is true when row
// n's commanded pressures are those of one of the pairs.
std::vector<bool> RowsOf(const SampleFile& file, const Pairs& pairs);
// The rows n of `file` with use[n] true, in order.
std::vector<SampleRow> SelectRows(const SampleFile& file, const std::vector<bool>& use);

enum class SplitKind {
  kPaper,  // distinct p1 levels sorted; the 1st, 3rd, ... train, the 2nd, 4th, ... test
  kAll,    // every pair trains and every pair is tested
};
// Parses "paper" or "all"; throws an input Error naming `what` otherwise.
SplitKind ParseSplit(std::string_view text, std::string_view what = "--split");
std::string_view ToString(SplitKind kind);

struct Split {
  std::vector<std::size_t> train;
  std::vector<std::size_t> test;
};
// Throws an input Error when the paper split leaves no test rows (fewer than
// two p1 levels).
Split MakeSplit(const Pairs& pairs, SplitKind kind);

// Targets: desired tip positions, with an optional time.
struct Target {
  Vec3 tip_mm = Vec3::Zero();
  std::optional<double> t_s;
};
std::vector<Target> ReadTargets(const std::string& path);
void WriteTargets(const std::string& path, const std::vector<Target>& targets,
                  const std::vector<std::string>& comments = {});

// Predicted pressures (softik predict): target columns, p1..p3, status.
struct PredictionRow {
  Target target;
  Prediction prediction;
};
void WritePredictions(const std::string& path, const std::vector<PredictionRow>& rows,
                      const std::vector<std::string>& comments = {});
std::vector<PredictionRow> ReadPredictions(const std::string& path);

// Drive runs (softik drive). On a rig that knows its noise-free tip (the
// simulated one, Rig::TrueTip) each row also holds it and its distance from
// the target; the file then gains true_x_mm, true_y_mm, true_z_mm and
// true_error_mm after DATA.md's columns.
struct RunRow {
  Vec3 target_mm = Vec3::Zero();
  Vec3 commanded_kpa = Vec3::Zero();
  Vec3 measured_mm = Vec3::Zero();
  double error_mm = 0.0;
  PredictionStatus status = PredictionStatus::kOk;
  std::optional<Vec3> true_mm;  // noise-free tip, mm
  double true_error_mm = 0.0;   // |true_mm - target_mm|, when true_mm is set
  // The sensors' pressures after the command (DriveOptions::read_pressures);
  // not part of the run file.
  std::optional<Vec3> sensed_kpa;
};
// True when every row carries the noise-free tip (and there is a row);
// throws a runtime Error if some rows do and others do not.
bool RunHasTrueTip(const std::vector<RunRow>& rows);
void WriteRun(const std::string& path, const std::vector<RunRow>& rows,
              const std::vector<std::string>& comments = {});
std::string FormatRun(const std::vector<RunRow>& rows, const std::vector<std::string>& comments);
std::vector<RunRow> ReadRun(const std::string& path);

}  // namespace softik
