#include "models/model_file.h"

#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <string_view>
#include <vector>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/version.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "models/inversion_model.h"
#include "models/spline_model.h"

namespace softik {
namespace {

using Loader = std::function<std::unique_ptr<InverseModel>(
    const nlohmann::json& body, const PressureLimits& limits, const std::string& path)>;

// Every model kind a file may hold.
const std::map<std::string, Loader>& Loaders() {
  static const std::map<std::string, Loader> loaders = {
      {"bp",
       [](const nlohmann::json& body, const PressureLimits& limits, const std::string& path)
           -> std::unique_ptr<InverseModel> { return BpInverseModel::FromBody(body, limits, path); }},
      {"analytical",
       [](const nlohmann::json& body, const PressureLimits& limits, const std::string& path)
           -> std::unique_ptr<InverseModel> {
         return AnalyticalInverseModel::FromBody(body, limits, path);
       }},
      {"inversion",
       [](const nlohmann::json& body, const PressureLimits& limits, const std::string& path)
           -> std::unique_ptr<InverseModel> {
         return InversionModel::FromBody(body, limits, path);
       }},
      {"bp-hysteresis",
       [](const nlohmann::json& body, const PressureLimits& limits, const std::string& path)
           -> std::unique_ptr<InverseModel> {
         return HysteresisModel::FromBody(body, limits, path);
       }},
      {"ensemble",
       [](const nlohmann::json& body, const PressureLimits& limits, const std::string& path)
           -> std::unique_ptr<InverseModel> { return EnsembleModel::FromBody(body, limits, path); }},
  };
  return loaders;
}

using ForwardLoader = std::function<std::unique_ptr<ForwardModel>(const nlohmann::json& body,
                                                                  const std::string& path)>;

// Every forward-model kind an inversion model may hold.
const std::map<std::string, ForwardLoader>& ForwardLoaders() {
  static const std::map<std::string, ForwardLoader> loaders = {
      {"analytical",
       [](const nlohmann::json& body, const std::string& path) -> std::unique_ptr<ForwardModel> {
         return AnalyticalForwardModel::FromBody(body, path);
       }},
      {"bp",
       [](const nlohmann::json& body, const std::string& path) -> std::unique_ptr<ForwardModel> {
         return BpForwardModel::FromBody(body, path);
       }},
      {"spline",
       [](const nlohmann::json& body, const std::string& path) -> std::unique_ptr<ForwardModel> {
         return SplineForwardModel::FromBody(body, path);
       }},
  };
  return loaders;
}

// 1-based line and column of byte `offset` in `text`.
void LineCol(const std::string& text, std::size_t offset, int* line, int* col) {
  *line = 1;
  *col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++*line;
      *col = 1;
    } else {
      ++*col;
    }
  }
}

// Finds where `text` stops being valid JSON: the byte offset at which the
// offending token starts (a syntax error or a number out of range, 1e999).
class JsonErrorLocator : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    found = true;
    overflow = ex.id == 406;
    if (overflow) {
      offset = position >= last_token.size() ? position - last_token.size() : 0;
    } else {
      offset = position > 0 ? position - 1 : 0;
    }
    return false;
  }
  bool found = false;
  bool overflow = false;
  std::size_t offset = 0;
};

// RFC 6901: '~' is written "~0" and '/' "~1" in a pointer's reference tokens.
std::string EscapePointerToken(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Finds the first key repeated within one object, as the JSON pointer of its
// second occurrence.
class DuplicateKeyFinder : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t&) override { return Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    Value();
    frames_.push_back({true, {}, "", 0});
    return true;
  }
  bool key(string_t& k) override {
    Frame& f = frames_.back();
    f.token = k;
    if (!f.keys.insert(k).second) {
      duplicate = Pointer();
      return false;
    }
    return true;
  }
  bool end_object() override {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    Value();
    frames_.push_back({false, {}, "", 0});
    return true;
  }
  bool end_array() override {
    frames_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }
  std::string duplicate;  // empty: none

 private:
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string token;  // current key, or the index of the current element
    std::size_t index;
  };
  // Called for every value: in an array it advances the element index.
  bool Value() {
    if (!frames_.empty() && !frames_.back().object) {
      frames_.back().token = std::to_string(frames_.back().index++);
    }
    return true;
  }
  std::string Pointer() const {
    std::string p;
    for (const Frame& f : frames_) p += "/" + EscapePointerToken(f.token);
    return p;
  }
  std::vector<Frame> frames_;
};

// The model file being read on this thread, for JsonPointer.
thread_local const nlohmann::json* g_model_root = nullptr;

class ModelRootScope {
 public:
  explicit ModelRootScope(const nlohmann::json& root) : saved_(g_model_root) { g_model_root = &root; }
  ~ModelRootScope() { g_model_root = saved_; }
  ModelRootScope(const ModelRootScope&) = delete;
  ModelRootScope& operator=(const ModelRootScope&) = delete;

 private:
  const nlohmann::json* saved_;
};

// The pointer from `at` to `node`, appended to *out; false when `node` is not
// within `at`.
bool FindPointer(const nlohmann::json& at, const nlohmann::json* node, std::string* out) {
  if (&at == node) return true;
  const std::size_t mark = out->size();
  if (at.is_object()) {
    for (auto it = at.begin(); it != at.end(); ++it) {
      *out += "/" + EscapePointerToken(it.key());
      if (FindPointer(it.value(), node, out)) return true;
      out->resize(mark);
    }
  } else if (at.is_array()) {
    for (std::size_t i = 0; i < at.size(); ++i) {
      *out += "/" + std::to_string(i);
      if (FindPointer(at[i], node, out)) return true;
      out->resize(mark);
    }
  }
  return false;
}

// Parses a model file's JSON; an input Error "path:line:col: ..." when it is
// not JSON, "path: ... repeats the key POINTER" when an object names a key
// twice (nlohmann would keep the last silently).
nlohmann::json ParseModelJson(const std::string& path, const std::string& text) {
  try {
    nlohmann::json j = nlohmann::json::parse(text);
    DuplicateKeyFinder dup;
    nlohmann::json::sax_parse(text, &dup);
    if (!dup.duplicate.empty()) {
      throw FileError(path, 0, 0, "model file: the key " + dup.duplicate +
                                      " appears twice in one object");
    }
    return j;
  } catch (const nlohmann::json::exception&) {
    JsonErrorLocator where;
    nlohmann::json::sax_parse(text, &where);
    int line = 1, col = 1;
    LineCol(text, where.offset, &line, &col);
    throw FileError(path, line, col,
                    where.overflow ? "not a valid model file (number out of range)"
                                   : "not a valid model file (JSON syntax error)");
  }
}

}  // namespace

std::unique_ptr<ForwardModel> LoadForwardModel(const std::string& kind, const nlohmann::json& body,
                                               const std::string& path) {
  const auto it = ForwardLoaders().find(kind);
  if (it == ForwardLoaders().end()) {
    throw FileError(path, 0, 0, "unknown forward model kind '" + kind + "'");
  }
  return it->second(body, path);
}

std::string JsonPointer(const nlohmann::json& node, const char* key) {
  std::string p;
  if (g_model_root != nullptr) FindPointer(*g_model_root, &node, &p);
  if (key != nullptr) p += "/" + EscapePointerToken(key);
  return p;
}

Error ModelFileError(const std::string& path, const nlohmann::json& node, const char* key,
                     const std::string& what) {
  return FileError(path, 0, 0, "model file: " + JsonPointer(node, key) + ": " + what);
}

const nlohmann::json& JsonMember(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.is_object()) throw ModelFileError(path, j, nullptr, "must be an object");
  if (!j.contains(key)) throw ModelFileError(path, j, key, "missing");
  return j.at(key);
}

double JsonNumber(const nlohmann::json& j, const char* key, const std::string& path) {
  const auto& v = JsonMember(j, key, path);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw ModelFileError(path, j, key, "must be a finite number");
  }
  return v.get<double>();
}

std::string FormatModel(const InverseModel& model, const Provenance& provenance) {
  nlohmann::ordered_json out;
  nlohmann::json body;
  model.SaveBody(&body);
  nlohmann::json options = nlohmann::json::object();
  if (!provenance.options_json.empty()) options = nlohmann::json::parse(provenance.options_json);
  out["format"] = "softik-model";
  out["format_version"] = kModelFormatVersion;
  out["kind"] = std::string(model.kind());
  out["name"] = model.name();
  out["limits"] = {{"min_kpa", model.limits().min_kpa}, {"max_kpa", model.limits().max_kpa}};
  out["provenance"] = {
      {"data_path", provenance.data_path},
      {"data_sha256", provenance.data_sha256},
      {"options", options},
      {"seed", provenance.seed},
      {"softik_version",
       provenance.softik_version.empty() ? std::string(kVersion) : provenance.softik_version},
      {"git_revision",
       provenance.git_revision.empty() ? std::string(GitRevision()) : provenance.git_revision},
  };
  out["model"] = body;
  // Paths need not be UTF-8: bytes that are not become U+FFFD.
  return out.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void SaveModel(const std::string& path, const InverseModel& model, const Provenance& provenance) {
  WriteFileAtomic(path, FormatModel(model, provenance));
}

LoadedModel LoadModel(const std::string& path) {
  const std::string text = ReadFileOrThrow(path);
  const nlohmann::json j = ParseModelJson(path, text);
  const ModelRootScope root(j);
  const auto format = j.is_object() ? j.find("format") : j.end();
  if (!j.is_object() || format == j.end() || !format->is_string() || *format != "softik-model") {
    throw FileError(path, 0, 0, "not a softik model file (no \"format\": \"softik-model\")");
  }
  const auto& version = JsonMember(j, "format_version", path);
  if (!version.is_number_integer() || version.get<long long>() < 1) {
    throw ModelFileError(path, j, "format_version", "must be an integer >= 1");
  }
  if (version.get<long long>() > kModelFormatVersion) {
    throw FileError(path, 0, 0,
                    "model file format version " + std::to_string(version.get<long long>()) +
                        " is newer than this softik reads (" +
                        std::to_string(kModelFormatVersion) + "); upgrade softik");
  }
  const auto& kind = JsonMember(j, "kind", path);
  if (!kind.is_string()) throw ModelFileError(path, j, "kind", "must be a string");
  const auto it = Loaders().find(kind.get<std::string>());
  if (it == Loaders().end()) {
    throw FileError(path, 0, 0, "unknown model kind '" + kind.get<std::string>() + "'");
  }
  const auto& lim = JsonMember(j, "limits", path);
  PressureLimits limits{JsonNumber(lim, "min_kpa", path), JsonNumber(lim, "max_kpa", path)};
  std::string why;
  if (!limits.IsPhysical(&why)) throw ModelFileError(path, lim, nullptr, why);

  LoadedModel out;
  try {
    if (j.contains("provenance") && j["provenance"].is_object()) {
      const auto& p = j["provenance"];
      // Optional members; present ones must have their type.
      const auto text = [&](const char* key) -> std::string {
        if (!p.contains(key)) return "";
        if (!p[key].is_string()) throw ModelFileError(path, p, key, "must be a string");
        return p[key].get<std::string>();
      };
      out.provenance.data_path = text("data_path");
      out.provenance.data_sha256 = text("data_sha256");
      if (p.contains("options")) out.provenance.options_json = p["options"].dump();
      if (p.contains("seed")) {
        if (!p["seed"].is_number_unsigned()) throw ModelFileError(path, p, "seed", "must be an integer >= 0");
        out.provenance.seed = p["seed"].get<std::uint64_t>();
      }
      out.provenance.softik_version = text("softik_version");
      out.provenance.git_revision = text("git_revision");
    }
    out.model = it->second(JsonMember(j, "model", path), limits, path);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, 0, 0, std::string("model file: malformed body: ") + e.what());
  } catch (const Error& e) {
    // A body the model's own constructor refuses (its parameters are
    // checked there too): name the file.
    const std::string what = e.what();
    if (what.rfind(path + ":", 0) == 0) throw;
    throw FileError(path, 0, 0, "model file: " + what);
  }
  return out;
}

}  // namespace softik
