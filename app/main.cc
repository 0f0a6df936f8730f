// softik: learn and compare inverse-kinematics models of a three-chamber soft
// actuator. Exit status (CLI.md): 0 success, 2 bad usage or input, 1 other.
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "core/error.h"
#include "core/version.h"

int main(int argc, char** argv) {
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
    std::fprintf(stderr, "softik: error: %s\n", e.what());
    return 2;
  } catch (const softik::Error& e) {
    std::fprintf(stderr, "softik: error: %s\n", e.what());
    return e.exit_status();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "softik: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softik: error: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "softik: error: unknown failure\n");
    return 1;
  }
  return 0;
}
