#include "models/model_file.h"

#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/version.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "models/inversion_model.h"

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

// Parses a model file's JSON; an input Error "path:line:col: ..." when it is
// not JSON.
nlohmann::json ParseModelJson(const std::string& path, const std::string& text) {
  try {
    return nlohmann::json::parse(text);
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

const nlohmann::json& JsonMember(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) {
    throw FileError(path, 0, 0, std::string("model file: missing '") + key + "'");
  }
  return j.at(key);
}

double JsonNumber(const nlohmann::json& j, const char* key, const std::string& path) {
  const auto& v = JsonMember(j, key, path);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw FileError(path, 0, 0, std::string("model file: '") + key + "' must be a finite number");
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
  if (!j.is_object() || j.value("format", std::string()) != "softik-model") {
    throw FileError(path, 0, 0, "not a softik model file (no \"format\": \"softik-model\")");
  }
  const auto& version = JsonMember(j, "format_version", path);
  if (!version.is_number_integer() || version.get<long long>() < 1) {
    throw FileError(path, 0, 0, "model file: 'format_version' must be an integer >= 1");
  }
  if (version.get<long long>() > kModelFormatVersion) {
    throw FileError(path, 0, 0,
                    "model file format version " + std::to_string(version.get<long long>()) +
                        " is newer than this softik reads (" +
                        std::to_string(kModelFormatVersion) + "); upgrade softik");
  }
  const auto& kind = JsonMember(j, "kind", path);
  if (!kind.is_string()) throw FileError(path, 0, 0, "model file: 'kind' must be a string");
  const auto it = Loaders().find(kind.get<std::string>());
  if (it == Loaders().end()) {
    throw FileError(path, 0, 0, "unknown model kind '" + kind.get<std::string>() + "'");
  }
  const auto& lim = JsonMember(j, "limits", path);
  PressureLimits limits{JsonNumber(lim, "min_kpa", path), JsonNumber(lim, "max_kpa", path)};
  std::string why;
  if (!limits.IsValid(&why)) throw FileError(path, 0, 0, "model file: " + why);

  LoadedModel out;
  try {
  if (j.contains("provenance") && j["provenance"].is_object()) {
    const auto& p = j["provenance"];
    out.provenance.data_path = p.value("data_path", std::string());
    out.provenance.data_sha256 = p.value("data_sha256", std::string());
    if (p.contains("options")) out.provenance.options_json = p["options"].dump();
    out.provenance.seed = p.value("seed", std::uint64_t{0});
    out.provenance.softik_version = p.value("softik_version", std::string());
    out.provenance.git_revision = p.value("git_revision", std::string());
  }
    out.model = it->second(JsonMember(j, "model", path), limits, path);
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, 0, 0, std::string("model file: malformed body: ") + e.what());
  }
  return out;
}

}  // namespace softik
