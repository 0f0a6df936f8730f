#include "core/dataset.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"

namespace softik {
namespace {

struct Vec3Columns {
  int c[3];
};

Vec3Columns RequireVec3(const CsvHeader& t, const char* a, const char* b, const char* c) {
  return {{t.Require(a), t.Require(b), t.Require(c)}};
}

Vec3 ReadVec3(const CsvHeader& t, const CsvHeader::Row& row, const Vec3Columns& cols) {
  return Vec3(t.Number(row, cols.c[0]), t.Number(row, cols.c[1]), t.Number(row, cols.c[2]));
}

void RequireRows(const CsvReader& t) {
  if (t.rows_read() == 0) throw FileError(t.path(), 1, 1, "no data rows after the header");
}

void AddVec3(CsvWriter& w, const Vec3& v) { w.Add(v[0]).Add(v[1]).Add(v[2]); }

void AddComments(CsvWriter& w, const std::vector<std::string>& comments) {
  for (const auto& c : comments) w.Comment(c);
}

// ReadSamples, and with `elongation` ReadElongation's check of every row as
// it is read.
SampleFile ReadSampleRows(const std::string& path, bool elongation) {
  CsvReader t(path);
  const auto p = RequireVec3(t, "p1_kpa", "p2_kpa", "p3_kpa");
  const auto x = RequireVec3(t, "x_mm", "y_mm", "z_mm");
  const int rep = t.Find("rep");
  const int m1 = t.Find("m1_kpa"), m2 = t.Find("m2_kpa"), m3 = t.Find("m3_kpa");
  const bool has_m = m1 >= 0 && m2 >= 0 && m3 >= 0;
  const int ts = t.Find("t_s");
  SampleFile out;
  out.path = path;
  CsvReader::Row row;
  while (t.Next(&row)) {
    SampleRow s;
    s.pressures_kpa = ReadVec3(t, row, p);
    s.tip_mm = ReadVec3(t, row, x);
    if (rep >= 0) s.rep = t.Integer(row, rep);
    if (has_m) s.measured_kpa = ReadVec3(t, row, {{m1, m2, m3}});
    if (ts >= 0) s.t_s = t.Number(row, ts);
    if (elongation) {
      const Vec3& q = s.pressures_kpa;
      if (std::fabs(q[0] - q[1]) > 1e-6 || std::fabs(q[0] - q[2]) > 1e-6) {
        throw FileError(path, row.line, row.cols[p.c[1]],
                        "elongation run needs p1 = p2 = p3 on every row");
      }
    }
    out.rows.push_back(s);
    out.lines.push_back(row.line);
  }
  RequireRows(t);
  out.comments = t.comments();
  return out;
}

}  // namespace

SampleFile ReadSamples(const std::string& path) { return ReadSampleRows(path, false); }

std::string FormatSamples(const SampleFile& file) {
  const auto all = [&](auto has) {
    return !file.rows.empty() && std::all_of(file.rows.begin(), file.rows.end(), has);
  };
  const bool rep = all([](const SampleRow& r) { return r.rep.has_value(); });
  const bool m = all([](const SampleRow& r) { return r.measured_kpa.has_value(); });
  const bool ts = all([](const SampleRow& r) { return r.t_s.has_value(); });
  std::vector<std::string> header = {"p1_kpa", "p2_kpa", "p3_kpa", "x_mm", "y_mm", "z_mm"};
  if (rep) header.push_back("rep");
  if (m) header.insert(header.end(), {"m1_kpa", "m2_kpa", "m3_kpa"});
  if (ts) header.push_back("t_s");
  CsvWriter w(header);
  AddComments(w, file.comments);
  for (const auto& r : file.rows) {
    AddVec3(w, r.pressures_kpa);
    AddVec3(w, r.tip_mm);
    if (rep) w.Add(*r.rep);
    if (m) AddVec3(w, *r.measured_kpa);
    if (ts) w.Add(*r.t_s);
    w.EndRow();
  }
  return w.str();
}

void WriteSamples(const std::string& path, const SampleFile& file) {
  WriteFileAtomic(path, FormatSamples(file));
}

SampleFile ReadElongation(const std::string& path) { return ReadSampleRows(path, true); }

Pairs AverageRepetitions(const SampleFile& file) {
  Pairs out;
  std::map<std::array<double, 3>, std::size_t> index;
  for (const auto& r : file.rows) {
    const std::array<double, 3> key = {r.pressures_kpa[0], r.pressures_kpa[1], r.pressures_kpa[2]};
    auto [it, inserted] = index.emplace(key, out.size());
    if (inserted) {
      out.pressures_kpa.push_back(r.pressures_kpa);
      out.tips_mm.push_back(Vec3::Zero());
      out.repetitions.push_back(0);
    }
    out.tips_mm[it->second] += r.tip_mm;
    ++out.repetitions[it->second];
  }
  for (std::size_t i = 0; i < out.size(); ++i) out.tips_mm[i] /= out.repetitions[i];
  return out;
}

Pairs Subset(const Pairs& pairs, const std::vector<std::size_t>& indices) {
  Pairs out;
  for (std::size_t i : indices) {
    out.pressures_kpa.push_back(pairs.pressures_kpa.at(i));
    out.tips_mm.push_back(pairs.tips_mm.at(i));
    out.repetitions.push_back(pairs.repetitions.at(i));
  }
  return out;
}

std::vector<bool> RowsOf(const SampleFile& file, const Pairs& pairs) {
  std::set<std::array<double, 3>> commands;
  for (const Vec3& p : pairs.pressures_kpa) commands.insert({p[0], p[1], p[2]});
  std::vector<bool> rows(file.rows.size());
  for (std::size_t n = 0; n < rows.size(); ++n) {
    const Vec3& p = file.rows[n].pressures_kpa;
    rows[n] = commands.count({p[0], p[1], p[2]}) != 0;
  }
  return rows;
}

std::vector<SampleRow> SelectRows(const SampleFile& file, const std::vector<bool>& use) {
  std::vector<SampleRow> out;
  for (std::size_t n = 0; n < file.rows.size() && n < use.size(); ++n) {
    if (use[n]) out.push_back(file.rows[n]);
  }
  return out;
}

SplitKind ParseSplit(std::string_view text, std::string_view what) {
  if (text == "paper") return SplitKind::kPaper;
  if (text == "all") return SplitKind::kAll;
  throw InputError(std::string(what) + ": expected 'paper' or 'all', got '" + std::string(text) +
                   "'");
}

std::string_view ToString(SplitKind kind) { return kind == SplitKind::kPaper ? "paper" : "all"; }

Split MakeSplit(const Pairs& pairs, SplitKind kind) {
  Split s;
  if (kind == SplitKind::kAll) {
    for (std::size_t i = 0; i < pairs.size(); ++i) s.train.push_back(i);
    s.test = s.train;
    return s;
  }
  std::set<double> levels;
  for (const auto& p : pairs.pressures_kpa) levels.insert(p[0]);
  if (levels.size() < 2) {
    throw InputError("the paper split needs at least two distinct p1 levels, the data has " +
                     std::to_string(levels.size()));
  }
  std::map<double, std::size_t> rank;
  for (double l : levels) rank.emplace(l, rank.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    (rank[pairs.pressures_kpa[i][0]] % 2 == 0 ? s.train : s.test).push_back(i);
  }
  return s;
}

std::vector<Target> ReadTargets(const std::string& path) {
  CsvReader t(path);
  const auto x = RequireVec3(t, "x_mm", "y_mm", "z_mm");
  const int ts = t.Find("t_s");
  std::vector<Target> out;
  for (CsvReader::Row row; t.Next(&row);) {
    Target tg;
    tg.tip_mm = ReadVec3(t, row, x);
    if (ts >= 0) tg.t_s = t.Number(row, ts);
    out.push_back(tg);
  }
  RequireRows(t);
  return out;
}

static bool AllTimed(const std::vector<Target>& targets) {
  return !targets.empty() &&
         std::all_of(targets.begin(), targets.end(), [](const Target& t) { return t.t_s.has_value(); });
}

void WriteTargets(const std::string& path, const std::vector<Target>& targets,
                  const std::vector<std::string>& comments) {
  const bool ts = AllTimed(targets);
  std::vector<std::string> header = {"x_mm", "y_mm", "z_mm"};
  if (ts) header.push_back("t_s");
  CsvWriter w(header);
  AddComments(w, comments);
  for (const auto& t : targets) {
    AddVec3(w, t.tip_mm);
    if (ts) w.Add(*t.t_s);
    w.EndRow();
  }
  w.Save(path);
}

void WritePredictions(const std::string& path, const std::vector<PredictionRow>& rows,
                      const std::vector<std::string>& comments) {
  std::vector<Target> targets;
  for (const auto& r : rows) targets.push_back(r.target);
  const bool ts = AllTimed(targets);
  std::vector<std::string> header = {"x_mm", "y_mm", "z_mm"};
  if (ts) header.push_back("t_s");
  header.insert(header.end(), {"p1_kpa", "p2_kpa", "p3_kpa", "status"});
  CsvWriter w(header);
  AddComments(w, comments);
  for (const auto& r : rows) {
    AddVec3(w, r.target.tip_mm);
    if (ts) w.Add(*r.target.t_s);
    AddVec3(w, r.prediction.pressures_kpa);
    w.Add(ToString(r.prediction.status));
    w.EndRow();
  }
  w.Save(path);
}

static PredictionStatus ReadStatus(const CsvHeader& t, const CsvHeader::Row& row, int col) {
  PredictionStatus s;
  if (!ParseStatus(row.fields[col], &s)) {
    throw FileError(t.path(), row.line, row.cols[col],
                    "column 'status': expected ok, clamped or unreachable, got '" +
                        row.fields[col] + "'");
  }
  return s;
}

std::vector<PredictionRow> ReadPredictions(const std::string& path) {
  CsvReader t(path);
  const auto x = RequireVec3(t, "x_mm", "y_mm", "z_mm");
  const auto p = RequireVec3(t, "p1_kpa", "p2_kpa", "p3_kpa");
  const int st = t.Require("status");
  const int ts = t.Find("t_s");
  std::vector<PredictionRow> out;
  for (CsvReader::Row row; t.Next(&row);) {
    PredictionRow r;
    r.target.tip_mm = ReadVec3(t, row, x);
    if (ts >= 0) r.target.t_s = t.Number(row, ts);
    r.prediction.pressures_kpa = ReadVec3(t, row, p);
    r.prediction.status = ReadStatus(t, row, st);
    out.push_back(r);
  }
  RequireRows(t);
  return out;
}

bool RunHasTrueTip(const std::vector<RunRow>& rows) {
  std::size_t with = 0;
  for (const auto& r : rows) with += r.true_mm.has_value() ? 1 : 0;
  if (with != 0 && with != rows.size()) {
    throw RuntimeError("run: " + std::to_string(with) + " of " + std::to_string(rows.size()) +
                       " rows carry the noise-free tip; all or none must");
  }
  return with != 0;
}

std::string FormatRun(const std::vector<RunRow>& rows, const std::vector<std::string>& comments) {
  std::vector<std::string> columns = {"x_mm",  "y_mm",  "z_mm",     "p1_kpa", "p2_kpa", "p3_kpa",
                                      "mx_mm", "my_mm", "mz_mm",    "error_mm", "status"};
  const bool truth = RunHasTrueTip(rows);
  if (truth) {
    for (const char* c : {"true_x_mm", "true_y_mm", "true_z_mm", "true_error_mm"}) {
      columns.emplace_back(c);
    }
  }
  CsvWriter w(columns);
  AddComments(w, comments);
  for (const auto& r : rows) {
    AddVec3(w, r.target_mm);
    AddVec3(w, r.commanded_kpa);
    AddVec3(w, r.measured_mm);
    w.Add(r.error_mm).Add(ToString(r.status));
    if (truth) {
      AddVec3(w, *r.true_mm);
      w.Add(r.true_error_mm);
    }
    w.EndRow();
  }
  return w.str();
}

void WriteRun(const std::string& path, const std::vector<RunRow>& rows,
              const std::vector<std::string>& comments) {
  WriteFileAtomic(path, FormatRun(rows, comments));
}

std::vector<RunRow> ReadRun(const std::string& path) {
  CsvReader t(path);
  const auto x = RequireVec3(t, "x_mm", "y_mm", "z_mm");
  const auto p = RequireVec3(t, "p1_kpa", "p2_kpa", "p3_kpa");
  const auto m = RequireVec3(t, "mx_mm", "my_mm", "mz_mm");
  const int e = t.Require("error_mm");
  const int st = t.Require("status");
  // The noise-free tip of a simulated rig's run: all four columns or none.
  const int tx = t.Find("true_x_mm");
  Vec3Columns tv = {{-1, -1, -1}};
  int te = -1;
  if (tx >= 0) {
    tv = RequireVec3(t, "true_x_mm", "true_y_mm", "true_z_mm");
    te = t.Require("true_error_mm");
  }
  std::vector<RunRow> out;
  for (CsvReader::Row row; t.Next(&row);) {
    RunRow r;
    r.target_mm = ReadVec3(t, row, x);
    r.commanded_kpa = ReadVec3(t, row, p);
    r.measured_mm = ReadVec3(t, row, m);
    r.error_mm = t.Number(row, e);
    r.status = ReadStatus(t, row, st);
    if (tx >= 0) {
      r.true_mm = ReadVec3(t, row, tv);
      r.true_error_mm = t.Number(row, te);
    }
    out.push_back(r);
  }
  RequireRows(t);
  return out;
}

}  // namespace softik
