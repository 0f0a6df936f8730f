#include "core/version.h"

#include <string_view>

#include "version_info.h"

namespace softik {

static_assert(std::string_view(SOFTIK_PROJECT_VERSION) == kVersion,
              "core/version.h kVersion must match project(VERSION) in CMakeLists.txt");

const char* GitRevision() { return SOFTIK_GIT_REVISION; }

}  // namespace softik
