// The host side of the rig protocol (hw/PROTOCOL.md) over any pair of file
// descriptors: ProtocolRig implements Rig with sequence numbers, reply
// timeouts, bounded retries, a heartbeat thread and the device's own limits.
// SerialRig (a termios port) and ExecRig (a child's pipes) derive from it.
//
// The only path to the wire is Transact(protocol::Request); a SET request
// exists only as a protocol::SetPoint made within limits(), which is the
// intersection of the host's limits and those the device reports.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/types.h"
#include "hw/protocol.h"
#include "hw/rig.h"

namespace softik {

// Reads and writes whole lines on two file descriptors it does not own.
class FdLineChannel {
 public:
  FdLineChannel(int read_fd, int write_fd) : read_fd_(read_fd), write_fd_(write_fd) {}
  enum class Status { kOk, kTimeout, kClosed, kError };
  // Writes all of `bytes` within `timeout_ms`; never raises SIGPIPE.
  Status Write(std::string_view bytes, int timeout_ms, std::string* error);
  // The next line (without '\n') before `deadline`. A run of more than a few
  // hundred bytes without '\n' comes back as one line (it will fail its CRC).
  Status ReadLine(std::chrono::steady_clock::time_point deadline, std::string* line,
                  std::string* error);
  // Drops everything received so far.
  void DiscardInput();

 private:
  int read_fd_;
  int write_fd_;
  std::string buffer_;
};

struct ProtocolRigOptions {
  PressureLimits limits;             // the host's limits (--limits), kPa
  int reply_timeout_ms = 250;        // per attempt
  int retries = 3;                   // re-sends after the first attempt
  int connect_timeout_ms = 4000;     // HELLO is retried this long (an Arduino boots ~2 s)
  int heartbeat_ms = 100;            // PING when the line was idle this long; 0: none
  double settle_tolerance_kpa = 3.0; // SetPressures waits until every sensor is this close
  int settle_timeout_ms = 5000;      // ... for at most this long; 0: do not wait
  int settle_poll_ms = 20;
  int dwell_ms = 0;                  // then waits this long for the actuator to come to rest
  double length_at_rest_mm = 0.0;    // 0: measured at connect when the device has TIP, else 210

  bool IsValid(std::string* error) const;
};

// What HELLO and LIMITS told about the device.
struct DeviceInfo {
  int protocol_version = 0;
  std::string name;
  std::string firmware_version;
  std::vector<std::string> capabilities;  // "set", "read", "vent", "ping", "limits", "tip"
  PressureLimits limits;
  bool Has(const std::string& capability) const;
};

// Counters for tests and diagnostics.
struct ProtocolStats {
  std::uint64_t requests = 0;       // lines sent, retries included
  std::uint64_t retries = 0;
  std::uint64_t garbled_lines = 0;  // failed CRC or syntax
  std::uint64_t bad_checksums = 0;  // of those, lines whose checksum was missing or wrong
  std::uint64_t stale_replies = 0;  // a reply to an earlier attempt
  std::uint64_t heartbeats = 0;
  std::uint64_t events = 0;         // EVT lines
};

class ProtocolRig : public Rig {
 public:
  ~ProtocolRig() override;

  // The host's limits intersected with the device's, kPa.
  const PressureLimits& limits() const override { return limits_; }
  double length_at_rest_mm() const override { return length_at_rest_mm_; }
  std::string Describe() const override;
  Vec3 ReadPressures() override;
  // TIP from the device; a runtime Error when it has no TIP or the chambers
  // were vented behind the host's back since the last SetPressures.
  Vec3 MeasureTip() override;
  void Vent() override;

  const DeviceInfo& device() const { return device_; }
  ProtocolStats stats() const;

 protected:
  // `what`: "serial /dev/ttyACM0", "exec 'python3 adapter.py'" (messages).
  ProtocolRig(const ProtocolRigOptions& options, std::string what);
  // HELLO (until connect_timeout_ms), LIMITS, VENT, then starts the
  // heartbeat. Throws a runtime Error naming what failed.
  void Connect(std::unique_ptr<FdLineChannel> channel);
  // Stops the heartbeat and vents (one attempt, errors ignored). Idempotent;
  // every subclass destructor calls it before closing its descriptors.
  void Disconnect() noexcept;
  // Throws a runtime Error if the device vented the chambers on its own
  // (watchdog, overpressure) since the last SetPressures.
  void CheckNotVentedBehindOurBack();
  void DoSetPressures(const Vec3& p_kpa) override;
  const std::string& what() const { return what_; }
  // Called when the channel closes, to say why ("exit status 3").
  virtual std::string ClosedReason() { return "the device closed the connection"; }

 private:
  protocol::Reply Transact(const protocol::Request& request);
  protocol::Reply TransactLocked(const protocol::Request& request, int attempts, int timeout_ms);
  [[noreturn]] void Lose(const std::string& why);
  void HandleEvent(const protocol::Reply& event);
  // The one-line error for a sensor fault the device reported (EVT SENSOR).
  std::string SensorFaultMessage() const;
  void HeartbeatLoop();
  std::vector<double> Numbers(const protocol::Reply& reply, std::size_t count);

  ProtocolRigOptions options_;
  std::string what_;
  PressureLimits limits_;
  double length_at_rest_mm_ = 210.0;
  DeviceInfo device_;

  mutable std::mutex mutex_;  // guards everything below and the channel
  std::unique_ptr<FdLineChannel> channel_;
  std::uint16_t next_seq_ = 1;
  std::chrono::steady_clock::time_point last_tx_;
  bool lost_ = false;
  std::string lost_reason_;
  bool pressurised_ = false;
  bool vented_behind_back_ = false;
  std::string vent_reason_;
  std::string sensor_fault_chamber_;  // from EVT SENSOR until the next VENT; empty: none
  ProtocolStats stats_;

  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::thread heartbeat_;
};

}  // namespace softik
