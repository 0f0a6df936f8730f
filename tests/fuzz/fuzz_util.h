// Shared by the libFuzzer harnesses of tests/fuzz: a scratch file for the
// readers that take a path, and the one rule every harness checks: bad input
// ends in an input Error (exit status 2), never in another exception, a
// runtime Error, a crash or a sanitizer report.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace softik::fuzz {

// The directory of the scratch files: $TMPDIR, else /dev/shm (memory, so
// the fsync of atomic writes costs nothing), else /tmp.
inline std::string ScratchDir() {
  const char* dir = std::getenv("TMPDIR");
  if (dir && *dir) return dir;
  return access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
}

// A file of this process's own holding `bytes`, named with `suffix`
// ("cameras.yml"); the same path for the same suffix on every call. The old
// file is removed first: truncating one in place makes ext4 flush it.
inline std::string ScratchFile(std::string_view bytes, const char* suffix) {
  const std::string path =
      ScratchDir() + "/softik_fuzz_" + std::to_string(getpid()) + "_" + suffix;
  static std::vector<std::string> made;
  if (std::find(made.begin(), made.end(), path) == made.end()) {
    if (made.empty()) {
      std::atexit([] {
        for (const std::string& p : made) std::remove(p.c_str());
      });
    }
    made.push_back(path);
  }
  std::remove(path.c_str());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) {
    std::perror(path.c_str());
    std::abort();
  }
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) std::abort();
  std::fclose(f);
  return path;
}

// Stops the run (libFuzzer saves the input) when a property does not hold.
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

// Runs `body`; an input Error is the expected answer to bad input, anything
// else thrown is a finding.
template <typename F>
void ExpectInputErrorsOnly(F&& body) {
  try {
    body();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kInput) Fail(std::string("runtime Error on input: ") + e.what());
    if (std::string_view(e.what()).find('\n') != std::string_view::npos) {
      Fail(std::string("multi-line error message: ") + e.what());
    }
  }
}

}  // namespace softik::fuzz
