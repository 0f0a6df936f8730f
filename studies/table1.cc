#include "studies/table1.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/csv.h"
#include "core/error.h"
#include "studies/drive.h"

namespace softik {

Table1Row MakeTable1Row(const std::string& model, const std::vector<RunRow>& run,
                        double length_at_rest_mm, const PressureMetrics& pressure) {
  const DriveSummary drive = SummariseDrive(run, length_at_rest_mm);
  Table1Row row;
  row.model = model;
  row.position = drive.measured;
  row.pressure = pressure;
  row.true_position = drive.truth;
  return row;
}

std::string FormatTable1Csv(const std::vector<Table1Row>& rows) {
  std::vector<std::string> columns = {"model",           "mean_mm",  "max_mm",      "std_mm",
                                      "mean_pct_length", "mape_pct", "max_ape_pct", "r2"};
  const bool truth = !rows.empty() && std::all_of(rows.begin(), rows.end(), [](const Table1Row& r) {
    return r.true_position.has_value();
  });
  if (truth) columns.insert(columns.end(), {"true_mean_mm", "true_max_mm", "true_std_mm"});
  const bool test = !rows.empty() && std::all_of(rows.begin(), rows.end(), [](const Table1Row& r) {
    return r.test_position.has_value();
  });
  if (test) columns.insert(columns.end(), {"test_tip_mean_mm", "test_tip_max_mm"});
  CsvWriter w(columns);
  for (const Table1Row& r : rows) {
    w.Add(r.model).Add(r.position.mean_mm).Add(r.position.max_mm).Add(r.position.std_mm);
    w.Add(r.position.mean_pct_length).Add(r.pressure.mape_pct).Add(r.pressure.max_ape_pct);
    w.Add(r.pressure.r2);
    if (truth) w.Add(r.true_position->mean_mm).Add(r.true_position->max_mm).Add(r.true_position->std_mm);
    if (test) w.Add(r.test_position->mean_mm).Add(r.test_position->max_mm);
    w.EndRow();
  }
  return w.str();
}

const std::vector<PaperValues>& PaperTable1() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Ma et al., Table 1 and Fig. 7; the paper gives no test accuracy for the
  // analytical model and has no inversion baseline. Its MAPE is "< 5 %" and
  // its max APE "< 6 %": bounds, quoted as such.
  static const std::vector<PaperValues> values = {
      {"bp", 5.17, 9.35, 2.46, 5.0, 6.0, 0.9767},
      {"analytical", 6.34, 12.96, 3.09, nan, nan, nan},
  };
  return values;
}

std::string FormatEval(const std::vector<EvalRow>& rows, const PressureLimits& limits,
                       const std::vector<std::string>& comments) {
  CsvWriter w({"x_mm", "y_mm", "z_mm", "p1_kpa", "p2_kpa", "p3_kpa", "status", "true_p1_kpa",
               "true_p2_kpa", "true_p3_kpa"});
  for (const auto& c : comments) w.Comment(c);
  w.Comment("limits_kpa=" + limits.ToString());
  for (const EvalRow& r : rows) {
    w.Add(r.tip_mm[0]).Add(r.tip_mm[1]).Add(r.tip_mm[2]);
    w.Add(r.predicted.pressures_kpa[0]).Add(r.predicted.pressures_kpa[1]);
    w.Add(r.predicted.pressures_kpa[2]).Add(ToString(r.predicted.status));
    w.Add(r.true_kpa[0]).Add(r.true_kpa[1]).Add(r.true_kpa[2]);
    w.EndRow();
  }
  return w.str();
}

EvalFile ReadEval(const std::string& path) {
  const CsvTable t = CsvTable::Read(path);
  EvalFile out;
  bool have_limits = false;
  for (const std::string& c : t.comments()) {
    if (c.rfind("limits_kpa=", 0) == 0) {
      out.limits = ParseLimits(c.substr(11), path + ": limits_kpa comment");
      have_limits = true;
    }
  }
  if (!have_limits) throw FileError(path, 1, 1, "missing the '# limits_kpa=MIN:MAX' comment");
  const int x = t.Require("x_mm"), y = t.Require("y_mm"), z = t.Require("z_mm");
  const int p1 = t.Require("p1_kpa"), p2 = t.Require("p2_kpa"), p3 = t.Require("p3_kpa");
  const int st = t.Require("status");
  const int t1 = t.Require("true_p1_kpa"), t2 = t.Require("true_p2_kpa"),
            t3 = t.Require("true_p3_kpa");
  if (t.rows().empty()) throw FileError(path, 1, 1, "no data rows after the header");
  for (const auto& row : t.rows()) {
    EvalRow r;
    r.tip_mm = Vec3(t.Number(row, x), t.Number(row, y), t.Number(row, z));
    r.predicted.pressures_kpa = Vec3(t.Number(row, p1), t.Number(row, p2), t.Number(row, p3));
    if (!ParseStatus(row.fields[static_cast<std::size_t>(st)], &r.predicted.status)) {
      throw FileError(path, row.line, row.cols[static_cast<std::size_t>(st)],
                      "column 'status': expected ok, clamped or unreachable");
    }
    r.true_kpa = Vec3(t.Number(row, t1), t.Number(row, t2), t.Number(row, t3));
    out.rows.push_back(r);
  }
  return out;
}

PressureMetrics EvalMetrics(const EvalFile& eval) {
  std::vector<Vec3> predicted, truth;
  for (const EvalRow& r : eval.rows) {
    predicted.push_back(r.predicted.pressures_kpa);
    truth.push_back(r.true_kpa);
  }
  return ComputePressureMetrics(predicted, truth, eval.limits);
}

std::vector<Table1Row> Table1FromFiles(const std::string& dir, const std::vector<std::string>& models) {
  std::vector<Table1Row> rows;
  for (const std::string& m : models) {
    const std::string run_path = dir + "/runs/" + m + ".csv";
    const std::vector<RunRow> run = ReadRun(run_path);
    const double length = LengthAtRestFromComments(CsvTable::Read(run_path).comments());
    if (!std::isfinite(length) || length <= 0.0) {
      throw FileError(run_path, 1, 1, "missing the '# length_at_rest_mm=...' comment");
    }
    rows.push_back(MakeTable1Row(m, run, length, EvalMetrics(ReadEval(dir + "/eval/" + m + ".csv"))));
    const std::string test_path = dir + "/runs/test/" + m + ".csv";
    if (std::filesystem::exists(test_path)) {
      rows.back().test_position = SummariseDrive(ReadRun(test_path), length).truth;
      if (!rows.back().test_position) throw FileError(test_path, 1, 1, "no true_error_mm column");
    }
  }
  return rows;
}

}  // namespace softik
