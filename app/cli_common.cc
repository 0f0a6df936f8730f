#include "app/cli_common.h"

#include <charconv>
#include <cmath>
#include <iostream>

namespace softik::app {

std::string SeedProblem(const std::string& text) {
  std::uint64_t value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (text.empty() || text[0] < '0' || text[0] > '9') {
    return "expected a whole number from 0 to 18446744073709551615, got '" + text + "'";
  }
  const auto [ptr, ec] = std::from_chars(begin, end, value, 10);
  if (ec == std::errc::result_out_of_range) {
    return "'" + text + "' is beyond 64 bits (at most 18446744073709551615)";
  }
  if (ec != std::errc() || ptr != end) {
    return "expected a whole number from 0 to 18446744073709551615, got '" + text + "'";
  }
  return "";
}

void AddSeedOption(CLI::App* cmd, std::uint64_t* seed) {
  // Checked as text before CLI11 converts it: CLI11 would read a number
  // beyond 64 bits as 2^64-1 and a negative one modulo 2^64.
  const CLI::Validator seed_text(
      [](std::string& text) {
        return SeedProblem(text);  // CLI11 puts "--seed: " before it
      },
      "UINT64");
  cmd->add_option("--seed", *seed, "seed of every random choice (reproducible)")
      ->check(seed_text)
      ->capture_default_str();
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

void AddRigArgs(CLI::App* cmd, RigArgs* a, bool with_ideal) {
  cmd->add_option("--rig", a->rig, "sim | serial:DEVICE | exec:COMMAND")->capture_default_str();
  cmd->add_option("--rig-config", a->rig_config,
                  "JSON file overriding the rig's parameters (hw/README.md; exec rigs get "
                  "it as $SOFTIK_RIG_CONFIG)");
  cmd->add_option("--cameras", a->cameras, "cameras.yml of the real rig");
  if (with_ideal) {
    cmd->add_flag("--ideal", a->ideal,
                  "simulated rig without noise, ripple or hysteresis (exec rigs get "
                  "$SOFTIK_RIG_IDEAL=1)");
  }
  AddLimitsOption(cmd, &a->limits);
}

RigOptions MakeRigOptions(const RigArgs& a, std::uint64_t seed) {
  RigOptions o;
  o.spec = a.rig;
  o.config_path = a.rig_config;
  o.cameras_path = a.cameras;
  o.seed = seed;
  o.ideal = a.ideal;
  o.limits = ParseLimits(a.limits, "--limits");
  return o;
}

// Paths need not be UTF-8: bytes that are not print as U+FFFD.
void PrintJson(const nlohmann::ordered_json& j) {
  std::cout << j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
}

}  // namespace softik::app
