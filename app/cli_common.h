// Shared pieces of the softik command line (CLI.md conventions): the common
// options every subcommand spells the same way, and output helpers.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/types.h"

namespace softik::app {

// --seed N
void AddSeedOption(CLI::App* cmd, std::uint64_t* seed);
// --threads N (0 = all cores, the default); never changes a result.
void AddThreadsOption(CLI::App* cmd, int* threads);
// --limits MIN:MAX in kPa (default 0:200); parsed and checked by ParseLimits.
void AddLimitsOption(CLI::App* cmd, std::string* limits);
// --json
void AddJsonFlag(CLI::App* cmd, bool* json);

// Prints `j` on stdout as one JSON object and a newline; NaN becomes null.
void PrintJson(const nlohmann::ordered_json& j);
// A double for JSON output: null when not finite.
nlohmann::ordered_json JsonDouble(double value);

}  // namespace softik::app
