// Any simulator as a rig: runs COMMAND with /bin/sh and speaks the rig
// protocol (hw/PROTOCOL.md) over its stdin and stdout, the tip coming from
// its TIP replies. Its stderr is left to the terminal; its environment
// carries --seed as SOFTIK_SEED, --rig-config as SOFTIK_RIG_CONFIG (an
// absolute path) and --ideal as SOFTIK_RIG_IDEAL=1, each unset when not given.
//
//   auto rig = StartExecRig("python3 hw/examples/rig_adapter.py", rig_options);
//
// Every wait is bounded: replies by reply_timeout_ms, the child's exit by
// exit_timeout_ms (then SIGTERM, then SIGKILL to its process group).
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "hw/protocol_client.h"
#include "hw/rig.h"

namespace softik {

struct ExecOptions {
  ExecOptions();                // simulator defaults: 10 s per reply, 1 retry, no heartbeat
  ProtocolRigOptions protocol;
  int exit_timeout_ms = 2000;   // after stdin is closed, before SIGTERM
  // Given to the child as the environment variable SOFTIK_SEED (--seed), so a
  // simulator with noise can be reproducible; unset: none.
  std::optional<std::uint64_t> seed;
  std::string config_path;      // SOFTIK_RIG_CONFIG when not empty
  bool ideal = false;           // SOFTIK_RIG_IDEAL=1 when true

  bool IsValid(std::string* error) const;
};

class ExecRig : public ProtocolRig {
 public:
  // Starts `command` and connects. Throws an input Error for an empty
  // command, a runtime Error if it cannot start or does not answer HELLO.
  ExecRig(const std::string& command, const ExecOptions& options);
  ~ExecRig() override;

  pid_t pid() const { return pid_; }

 private:
  std::string ClosedReason() override;
  // The last non-empty line the child wrote to stderr (at most 200 bytes), or "".
  std::string LastStderrLine() const;
  // Closes stdin, waits, then terminates the child; idempotent.
  void Reap() noexcept;

  ExecOptions options_;
  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  int stderr_fd_ = -1;    // the child's stderr (a memfd), or -1 when inherited
  int exit_status_ = -1;  // as from waitpid, once reaped
};

// The factory's "exec:COMMAND" branch.
std::unique_ptr<Rig> StartExecRig(const std::string& command, const RigOptions& options);

}  // namespace softik
