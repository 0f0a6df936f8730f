// Registration of the softik subcommands; each commands_*.cc adds its own
// subcommands to the application. The subcommands parse, call the libraries
// and print: nothing else.
#pragma once

#include <CLI/CLI.hpp>

namespace softik::app {

}  // namespace softik::app
