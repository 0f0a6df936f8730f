// What a study's provenance section records about the build: softik's version
// and git revision, and the versions of the libraries it was built with
// (from their version macros; OpenCV's from the build, as hw links it).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace softik {

// ("softik", "0.1.0 (git abc123)"), ("Eigen", "3.4.0"), ("Ceres Solver", ...),
// ("NLopt", ...), ("OpenCV", ...), ("nlohmann_json", ...), in that order.
std::vector<std::pair<std::string, std::string>> BuildVersions();

}  // namespace softik
