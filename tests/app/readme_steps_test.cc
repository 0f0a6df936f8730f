// README.md's "Step by step" commands, run as written (each `softik ...`
// line of its sh block, continuation lines joined, comments dropped, an
// optional `[--flag]` run both without and with the flag), so the README
// cannot drift from the command line.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "test_util.h"

namespace softik {
namespace {

using testing::ReadText;
using testing::RunSoftik;
using testing::ScratchDir;

// The commands of the first ```sh block after `heading`, without `softik `.
std::vector<std::string> CommandsUnder(const std::string& readme, const std::string& heading) {
  std::vector<std::string> commands;
  const std::size_t at = readme.find("\n" + heading + "\n");
  if (at == std::string::npos) return commands;
  const std::size_t open = readme.find("```sh\n", at);
  const std::size_t close = readme.find("```\n", open + 6);
  if (open == std::string::npos || close == std::string::npos) return commands;
  std::istringstream block(readme.substr(open + 6, close - open - 6));
  std::string line, pending;
  while (std::getline(block, line)) {
    const std::size_t hash = line.find(" #");
    if (hash != std::string::npos) line.erase(hash);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    const bool continued = !line.empty() && line.back() == '\\';
    if (continued) line.pop_back();
    pending += line;
    if (continued) continue;
    std::size_t start = pending.find_first_not_of(' ');
    if (start != std::string::npos) {
      const std::string command = pending.substr(start);
      if (command.rfind("softik ", 0) == 0) commands.push_back(command.substr(7));
    }
    pending.clear();
  }
  return commands;
}

TEST(Readme, StepByStepCommandsRunAsWritten) {
  const std::string readme = ReadText(std::string(SOFTIK_SOURCE_DIR) + "/README.md");
  const std::vector<std::string> commands = CommandsUnder(readme, "## Step by step");
  ASSERT_GE(commands.size(), 8u) << "README.md has no '## Step by step' sh block of softik commands";
  ScratchDir dir;
  for (const std::string& written : commands) {
    std::vector<std::string> variants{written};
    const std::size_t open = written.find(" [");
    if (open != std::string::npos) {
      const std::size_t close = written.find(']', open);
      ASSERT_NE(close, std::string::npos) << written;
      const std::string flag = written.substr(open + 2, close - open - 2);
      const std::string rest = written.substr(close + 1);
      variants = {written.substr(0, open) + rest, written.substr(0, open) + " " + flag + rest};
    }
    for (const std::string& args : variants) {
      const auto r = RunSoftik(args, dir.path());
      EXPECT_EQ(r.status, 0) << "softik " << args << "\n" << r.err;
    }
  }
  // What the steps promise to leave behind.
  for (const char* file : {"elong.csv", "samples.csv", "analytical.json", "bp.json", "inv.json",
                           "f8.csv", "p.csv", "run.csv", "sweep/sweep.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << file;
  }
}

}  // namespace
}  // namespace softik
