// Import of the coordinate tables that Tracker (the video-analysis program the
// paper used) exports: a first line with the track's name, a line of column
// names (t, x, y, ...), then rows, delimited by tab, comma, semicolon or
// spaces. One table per camera view is merged with the commanded pressures
// into DATA.md samples (`softik import tracker`).
//
//   TrackerView a{ReadTrackerTable("front.txt"), ParseViewAxes("x,z")};
//   TrackerView b{ReadTrackerTable("side.txt"), ParseViewAxes("y,z")};
//   SampleFile s = MergeTrackerViews({a, b}, ReadSchedule("pressures.csv"), {});
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "core/dataset.h"
#include "core/types.h"

namespace softik {

struct TrackerTable {
  std::string path;
  std::string track_name;         // the first line
  char delimiter = '\t';          // as detected; ' ' means runs of spaces
  bool has_time = false;          // a t column was present
  std::vector<double> t_s;        // NaN where absent
  std::vector<Eigen::Vector2d> xy;  // NaN where the frame was not marked
  std::vector<int> lines;         // 1-based line of each row
};
// Reads an exported table. Columns are found by name (t, x, y; any case;
// others ignored); a decimal comma is read when the delimiter is not a
// comma. Throws an input Error naming file, line and column.
TrackerTable ReadTrackerTable(const std::string& path);
TrackerTable ParseTrackerTable(const std::string& path, std::string_view text);

// Which rig axis a view's horizontal (Tracker's x) and vertical (Tracker's
// y) coordinates measure, with their signs: "x,z", "-y,z", ...
struct ViewAxes {
  int horizontal_axis = 0;  // 0 x, 1 y, 2 z
  double horizontal_sign = 1.0;
  int vertical_axis = 2;
  double vertical_sign = 1.0;
};
// Throws an input Error naming `what` for anything but two distinct signed axes.
ViewAxes ParseViewAxes(std::string_view text, std::string_view what = "--axes");

struct TrackerView {
  TrackerTable table;
  ViewAxes axes;
};

// What was commanded, one row per measurement (a samples-like CSV with
// p1_kpa, p2_kpa, p3_kpa and optionally t_s and rep; other columns ignored).
struct ScheduleRow {
  Vec3 pressures_kpa = Vec3::Zero();
  double t_s = 0.0;
  bool has_time = false;
  long rep = 0;
  bool has_rep = false;
  int line = 0;
};
// Every commanded pressure must be within `limits` (DATA.md: nothing outside
// them is ever commanded), else an input Error naming file:line:col.
std::vector<ScheduleRow> ReadSchedule(const std::string& path,
                                      const PressureLimits& limits = PressureLimits{});

struct TrackerImportOptions {
  enum class Match { kTime, kRow };
  Match match = Match::kTime;     // nearest frame in time, or row i with row i
  double max_dt_s = 0.05;         // time matching: no frame this close is an error
  double scale_to_mm = 1.0;       // Tracker's unit in mm: 1000 for m, 10 for cm
  Vec3 origin_mm = Vec3::Zero();  // the rig point at Tracker's origin
  bool IsValid(std::string* error) const;
};

// One sample per schedule row: the tip's coordinates from the views (a rig
// axis seen by two views is averaged), scaled and offset. Throws an input
// Error when an axis is seen by no view, or a row has no matching frame.
SampleFile MergeTrackerViews(const std::vector<TrackerView>& views,
                             const std::vector<ScheduleRow>& schedule,
                             const TrackerImportOptions& options);

}  // namespace softik
