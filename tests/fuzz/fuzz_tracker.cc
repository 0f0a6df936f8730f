// libFuzzer harness for Tracker import (hw/tracker_import.h): an exported
// table, optionally followed by a line "%%" and a schedule CSV. The first
// byte picks the options (bit 0: match by row, else by time; bit 1: Tracker
// units in m, else mm). Without a schedule, one is made from the table's
// own times. The table is merged as two views (x,z and y,z).
// Properties: any bytes give a table or an input Error naming the file; a
// merge gives one sample per schedule row, with finite tips, that writes
// and reads back as a samples file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/dataset.h"
#include "fuzz_util.h"
#include "hw/tracker_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softik;
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string_view schedule_text;
  const std::size_t split = text.find("\n%%\n");
  const bool has_schedule = split != std::string_view::npos;
  if (has_schedule) {
    schedule_text = text.substr(split + 4);
    text = text.substr(0, split + 1);
  }
  fuzz::ExpectInputErrorsOnly([&] { ParseViewAxes(text.substr(0, text.find('\n'))); });
  fuzz::ExpectInputErrorsOnly([&] {
    const TrackerTable table = ParseTrackerTable("front.txt", text);
    if (table.xy.size() != table.t_s.size() || table.xy.size() != table.lines.size() ||
        table.xy.empty()) {
      fuzz::Fail("a Tracker table with inconsistent columns");
    }
    std::vector<ScheduleRow> schedule;
    if (has_schedule) {
      schedule = ReadSchedule(fuzz::ScratchFile(schedule_text, "schedule.csv"));
    } else {
      for (std::size_t i = 0; i < table.xy.size(); ++i) {
        ScheduleRow s;
        s.pressures_kpa = Vec3(10.0 * static_cast<double>(i % 7), 0, 5);
        s.t_s = std::isfinite(table.t_s[i]) ? table.t_s[i] : static_cast<double>(i);
        s.has_time = true;
        s.line = static_cast<int>(i) + 2;
        schedule.push_back(s);
      }
    }
    TrackerImportOptions options;
    options.match = (mode & 1) ? TrackerImportOptions::Match::kRow : TrackerImportOptions::Match::kTime;
    options.scale_to_mm = (mode & 2) ? 1000.0 : 1.0;
    TrackerView front{table, ParseViewAxes("x,z")};
    TrackerView side{table, ParseViewAxes("-y,z")};
    side.table.path = "side.txt";
    const SampleFile merged = MergeTrackerViews({front, side}, schedule, options);
    if (merged.rows.size() != schedule.size()) fuzz::Fail("not one sample per schedule row");
    for (const SampleRow& r : merged.rows) {
      if (!r.tip_mm.allFinite()) fuzz::Fail("a merged tip that is not finite");
    }
    try {
      ReadSamples(fuzz::ScratchFile(FormatSamples(merged), "samples.csv"));
    } catch (const Error& e) {
      fuzz::Fail(std::string("merged samples do not read back: ") + e.what());
    }
  });
  return 0;
}
