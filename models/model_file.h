// The model file: JSON with an envelope (format version, kind, name, pressure
// limits, provenance) around the kind-specific body. LoadModel is the one
// place that knows every kind; a corrupt file, an unknown kind, a newer
// format version, a repeated key, wrong content (named by its JSON pointer)
// or parameters no physical model has (limits beyond core/types.h's bounds,
// network weights beyond kMaxNetworkParameter, analytical parameters outside
// AnalyticalParameters::IsPhysical) are refused with an input Error naming
// the file.
//
//   SaveModel("bp.json", *model, provenance);
//   LoadedModel m = LoadModel("bp.json");
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "core/error.h"
#include "models/inverse_model.h"

namespace softik {

inline constexpr int kModelFormatVersion = 1;

// Where a model came from.
struct Provenance {
  std::string data_path;
  std::string data_sha256;   // SHA-256 of the training data file
  std::string options_json;  // the options it was made with, as a JSON object
  std::uint64_t seed = 0;
  std::string softik_version;  // filled by SaveModel when empty
  std::string git_revision;    // filled by SaveModel when empty
};

struct LoadedModel {
  std::unique_ptr<InverseModel> model;
  Provenance provenance;
};

// Writes the model file atomically.
void SaveModel(const std::string& path, const InverseModel& model, const Provenance& provenance);
// The JSON text SaveModel writes.
std::string FormatModel(const InverseModel& model, const Provenance& provenance);
// Reads any model file by its kind.
LoadedModel LoadModel(const std::string& path);

// Reads a forward model (pressures -> tip) of `kind` ("analytical", "bp", ...)
// from its body, as the inversion model stores it; an input Error naming
// `path` for an unknown kind or a malformed body.
std::unique_ptr<ForwardModel> LoadForwardModel(const std::string& kind, const nlohmann::json& body,
                                               const std::string& path);

// Helpers for kind-specific loaders: read a required member, throwing an
// input Error "path: model file: /json/pointer: ..." (RFC 6901, e.g.
// /model/network/b) when it is missing or of the wrong type.
double JsonNumber(const nlohmann::json& j, const char* key, const std::string& path);
const nlohmann::json& JsonMember(const nlohmann::json& j, const char* key, const std::string& path);

// The JSON pointer of `node` within the model file LoadModel is reading on
// this thread ("/model/network/b"), of its member `key` when given; the key
// alone ("/b") outside LoadModel.
std::string JsonPointer(const nlohmann::json& node, const char* key = nullptr);
// An input Error "path: model file: POINTER: what" for a kind-specific loader.
Error ModelFileError(const std::string& path, const nlohmann::json& node, const char* key,
                     const std::string& what);

}  // namespace softik
