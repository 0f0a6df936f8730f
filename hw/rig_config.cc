#include "hw/rig_config.h"

#include <cmath>
#include <functional>
#include <map>
#include <numbers>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/types.h"

namespace softik {
namespace {

using nlohmann::json;

bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }
bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

// 1-based line and column of byte offset `pos` in `text`.
void LineCol(std::string_view text, std::size_t pos, int* line, int* col) {
  *line = 1;
  *col = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++*line;
      *col = 1;
    } else {
      ++*col;
    }
  }
}

// Where the key path (e.g. {"geometry", "body_length_mm"}) is spelt in `text`:
// each key searched after the previous one. Good enough to point a user at
// the offending entry of a small hand-written file.
std::size_t LocateKey(std::string_view text, const std::vector<std::string>& keys) {
  std::size_t pos = 0, found = 0;
  for (const std::string& k : keys) {
    const std::size_t at = text.find("\"" + k + "\"", pos);
    if (at == std::string_view::npos) return found;
    found = at;
    pos = at + k.size() + 2;
  }
  return found;
}

class Parser {
 public:
  Parser(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  [[noreturn]] void Throw(const std::vector<std::string>& keys, const std::string& message) const {
    int line, col;
    LineCol(text_, LocateKey(text_, keys), &line, &col);
    throw FileError(path_, line, col, message);
  }
  std::string Name(const std::vector<std::string>& keys) const {
    std::string s;
    for (const auto& k : keys) s += (s.empty() ? "" : ".") + k;
    return s;
  }
  double Number(const json& v, const std::vector<std::string>& keys) const {
    if (!v.is_number()) Throw(keys, Name(keys) + ": expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Throw(keys, Name(keys) + ": not finite");
    return d;
  }
  std::int64_t Integer(const json& v, const std::vector<std::string>& keys) const {
    if (!v.is_number_integer()) Throw(keys, Name(keys) + ": expected an integer");
    return v.get<std::int64_t>();
  }
  std::vector<double> Numbers(const json& v, const std::vector<std::string>& keys) const {
    if (!v.is_array()) Throw(keys, Name(keys) + ": expected an array of numbers");
    std::vector<double> out;
    for (const json& e : v) out.push_back(Number(e, keys));
    return out;
  }

 private:
  std::string path_;
  std::string_view text_;
};

using Setter = std::function<void(const json&, const std::vector<std::string>&)>;

}  // namespace

double RigGeometry::chamber_area_mm2() const {
  return std::numbers::pi * chamber_radius_mm * chamber_radius_mm;
}

double RigGeometry::body_area_mm2() const {
  return std::numbers::pi * body_radius_mm * body_radius_mm - 3.0 * chamber_area_mm2();
}

bool RigConfig::IsValid(std::string* error) const {
  const RigGeometry& g = geometry;
  if (!Positive(g.body_length_mm)) return Fail(error, "geometry.body_length_mm must be > 0");
  if (!NonNegative(g.cap_length_mm)) return Fail(error, "geometry.cap_length_mm must be >= 0");
  if (!Positive(g.body_radius_mm)) return Fail(error, "geometry.body_radius_mm must be > 0");
  if (!Positive(g.chamber_radius_mm)) return Fail(error, "geometry.chamber_radius_mm must be > 0");
  if (!Positive(g.chamber_offset_mm)) return Fail(error, "geometry.chamber_offset_mm must be > 0");
  if (g.chamber_offset_mm + g.chamber_radius_mm >= g.body_radius_mm) {
    return Fail(error, "geometry: chambers must lie inside the body "
                       "(chamber_offset_mm + chamber_radius_mm < body_radius_mm)");
  }
  // Neighbouring chambers 120 deg apart must not overlap.
  if (2.0 * g.chamber_radius_mm >= std::sqrt(3.0) * g.chamber_offset_mm) {
    return Fail(error, "geometry: chambers overlap (2 chamber_radius_mm >= sqrt(3) chamber_offset_mm)");
  }
  for (double a : g.chamber_angles_deg) {
    if (!std::isfinite(a)) return Fail(error, "geometry.chamber_angles_deg must be finite");
  }
  const RigMaterial& m = material;
  if (!Positive(m.yeoh_c1_mpa)) return Fail(error, "material.yeoh_c1_mpa must be > 0");
  if (!NonNegative(m.yeoh_c2_mpa) || !NonNegative(m.yeoh_c3_mpa)) {
    return Fail(error, "material.yeoh_c2_mpa and yeoh_c3_mpa must be >= 0 (strain-stiffening)");
  }
  if (!NonNegative(m.density_kg_m3)) return Fail(error, "material.density_kg_m3 must be >= 0");
  if (!NonNegative(m.cap_mass_g)) return Fail(error, "material.cap_mass_g must be >= 0");
  if (!NonNegative(m.gravity_m_s2)) return Fail(error, "material.gravity_m_s2 must be >= 0");
  const RigBuild& b = build;
  if (!NonNegative(b.area_spread_pct) || b.area_spread_pct > 20.0) {
    return Fail(error, "build.area_spread_pct must be in [0, 20]");
  }
  if (!NonNegative(b.stiffness_spread_pct) || b.stiffness_spread_pct > 20.0) {
    return Fail(error, "build.stiffness_spread_pct must be in [0, 20]");
  }
  if (!NonNegative(b.angle_min_deg) || !NonNegative(b.angle_max_deg) ||
      b.angle_min_deg > b.angle_max_deg || b.angle_max_deg > 20.0) {
    return Fail(error, "build: need 0 <= angle_min_deg <= angle_max_deg <= 20");
  }
  const RigPressure& p = pressure;
  if (p.play_widths_kpa.size() != p.play_weights.size()) {
    return Fail(error, "pressure.play_widths_kpa and play_weights must have the same length");
  }
  double weight_sum = 0.0;
  for (std::size_t j = 0; j < p.play_widths_kpa.size(); ++j) {
    if (!NonNegative(p.play_widths_kpa[j]) || p.play_widths_kpa[j] > 50.0) {
      return Fail(error, "pressure.play_widths_kpa must be in [0, 50]");
    }
    if (!NonNegative(p.play_weights[j])) return Fail(error, "pressure.play_weights must be >= 0");
    weight_sum += p.play_weights[j];
  }
  if (!p.play_weights.empty() && std::abs(weight_sum - 1.0) > 1e-9) {
    return Fail(error, "pressure.play_weights must sum to 1");
  }
  if (!NonNegative(p.ripple_kpa) || p.ripple_kpa > 50.0) {
    return Fail(error, "pressure.ripple_kpa must be in [0, 50]");
  }
  if (!NonNegative(p.sensor_noise_kpa)) return Fail(error, "pressure.sensor_noise_kpa must be >= 0");
  if (!std::isfinite(p.min_kpa) || !std::isfinite(p.max_kpa) || !(p.min_kpa < p.max_kpa) ||
      p.min_kpa < kLowestLimitKpa || p.max_kpa > kHighestLimitKpa) {
    return Fail(error, "pressure: need " + FormatDouble(kLowestLimitKpa) + " <= min_kpa < max_kpa <= " +
                           FormatDouble(kHighestLimitKpa));
  }
  if (!NonNegative(camera.noise_mm)) return Fail(error, "camera.noise_mm must be >= 0");
  if (!NonNegative(timing.settle_s) || !NonNegative(timing.measure_s)) {
    return Fail(error, "timing.settle_s and measure_s must be >= 0");
  }
  if (solver.elements < 4 || solver.elements > 400) {
    return Fail(error, "solver.elements must be in [4, 400]");
  }
  if (solver.max_iterations < 1 || solver.max_iterations > 1000) {
    return Fail(error, "solver.max_iterations must be in [1, 1000]");
  }
  if (!Positive(solver.moment_tol_nmm) || !Positive(solver.force_tol_n)) {
    return Fail(error, "solver.moment_tol_nmm and force_tol_n must be > 0");
  }
  return true;
}

RigConfig RigConfig::Symmetric() const {
  RigConfig c = *this;
  c.build.area_spread_pct = 0.0;
  c.build.stiffness_spread_pct = 0.0;
  c.build.angle_min_deg = 0.0;
  c.build.angle_max_deg = 0.0;
  return c;
}

RigConfig ParseRigConfig(const std::string& path, std::string_view text) {
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    int line, col;
    LineCol(text, e.byte == 0 ? 0 : e.byte - 1, &line, &col);
    std::string what = e.what();
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    const std::size_t colon = what.find(": ");
    throw FileError(path, line, col,
                    "malformed JSON: " + (colon == std::string::npos ? what : what.substr(colon + 2)));
  }
  Parser parser(path, text);
  if (!root.is_object()) parser.Throw({}, "expected a JSON object");

  RigConfig c;
  using Keys = std::vector<std::string>;
  auto num = [&](double* out) {
    return Setter([&parser, out](const json& v, const Keys& k) { *out = parser.Number(v, k); });
  };
  auto nums = [&](std::vector<double>* out) {
    return Setter([&parser, out](const json& v, const Keys& k) { *out = parser.Numbers(v, k); });
  };
  auto integer = [&](int* out) {
    return Setter([&parser, out](const json& v, const Keys& k) {
      const std::int64_t i = parser.Integer(v, k);
      if (i < -1000000 || i > 1000000) parser.Throw(k, parser.Name(k) + ": out of range");
      *out = static_cast<int>(i);
    });
  };
  const std::map<std::string, std::map<std::string, Setter>> table = {
      {"geometry",
       {{"body_length_mm", num(&c.geometry.body_length_mm)},
        {"cap_length_mm", num(&c.geometry.cap_length_mm)},
        {"body_radius_mm", num(&c.geometry.body_radius_mm)},
        {"chamber_offset_mm", num(&c.geometry.chamber_offset_mm)},
        {"chamber_radius_mm", num(&c.geometry.chamber_radius_mm)},
        {"chamber_angles_deg", Setter([&](const json& v, const Keys& k) {
           const std::vector<double> a = parser.Numbers(v, k);
           if (a.size() != 3) parser.Throw(k, parser.Name(k) + ": expected 3 angles");
           for (int i = 0; i < 3; ++i) c.geometry.chamber_angles_deg[i] = a[i];
         })}}},
      {"material",
       {{"yeoh_c1_mpa", num(&c.material.yeoh_c1_mpa)},
        {"yeoh_c2_mpa", num(&c.material.yeoh_c2_mpa)},
        {"yeoh_c3_mpa", num(&c.material.yeoh_c3_mpa)},
        {"density_kg_m3", num(&c.material.density_kg_m3)},
        {"cap_mass_g", num(&c.material.cap_mass_g)},
        {"gravity_m_s2", num(&c.material.gravity_m_s2)}}},
      {"build",
       {{"seed", Setter([&](const json& v, const Keys& k) {
           if (!v.is_number_unsigned()) parser.Throw(k, parser.Name(k) + ": expected an integer >= 0");
           c.build.seed = v.get<std::uint64_t>();
         })},
        {"area_spread_pct", num(&c.build.area_spread_pct)},
        {"stiffness_spread_pct", num(&c.build.stiffness_spread_pct)},
        {"angle_min_deg", num(&c.build.angle_min_deg)},
        {"angle_max_deg", num(&c.build.angle_max_deg)}}},
      {"pressure",
       {{"play_widths_kpa", nums(&c.pressure.play_widths_kpa)},
        {"play_weights", nums(&c.pressure.play_weights)},
        {"ripple_kpa", num(&c.pressure.ripple_kpa)},
        {"sensor_noise_kpa", num(&c.pressure.sensor_noise_kpa)},
        {"min_kpa", num(&c.pressure.min_kpa)},
        {"max_kpa", num(&c.pressure.max_kpa)}}},
      {"camera", {{"noise_mm", num(&c.camera.noise_mm)}}},
      {"timing", {{"settle_s", num(&c.timing.settle_s)}, {"measure_s", num(&c.timing.measure_s)}}},
      {"solver",
       {{"elements", integer(&c.solver.elements)},
        {"max_iterations", integer(&c.solver.max_iterations)},
        {"moment_tol_nmm", num(&c.solver.moment_tol_nmm)},
        {"force_tol_n", num(&c.solver.force_tol_n)}}},
  };
  for (const auto& [section, value] : root.items()) {
    const auto s = table.find(section);
    if (s == table.end()) parser.Throw({section}, "unknown key '" + section + "'");
    if (!value.is_object()) parser.Throw({section}, section + ": expected an object");
    for (const auto& [key, v] : value.items()) {
      const auto setter = s->second.find(key);
      if (setter == s->second.end()) {
        parser.Throw({section, key}, "unknown key '" + section + "." + key + "'");
      }
      setter->second(v, {section, key});
    }
  }
  std::string error;
  if (!c.IsValid(&error)) {
    // Point at the section the violated constraint names, if it is in the file.
    const std::string section = error.substr(0, error.find_first_of(".:"));
    std::size_t at = text.find("\"" + section + "\"");
    int line = 1, col = 1;
    if (at != std::string_view::npos) LineCol(text, at, &line, &col);
    throw FileError(path, line, col, error);
  }
  return c;
}

RigConfig LoadRigConfig(const std::string& path) {
  return ParseRigConfig(path, ReadFileOrThrow(path));
}

std::string RigConfigToJson(const RigConfig& c) {
  nlohmann::ordered_json j;
  const auto& g = c.geometry;
  j["geometry"] = {{"body_length_mm", g.body_length_mm},
                   {"cap_length_mm", g.cap_length_mm},
                   {"body_radius_mm", g.body_radius_mm},
                   {"chamber_offset_mm", g.chamber_offset_mm},
                   {"chamber_radius_mm", g.chamber_radius_mm},
                   {"chamber_angles_deg", g.chamber_angles_deg}};
  const auto& m = c.material;
  j["material"] = {{"yeoh_c1_mpa", m.yeoh_c1_mpa},     {"yeoh_c2_mpa", m.yeoh_c2_mpa},
                   {"yeoh_c3_mpa", m.yeoh_c3_mpa},     {"density_kg_m3", m.density_kg_m3},
                   {"cap_mass_g", m.cap_mass_g},       {"gravity_m_s2", m.gravity_m_s2}};
  const auto& b = c.build;
  j["build"] = {{"seed", b.seed},
                {"area_spread_pct", b.area_spread_pct},
                {"stiffness_spread_pct", b.stiffness_spread_pct},
                {"angle_min_deg", b.angle_min_deg},
                {"angle_max_deg", b.angle_max_deg}};
  const auto& p = c.pressure;
  j["pressure"] = {{"play_widths_kpa", p.play_widths_kpa},
                   {"play_weights", p.play_weights},
                   {"ripple_kpa", p.ripple_kpa},
                   {"sensor_noise_kpa", p.sensor_noise_kpa},
                   {"min_kpa", p.min_kpa},
                   {"max_kpa", p.max_kpa}};
  j["camera"] = {{"noise_mm", c.camera.noise_mm}};
  j["timing"] = {{"settle_s", c.timing.settle_s}, {"measure_s", c.timing.measure_s}};
  j["solver"] = {{"elements", c.solver.elements},
                 {"max_iterations", c.solver.max_iterations},
                 {"moment_tol_nmm", c.solver.moment_tol_nmm},
                 {"force_tol_n", c.solver.force_tol_n}};
  return j.dump(2) + "\n";
}

}  // namespace softik
