// softik: learn and compare inverse-kinematics models of a three-chamber soft
// actuator. Exit status (CLI.md): 0 success, 2 bad usage or input, 1 other.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "app/commands.h"
#include "core/error.h"
#include "core/version.h"

namespace {

// Prints "softik: error: MESSAGE" as exactly one line on stderr: control
// characters (newlines, NUL, CR, ...) in the message become spaces, and a
// message longer than 4000 bytes is cut.
void PrintError(std::string_view message) {
  constexpr std::size_t kMaxBytes = 4000;
  std::string line = "softik: error: ";
  for (std::size_t i = 0; i < message.size() && i < kMaxBytes; ++i) {
    const auto c = static_cast<unsigned char>(message[i]);
    line += c < 0x20 || c == 0x7f ? ' ' : static_cast<char>(c);
  }
  if (message.size() > kMaxBytes) line += "...";
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), stderr);
  std::fflush(stderr);
}

// The deepest subcommand the command line reached ("softik sweep ..." ->
// sweep).
CLI::App* DeepestParsed(CLI::App* app) {
  const std::vector<CLI::App*> parsed = app->get_subcommands();
  return parsed.empty() ? app : DeepestParsed(parsed.front());
}

// CLI11 says only "A subcommand is required" for a mistyped subcommand
// ("softik tarin") and "--data is required" for a mistyped option
// ("--dat x"); this names the word, and the choices of subcommands.
std::string ExplainParseError(CLI::App* app, const CLI::ParseError& e) {
  CLI::App* at = DeepestParsed(app);
  const std::vector<std::string> rest = at->remaining();
  const std::string where = at == app ? "" : " of '" + at->get_name() + "'";
  if (at->get_require_subcommand_min() > 0) {
    std::string choices;
    for (const CLI::App* sub : at->get_subcommands([](CLI::App*) { return true; })) {
      choices += (choices.empty() ? "" : ", ") + sub->get_name();
    }
    if (rest.empty() || rest.front().empty()) {
      return "a subcommand" + where + " is required (" + choices + ")";
    }
    if (rest.front()[0] == '-') {
      return "unknown option '" + rest.front() + "'" + where + "; a subcommand is required (" +
             choices + ")";
    }
    return "unknown subcommand '" + rest.front() + "'" + where + " (expected " + choices + ")";
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !rest.empty()) {
    return "unexpected argument '" + rest.front() + "'" + where + "; also " + e.what();
  }
  return e.what();
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres and glog would otherwise log solver warnings to stderr, beside the
  // one-line error of CLI.md; softik reports every failure itself.
  // GLOG_minloglevel in the environment still chooses.
  if (std::getenv("GLOG_minloglevel") == nullptr) FLAGS_minloglevel = google::GLOG_FATAL;
  CLI::App app{"softik: inverse kinematics of three-chamber soft actuators"};
  app.set_version_flag("--version", std::string("softik ") + softik::kVersion + " (" +
                                        softik::GitRevision() + ")");
  app.require_subcommand(1);
  app.fallthrough(false);
  softik::app::RegisterCalibrateCommand(app);
  softik::app::RegisterModelCommands(app);
  softik::app::RegisterCollectCommands(app);
  softik::app::RegisterRigCommands(app);
  softik::app::RegisterStudyCommands(app);
  softik::app::RegisterLearnCommand(app);
  softik::app::RegisterBeyondCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    PrintError(ExplainParseError(&app, e));
    return 2;
  } catch (const softik::Error& e) {
    PrintError(e.what());
    return e.exit_status();
  } catch (const std::bad_alloc&) {
    PrintError("out of memory");
    return 1;
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  } catch (...) {
    PrintError("unknown failure");
    return 1;
  }
  return 0;
}
