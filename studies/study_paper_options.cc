// PaperStudyOptions' checks and --quick, Table 1's models, and the "best"
// pointer `softik drive --model best` follows (studies/study_paper.h).
#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "studies/study_paper.h"

namespace softik {

namespace fs = std::filesystem;

const std::vector<std::string>& Table1Models() {
  static const std::vector<std::string> models = {"bp", "analytical", "inversion-bp",
                                                  "inversion-analytical"};
  return models;
}

bool PaperStudyOptions::IsValid(std::string* error) const {
  if (out_dir.empty()) {
    *error = "--out DIR is required";
    return false;
  }
  if (samples_path.empty() != elongation_path.empty()) {
    *error = "--data and --elongation go together (real rig data, no collection)";
    return false;
  }
  if (offline && samples_path.empty()) {
    *error = "an offline study needs recorded data: --data and --elongation";
    return false;
  }
  if (!grid_levels_kpa.empty() && grid_levels_kpa.size() < 2) {
    *error = "--levels: at least two pressure levels";
    return false;
  }
  for (double l : grid_levels_kpa) {
    if (!rig.limits.Contains(Vec3::Constant(l))) {
      *error = "--levels: level " + FormatDouble(l) + " kPa is outside the limits " +
               rig.limits.ToString();
      return false;
    }
  }
  if (grid_repeats < 1 || grid_repeats > 100 || elongation_repeats < 1 ||
      elongation_repeats > 100) {
    *error = "--grid-repeats and --elongation-repeats must be in [1, 100]";
    return false;
  }
  if (threads < 0) {
    *error = "--threads must be >= 0";
    return false;
  }
  if (!(validation_fraction > 0.0 && validation_fraction <= 0.5)) {
    *error = "--validation must be in (0, 0.5]";
    return false;
  }
  if (std::find(lr.trainers.begin(), lr.trainers.end(), "gd") == lr.trainers.end()) {
    *error = "the learning-rate sweep needs the gd trainer";
    return false;
  }
  std::string why;
  if (!rig.limits.IsValid(&why) || !hidden.IsValid(&why) || !lr.IsValid(&why) ||
      !training.IsValid(&why) || !figure8.IsValid(&why) || !drive.IsValid(&why) ||
      !beyond.IsValid(&why)) {
    *error = why;
    return false;
  }
  return true;
}

void PaperStudyOptions::MakeQuick() {
  hidden.from = 11;
  hidden.to = 13;
  hidden.repeats = 3;
  lr.lrs = {0.001, 0.01, 0.1};
  training.max_iterations = 150;
  figure8.waypoints = 21;
  grid_repeats = 2;
  elongation_repeats = 2;
  beyond.MakeQuick();
}

std::string DefaultPointerPath() {
  const auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v != nullptr ? std::string(v) : std::string();
  };
  if (const std::string s = env("SOFTIK_STATE_DIR"); !s.empty()) return s + "/last-study";
  if (const std::string s = env("XDG_STATE_HOME"); !s.empty()) return s + "/softik/last-study";
  if (const std::string s = env("HOME"); !s.empty()) return s + "/.local/state/softik/last-study";
  return "";
}

std::string ResolveModelPath(const std::string& spec, const std::string& pointer_path) {
  std::error_code ec;
  if (spec == "best") {
    if (pointer_path.empty() || !fs::exists(pointer_path, ec)) {
      throw InputError("--model best: no study has chosen a model yet (no pointer file " +
                       (pointer_path.empty() ? std::string("(no HOME)") : pointer_path) +
                       "); run `softik study paper --out DIR` first, or pass --model DIR");
    }
    std::string dir = ReadFileOrThrow(pointer_path);
    while (!dir.empty() && (dir.back() == '\n' || dir.back() == '\r')) dir.pop_back();
    const std::string best = dir + "/best.json";
    if (!fs::exists(best, ec)) {
      throw InputError("--model best: the last study (" + dir + ", from " + pointer_path +
                       ") has no best.json any more");
    }
    return best;
  }
  if (fs::is_directory(spec, ec)) {
    const std::string best = spec + "/best.json";
    if (!fs::exists(best, ec))
      throw InputError("--model " + spec + ": no best.json in that directory");
    return best;
  }
  return spec;
}

}  // namespace softik
