// The one error type of softik. Every failure that reaches the user is an
// Error whose kind picks the exit status (CLI.md: 2 bad usage or input, 1 other)
// and whose message is one line, naming file:line:col where a file is at fault.
#pragma once

#include <stdexcept>
#include <string>

namespace softik {

enum class ErrorKind {
  kInput,    // bad usage, a missing or malformed file, a value out of range: exit 2
  kRuntime,  // anything else (a solver or rig failure): exit 1
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message)
      : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }
  int exit_status() const { return kind_ == ErrorKind::kInput ? 2 : 1; }

 private:
  ErrorKind kind_;
};

// Bad input not tied to a position in a file ("--limits: MIN must be < MAX").
inline Error InputError(const std::string& message) {
  return Error(ErrorKind::kInput, message);
}

// Bad input at a place in a file: "path:line:col: message" (1-based; line or
// col 0 leaves them out).
Error FileError(const std::string& path, int line, int col, const std::string& message);

inline Error RuntimeError(const std::string& message) {
  return Error(ErrorKind::kRuntime, message);
}

}  // namespace softik
