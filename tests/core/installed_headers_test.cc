// The headers `cmake --install` puts under include/softik/ (each library
// folder's top-level *.h, cmake/SoftikTargets.cmake) include neither Ceres,
// OpenCV nor NLopt: a consumer of the installed library compiles against
// Eigen and nlohmann_json only. Private headers live in FOLDER/internal/.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

TEST(InstalledHeaders, IncludeNoCeresOpenCvOrNlopt) {
  const std::filesystem::path root = SOFTIK_SOURCE_DIR;
  const std::vector<std::string> heavy = {"<ceres/", "<opencv2/", "<nlopt", "\"ceres/", "\"opencv2/",
                                          "\"nlopt"};
  int headers = 0;
  for (const char* folder : {"core", "models", "solvers", "calibration", "hw", "studies"}) {
    for (const auto& entry : std::filesystem::directory_iterator(root / folder)) {
      if (!entry.is_regular_file() || entry.path().extension() != ".h") continue;
      ++headers;
      std::ifstream in(entry.path());
      int line_no = 0;
      for (std::string line; std::getline(in, line);) {
        ++line_no;
        if (line.rfind("#include", 0) != 0) continue;
        for (const std::string& h : heavy) {
          EXPECT_EQ(line.find(h), std::string::npos)
              << entry.path().string() << ":" << line_no << ": " << line
              << " (an installed header; move it to " << folder << "/internal/)";
        }
      }
    }
  }
  EXPECT_GT(headers, 50);
}

}  // namespace
