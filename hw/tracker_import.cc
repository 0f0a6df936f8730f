#include "hw/tracker_import.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"

namespace softik {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

struct Field {
  std::string text;
  int col = 1;
};

std::vector<Field> SplitFields(std::string_view line, char delimiter) {
  std::vector<Field> out;
  if (delimiter == ' ') {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\r')) ++i;
      if (i == line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\r') ++j;
      out.push_back({std::string(line.substr(i, j - i)), static_cast<int>(i) + 1});
      i = j;
    }
    return out;
  }
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    const std::string_view raw = line.substr(start, end == std::string_view::npos ? end : end - start);
    std::size_t lead = 0;
    while (lead < raw.size() && (raw[lead] == ' ' || raw[lead] == '\t')) ++lead;
    out.push_back({std::string(Trim(raw)), static_cast<int>(start + lead) + 1});
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return out;
}

char DetectDelimiter(std::string_view header) {
  if (header.find('\t') != std::string_view::npos) return '\t';
  if (header.find(';') != std::string_view::npos) return ';';
  if (header.find(',') != std::string_view::npos) return ',';
  return ' ';
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A number, or NaN for an empty field; false for anything else.
bool ParseNumber(std::string text, bool decimal_comma, double* value) {
  if (text.empty()) {
    *value = kNaN;
    return true;
  }
  if (decimal_comma) std::replace(text.begin(), text.end(), ',', '.');
  if (text.front() == '+') text.erase(0, 1);
  const char* b = text.data();
  const char* e = b + text.size();
  auto [ptr, ec] = std::from_chars(b, e, *value);
  return ec == std::errc() && ptr == e && std::isfinite(*value);
}

}  // namespace

TrackerTable ReadTrackerTable(const std::string& path) {
  return ParseTrackerTable(path, ReadFileOrThrow(path));
}

TrackerTable ParseTrackerTable(const std::string& path, std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t nl = text.find('\n', start);
    std::string_view line = text.substr(start, nl == std::string_view::npos ? nl : nl - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  TrackerTable t;
  t.path = path;
  std::size_t i = 0;
  while (i < lines.size() && Trim(lines[i]).empty()) ++i;
  if (i == lines.size()) throw FileError(path, 0, 0, "empty Tracker table");
  t.track_name = std::string(Trim(lines[i]));
  ++i;
  while (i < lines.size() && Trim(lines[i]).empty()) ++i;
  if (i == lines.size()) {
    throw FileError(path, static_cast<int>(i), 0,
                    "no column names after the track name (expected e.g. t, x, y)");
  }
  const int header_line = static_cast<int>(i) + 1;
  t.delimiter = DetectDelimiter(lines[i]);
  const std::vector<Field> header = SplitFields(lines[i], t.delimiter);
  int col_t = -1, col_x = -1, col_y = -1;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string name = Lower(header[c].text);
    if (name == "t" && col_t < 0) col_t = static_cast<int>(c);
    if (name == "x" && col_x < 0) col_x = static_cast<int>(c);
    if (name == "y" && col_y < 0) col_y = static_cast<int>(c);
  }
  if (col_x < 0 || col_y < 0) {
    throw FileError(path, header_line, 1,
                    std::string("missing column '") + (col_x < 0 ? "x" : "y") +
                        "' (the second line must name the columns, e.g. t, x, y)");
  }
  t.has_time = col_t >= 0;
  const bool decimal_comma = t.delimiter != ',';
  for (++i; i < lines.size(); ++i) {
    if (Trim(lines[i]).empty()) continue;
    const int line_no = static_cast<int>(i) + 1;
    std::vector<Field> f = SplitFields(lines[i], t.delimiter);
    // Tracker leaves trailing fields empty for unmarked frames.
    if (t.delimiter == ' ' && f.size() < header.size()) {
      throw FileError(path, line_no, 1,
                      "expected " + std::to_string(header.size()) + " fields, found " +
                          std::to_string(f.size()));
    }
    if (f.size() > header.size()) {
      throw FileError(path, line_no, f[header.size()].col,
                      "expected " + std::to_string(header.size()) + " fields, found " +
                          std::to_string(f.size()));
    }
    f.resize(header.size(), Field{"", static_cast<int>(lines[i].size()) + 1});
    double v[3] = {kNaN, kNaN, kNaN};
    const int cols[3] = {col_t, col_x, col_y};
    for (int k = 0; k < 3; ++k) {
      if (cols[k] < 0) continue;
      const Field& field = f[static_cast<std::size_t>(cols[k])];
      if (!ParseNumber(field.text, decimal_comma, &v[k])) {
        throw FileError(path, line_no, field.col,
                        "'" + header[static_cast<std::size_t>(cols[k])].text + "' is not a number: '" +
                            field.text + "'");
      }
    }
    t.t_s.push_back(v[0]);
    t.xy.emplace_back(v[1], v[2]);
    t.lines.push_back(line_no);
  }
  if (t.xy.empty()) throw FileError(path, 0, 0, "the Tracker table has no rows");
  return t;
}

ViewAxes ParseViewAxes(std::string_view text, std::string_view what) {
  auto fail = [&]() -> ViewAxes {
    throw InputError(std::string(what) + ": expected two signed rig axes like 'x,z' or '-y,z', got '" +
                     std::string(text) + "'");
  };
  const auto comma = text.find(',');
  if (comma == std::string_view::npos) return fail();
  auto axis = [&](std::string_view s, int* a, double* sign) {
    s = Trim(s);
    *sign = 1.0;
    if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
      *sign = s[0] == '-' ? -1.0 : 1.0;
      s.remove_prefix(1);
    }
    if (s == "x" || s == "X") *a = 0;
    else if (s == "y" || s == "Y") *a = 1;
    else if (s == "z" || s == "Z") *a = 2;
    else return false;
    return true;
  };
  ViewAxes v;
  if (!axis(text.substr(0, comma), &v.horizontal_axis, &v.horizontal_sign) ||
      !axis(text.substr(comma + 1), &v.vertical_axis, &v.vertical_sign) ||
      v.horizontal_axis == v.vertical_axis) {
    return fail();
  }
  return v;
}

std::vector<ScheduleRow> ReadSchedule(const std::string& path, const PressureLimits& limits) {
  CsvReader table(path);
  const int c1 = table.Require("p1_kpa"), c2 = table.Require("p2_kpa"), c3 = table.Require("p3_kpa");
  const int ct = table.Find("t_s"), cr = table.Find("rep");
  std::vector<ScheduleRow> rows;
  for (CsvReader::Row r; table.Next(&r);) {
    ScheduleRow s;
    s.pressures_kpa = Vec3(table.Number(r, c1), table.Number(r, c2), table.Number(r, c3));
    for (const int c : {c1, c2, c3}) {
      const double p = table.Number(r, c);
      if (p < limits.min_kpa || p > limits.max_kpa) {
        throw FileError(path, r.line, r.cols[c],
                        "column '" + table.header()[c] + "': " + FormatDouble(p) +
                            " kPa is outside the limits " + limits.ToString() +
                            " kPa (--limits)");
      }
    }
    if (ct >= 0) {
      s.t_s = table.Number(r, ct);
      s.has_time = true;
    }
    if (cr >= 0) {
      s.rep = table.Integer(r, cr);
      s.has_rep = true;
    }
    s.line = r.line;
    rows.push_back(s);
  }
  if (rows.empty()) throw FileError(path, 0, 0, "the schedule has no rows");
  return rows;
}

bool TrackerImportOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(max_dt_s > 0) || !std::isfinite(max_dt_s)) return fail("--max-dt-s must be > 0");
  if (!(scale_to_mm > 0) || !std::isfinite(scale_to_mm)) return fail("--scale-mm must be > 0");
  if (!origin_mm.allFinite()) return fail("--origin-mm must be finite");
  return true;
}

SampleFile MergeTrackerViews(const std::vector<TrackerView>& views,
                             const std::vector<ScheduleRow>& schedule,
                             const TrackerImportOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("import tracker: " + why);
  if (views.empty()) throw InputError("import tracker: give at least one view (--view)");
  std::array<int, 3> seen{0, 0, 0};
  for (const TrackerView& v : views) {
    ++seen[static_cast<std::size_t>(v.axes.horizontal_axis)];
    ++seen[static_cast<std::size_t>(v.axes.vertical_axis)];
  }
  for (int a = 0; a < 3; ++a) {
    if (seen[static_cast<std::size_t>(a)] == 0) {
      throw InputError(std::string("import tracker: no view measures the rig's ") + "xyz"[a] +
                       " axis (check --axes)");
    }
  }
  const bool by_time = options.match == TrackerImportOptions::Match::kTime;
  for (const TrackerView& v : views) {
    if (by_time && !v.table.has_time) {
      throw FileError(v.table.path, 0, 0, "no 't' column: match by row (--match row)");
    }
    if (!by_time && v.table.xy.size() != schedule.size()) {
      throw FileError(v.table.path, 0, 0,
                      std::to_string(v.table.xy.size()) + " rows, but the schedule has " +
                          std::to_string(schedule.size()) + " (matching by row)");
    }
  }
  SampleFile out;
  out.comments.push_back("source: Tracker import of " + std::to_string(views.size()) + " view(s)");
  for (const TrackerView& v : views) {
    out.comments.push_back("view: " + v.table.path + " track '" + v.table.track_name + "'");
  }
  for (std::size_t r = 0; r < schedule.size(); ++r) {
    const ScheduleRow& s = schedule[r];
    if (by_time && !s.has_time) {
      throw InputError("import tracker: the schedule has no t_s column: match by row (--match row)");
    }
    Vec3 sum = Vec3::Zero();
    Vec3 count = Vec3::Zero();
    for (const TrackerView& v : views) {
      std::size_t k = r;
      if (by_time) {
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < v.table.xy.size(); ++j) {
          if (!v.table.xy[j].allFinite() || !std::isfinite(v.table.t_s[j])) continue;
          const double dt = std::abs(v.table.t_s[j] - s.t_s);
          if (dt < best) {
            best = dt;
            k = j;
          }
        }
        if (!(best <= options.max_dt_s)) {
          throw FileError(v.table.path, 0, 0,
                          "no marked frame within " + FormatDouble(options.max_dt_s) +
                              " s of t = " + FormatDouble(s.t_s) + " s (schedule line " +
                              std::to_string(s.line) + ")");
        }
      } else if (!v.table.xy[k].allFinite()) {
        throw FileError(v.table.path, v.table.lines[k], 0,
                        "the frame is not marked (empty x or y), so rows would not line up");
      }
      const Eigen::Vector2d& xy = v.table.xy[k];
      sum[v.axes.horizontal_axis] += v.axes.horizontal_sign * xy.x() * options.scale_to_mm;
      count[v.axes.horizontal_axis] += 1;
      sum[v.axes.vertical_axis] += v.axes.vertical_sign * xy.y() * options.scale_to_mm;
      count[v.axes.vertical_axis] += 1;
    }
    SampleRow row;
    row.pressures_kpa = s.pressures_kpa;
    row.tip_mm = options.origin_mm + sum.cwiseQuotient(count);
    if (s.has_rep) row.rep = s.rep;
    if (s.has_time) row.t_s = s.t_s;
    out.rows.push_back(row);
  }
  return out;
}

}  // namespace softik
