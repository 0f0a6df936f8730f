// Shared pieces of the softik command line (CLI.md conventions): the common
// options every subcommand spells the same way, and output helpers.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/format.h"
#include "core/types.h"
#include "hw/rig_factory.h"

namespace softik::app {

// --seed N: a decimal whole number in [0, 2^64-1]; anything else (negative,
// beyond 64 bits, not a number) is a usage error (exit 2).
void AddSeedOption(CLI::App* cmd, std::uint64_t* seed);
// Why `text` is not a valid --seed, or "" when it is.
std::string SeedProblem(const std::string& text);
// --threads N (0 = all cores, the default); never changes a result.
void AddThreadsOption(CLI::App* cmd, int* threads);
// --limits MIN:MAX in kPa (default 0:200); parsed and checked by ParseLimits.
void AddLimitsOption(CLI::App* cmd, std::string* limits);
// --json
void AddJsonFlag(CLI::App* cmd, bool* json);

// The rig options of every command that talks to a rig (CLI.md).
struct RigArgs {
  std::string rig = "sim";   // --rig sim | serial:DEVICE | exec:COMMAND
  std::string rig_config;    // --rig-config FILE
  std::string cameras;       // --cameras cameras.yml
  bool ideal = false;        // --ideal (only where with_ideal)
  std::string limits = "0:200";
};
// Adds --rig, --rig-config, --cameras, --limits and, when `with_ideal`, --ideal.
void AddRigArgs(CLI::App* cmd, RigArgs* a, bool with_ideal);
// The parsed options (throws an input Error for bad --limits).
RigOptions MakeRigOptions(const RigArgs& a, std::uint64_t seed);

// Prints `j` on stdout as one JSON object and a newline; NaN becomes null.
void PrintJson(const nlohmann::ordered_json& j);

}  // namespace softik::app
