// Helpers shared by the test suites: scratch directories, files, and running
// the softik executable as a user would.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace softik::testing {

// A fresh directory under the build tree, removed when the test ends.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = std::filesystem::path(SOFTIK_BINARY_DIR) / "test_scratch" / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_);
  }
  std::string operator/(const std::string& file) const { return (path_ / file).string(); }
  const std::filesystem::path& path() const { return path_; }
  // Every regular file in the directory, recursively.
  std::size_t FileCount() const {
    std::size_t n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(path_)) {
      n += e.is_regular_file();
    }
    return n;
  }

 private:
  std::filesystem::path path_;
};

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `softik study paper` options for a study small enough for a few seconds
// (and ASan) that still runs every step; no seed, no output directory.
inline const std::string kSmallStudy =
    "--quick --repeats 2 --from 12 --to 13 --lrs 0.01,0.1 --epochs 80 --waypoints 11 "
    "--grid-repeats 1 --no-pointer";

struct RunResult {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs the softik executable (SOFTIK_EXE, set by ctest) with `args`, a shell
// word list, in `dir`; captures stdout and stderr.
inline RunResult RunSoftik(const std::string& args, const std::filesystem::path& dir) {
  const char* exe = std::getenv("SOFTIK_EXE");
  RunResult r;
  if (exe == nullptr) {
    ADD_FAILURE() << "SOFTIK_EXE is not set; run the tests through ctest";
    return r;
  }
  const std::string out = (dir / ".stdout").string(), err = (dir / ".stderr").string();
  const std::string cmd = "cd '" + dir.string() + "' && '" + exe + "' " + args + " >'" + out +
                          "' 2>'" + err + "' </dev/null";
  const int rc = std::system(cmd.c_str());
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + WTERMSIG(rc);
  r.out = ReadText(out);
  r.err = ReadText(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace softik::testing
