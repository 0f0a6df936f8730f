// softik's version and the git revision it was configured from.
#pragma once

namespace softik {

inline constexpr const char* kVersion = "0.1.0";  // kept equal to project(VERSION) by a test
inline constexpr int kVersionMajor = 0;
inline constexpr int kVersionMinor = 1;
// The short git revision read when the build was configured, or "unknown".
const char* GitRevision();

}  // namespace softik
