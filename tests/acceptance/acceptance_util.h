// Helpers of the acceptance tests: they check the built `softik` executable
// against ../shared/spec/CLI.md and DATA.md from the outside, so they parse
// its CSV output with their own small reader (not softik's) and make their
// own data (a smooth synthetic actuator, not the simulated rig).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"

namespace softik::acceptance {

using testing::ReadText;
using testing::RunResult;
using testing::RunSoftik;
using testing::ScratchDir;
using testing::WriteText;

// A CSV file as softik writes it: '#' comments, one header, rows. Fields are
// split on ',' only (softik never quotes).
struct Csv {
  std::vector<std::string> comments;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int Col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
  // The number in column `name` of row `i`; fails the test when absent.
  double Num(std::size_t i, const std::string& name) const {
    const int c = Col(name);
    if (c < 0 || i >= rows.size()) {
      ADD_FAILURE() << "no column " << name << " or row " << i;
      return std::nan("");
    }
    return std::stod(rows[i][c]);
  }
  const std::string& Text(std::size_t i, const std::string& name) const {
    static const std::string none;
    const int c = Col(name);
    return c < 0 || i >= rows.size() ? none : rows[i][c];
  }
};

inline std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(',', start);
    out.push_back(line.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

// Parses softik's output: LF line ends, no blank lines, every row as wide as
// the header (a test failure otherwise).
inline Csv ParseCsv(const std::string& text) {
  Csv csv;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    EXPECT_NE(nl, std::string::npos) << "last line does not end in a newline";
    if (nl == std::string::npos) nl = text.size();
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line[0] == '#') {
      csv.comments.push_back(line);
      continue;
    }
    if (csv.header.empty()) {
      csv.header = SplitCommas(line);
      continue;
    }
    csv.rows.push_back(SplitCommas(line));
    EXPECT_EQ(csv.rows.back().size(), csv.header.size()) << line;
  }
  return csv;
}

inline Csv ReadCsv(const std::string& path) { return ParseCsv(ReadText(path)); }

inline nlohmann::json ParseJson(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    ADD_FAILURE() << "not one JSON object: " << text;
    return nlohmann::json::object();
  }
}

inline int CountLines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A successful run stays quiet on stderr (not a terminal: no progress).
#define EXPECT_RUN_OK(run)                                       \
  do {                                                           \
    const ::softik::testing::RunResult& run_result = (run);      \
    EXPECT_EQ(run_result.status, 0) << run_result.err;           \
    EXPECT_EQ(run_result.err, "") << "stderr of a successful run"; \
  } while (0)

// CLI.md: exit `status`, one line on stderr starting "softik: error: " and
// holding `needle` (a file:line:col, an option name), nothing on stdout.
inline void ExpectError(const RunResult& r, int status, const std::string& needle,
                        const std::string& what = "") {
  EXPECT_EQ(r.status, status) << what << ": " << r.err;
  EXPECT_EQ(r.err.rfind("softik: error: ", 0), 0u) << what << ": " << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << what << ": " << r.err;
  if (!r.err.empty()) {
    EXPECT_EQ(r.err.back(), '\n') << what;
  }
  EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": expected '" << needle << "' in " << r.err;
  EXPECT_EQ(r.out, "") << what;
}

// Every entry of `dir` (recursively), as relative paths: to see that a failed
// run left nothing behind, not even a temporary.
inline std::set<std::string> Listing(const std::filesystem::path& dir) {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    out.insert(std::filesystem::relative(e.path(), dir).string());
  }
  return out;
}

// SHA-256 of a file by coreutils' sha256sum (independent of softik's own).
inline std::string Sha256Sum(const std::string& path) {
  const std::string cmd = "sha256sum '" + path + "'";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return "";
  char buf[128] = {};
  const std::size_t n = std::fread(buf, 1, 64, p);
  ::pclose(p);
  return std::string(buf, n);
}

// ---- synthetic data ------------------------------------------------------

using V3 = std::array<double, 3>;

// The tip (mm) of a 200 mm constant-curvature actuator whose chambers (DATA.md
// angles 90, 210, 330 deg, 15 mm off the axis) lengthen by 0.1 %/kPa:
// pressurising chamber 1 bends the tip towards -y.
inline V3 SyntheticTip(const V3& p) {
  const double a[3] = {M_PI / 2, 7 * M_PI / 6, 11 * M_PI / 6};
  double ux = 0, uy = 0, lm = 0;
  for (int i = 0; i < 3; ++i) {
    const double l = 200.0 * (1.0 + 1e-3 * p[i]);
    ux += l * std::cos(a[i]);
    uy += l * std::sin(a[i]);
    lm += l / 3.0;
  }
  const double u = std::hypot(ux, uy);
  const double theta = 2.0 * u / (3.0 * 15.0);
  if (theta < 1e-12) return {0.0, 0.0, lm};
  const double r = lm * (1.0 - std::cos(theta)) / theta;
  return {-r * ux / u, -r * uy / u, lm * std::sin(theta) / theta};
}

inline std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// samples.csv of every combination of `levels` (kPa) in the three chambers,
// `repeats` rows each, with a deterministic +-0.05 mm wobble per repetition.
inline std::string GridCsv(const std::vector<double>& levels, int repeats) {
  std::string s = "# synthetic grid\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep\n";
  int n = 0;
  for (double p1 : levels) {
    for (double p2 : levels) {
      for (double p3 : levels) {
        for (int r = 0; r < repeats; ++r) {
          const V3 t = SyntheticTip({p1, p2, p3});
          const double w = 0.05 * std::sin(1.7 * ++n);
          s += Num(p1) + "," + Num(p2) + "," + Num(p3) + "," + Num(t[0] + w) + "," + Num(t[1] - w) +
               "," + Num(t[2] + w) + "," + std::to_string(r) + "\n";
        }
      }
    }
  }
  return s;
}

// An elongation run: p1 = p2 = p3 at each level, `repeats` rows each.
inline std::string ElongationCsv(const std::vector<double>& levels, int repeats) {
  std::string s = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep\n";
  for (double p : levels) {
    for (int r = 0; r < repeats; ++r) {
      const V3 t = SyntheticTip({p, p, p});
      s += Num(p) + "," + Num(p) + "," + Num(p) + ",0,0," + Num(t[2] + 0.02 * r) + "," +
           std::to_string(r) + "\n";
    }
  }
  return s;
}

// Targets inside the workspace, at its edge and far outside it (also huge but
// finite coordinates): every model must still write pressures within limits.
inline std::string FarTargetsCsv() {
  return "x_mm,y_mm,z_mm\n"
         "0,0,220\n"
         "5,-5,215\n"
         "0,0,200\n"
         "0,0,0\n"
         "1000,0,-50\n"
         "-300,300,600\n"
         "0,0,100000\n"
         "1e300,-1e300,1e300\n";
}

// Checks a predictions or run file: every commanded pressure within
// [lo, hi] kPa and every status one of DATA.md's three.
inline void ExpectPressuresWithin(const Csv& csv, double lo, double hi, const std::string& what) {
  ASSERT_GE(csv.Col("p1_kpa"), 0) << what;
  ASSERT_GE(csv.Col("status"), 0) << what;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    for (const char* c : {"p1_kpa", "p2_kpa", "p3_kpa"}) {
      const double p = csv.Num(i, c);
      EXPECT_TRUE(p >= lo && p <= hi) << what << " row " << i << " " << c << " = " << p
                                      << " outside [" << lo << ", " << hi << "]";
    }
    const std::string& s = csv.Text(i, "status");
    EXPECT_TRUE(s == "ok" || s == "clamped" || s == "unreachable") << what << " status " << s;
  }
}

}  // namespace softik::acceptance
