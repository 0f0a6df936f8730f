// Registration of the softik subcommands; each commands_*.cc adds its own
// subcommands to the application. The subcommands parse, call the libraries
// and print: nothing else.
#pragma once

#include <CLI/CLI.hpp>

namespace softik::app {

// train, predict, evaluate (app/commands_model.cc).
void RegisterModelCommands(CLI::App& app);

// calibrate (app/commands_calibrate.cc).
void RegisterCalibrateCommand(CLI::App& app);

// collect elongation|grid (app/commands_collect.cc).
void RegisterCollectCommands(CLI::App& app);

// trajectory figure8, drive, sweep hidden|lr, study paper (app/commands_study.cc).
void RegisterStudyCommands(CLI::App& app);

// cameras calibrate|track, import tracker, rig check (app/commands_rig.cc).
void RegisterRigCommands(CLI::App& app);

// learn (app/commands_learn.cc).
void RegisterLearnCommand(CLI::App& app);

// collect excitation, beyond train|drive|compare-init|study (app/commands_beyond.cc);
// after RegisterCollectCommands, whose `collect` it extends.
void RegisterBeyondCommands(CLI::App& app);

}  // namespace softik::app
