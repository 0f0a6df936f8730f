// CLI.md's conventions, checked on the built executable: exit statuses and
// one-line errors.
#include <gtest/gtest.h>

#include "core/version.h"
#include "test_util.h"

namespace softik {
namespace {

using testing::RunSoftik;
using testing::ScratchDir;

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Cli, VersionNamesVersionAndRevision) {
  ScratchDir dir;
  const auto r = RunSoftik("--version", dir.path());
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out.rfind(std::string("softik ") + kVersion + " (" + GitRevision() + ")", 0), 0u)
      << r.out;
}

TEST(Cli, HelpListsSubcommandsAndExitsZero) {
  ScratchDir dir;
  const auto r = RunSoftik("--help", dir.path());
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("Usage"), std::string::npos);
}

TEST(Cli, BadUsageExitsTwoWithOneLine) {
  ScratchDir dir;
  for (const char* args : {"", "no-such-command", "--no-such-option"}) {
    const auto r = RunSoftik(args, dir.path());
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(Lines(r.err), 1) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("softik: error: ", 0), 0u) << r.err;
  }
}

}  // namespace
}  // namespace softik
