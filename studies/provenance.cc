#include "studies/provenance.h"

#include <nlopt.h>

#include <Eigen/Core>
#include <ceres/version.h>
#include <nlohmann/json.hpp>

#include "core/version.h"

#ifndef SOFTIK_OPENCV_VERSION
#define SOFTIK_OPENCV_VERSION "unknown"
#endif

namespace softik {

std::vector<std::pair<std::string, std::string>> BuildVersions() {
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  const auto dotted = [](int a, int b, int c) {
    return std::to_string(a) + "." + std::to_string(b) + "." + std::to_string(c);
  };
  return {
      {"softik", std::string(kVersion) + " (git " + GitRevision() + ")"},
      {"Eigen", dotted(EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION)},
      {"Ceres Solver", CERES_VERSION_STRING},
      {"NLopt", dotted(major, minor, bugfix)},
      {"OpenCV", SOFTIK_OPENCV_VERSION},
      {"nlohmann_json", dotted(NLOHMANN_JSON_VERSION_MAJOR, NLOHMANN_JSON_VERSION_MINOR,
                               NLOHMANN_JSON_VERSION_PATCH)},
  };
}

}  // namespace softik
