#include "app/cli_common.h"

#include <cmath>
#include <iostream>

namespace softik::app {

void AddSeedOption(CLI::App* cmd, std::uint64_t* seed) {
  cmd->add_option("--seed", *seed, "seed of every random choice (reproducible)")->capture_default_str();
}

void AddThreadsOption(CLI::App* cmd, int* threads) {
  cmd->add_option("--threads", *threads, "worker threads, 0 = all cores; never changes a result")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

void AddLimitsOption(CLI::App* cmd, std::string* limits) {
  cmd->add_option("--limits", *limits, "pressure limits MIN:MAX in kPa")->capture_default_str();
}

void AddJsonFlag(CLI::App* cmd, bool* json) {
  cmd->add_flag("--json", *json, "print one JSON object on stdout instead of text");
}

nlohmann::ordered_json JsonDouble(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

void PrintJson(const nlohmann::ordered_json& j) { std::cout << j.dump() << "\n"; }

}  // namespace softik::app
