#include "hw/protocol_client.h"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"

namespace softik {
namespace {

using Clock = std::chrono::steady_clock;

int MsUntil(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return left.count() <= 0 ? 0 : static_cast<int>(left.count()) + 1;
}

std::string Kpa(const Vec3& p) {
  return "(" + FormatDouble(p[0]) + ", " + FormatDouble(p[1]) + ", " + FormatDouble(p[2]) + ") kPa";
}

}  // namespace

FdLineChannel::Status FdLineChannel::Write(std::string_view bytes, int timeout_ms,
                                           std::string* error) {
  // A write to a pipe whose reader is gone raises SIGPIPE: keep it blocked in
  // this thread while writing and swallow it if it arrived.
  sigset_t pipe_set, old_set;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_set);
  const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  Status status = Status::kOk;
  while (!bytes.empty()) {
    const ssize_t n = ::write(write_fd_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      const int wait_ms = MsUntil(deadline);
      if (wait_ms == 0) {
        status = Status::kTimeout;
        if (error) *error = "write timed out";
        break;
      }
      pollfd p{write_fd_, POLLOUT, 0};
      ::poll(&p, 1, wait_ms);
      continue;
    }
    const int err = n < 0 ? errno : EIO;
    status = (err == EPIPE || err == EIO || err == ENXIO) ? Status::kClosed : Status::kError;
    if (error) *error = std::string("write failed: ") + std::strerror(err);
    break;
  }
  if (status == Status::kClosed) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old_set, nullptr);
  return status;
}

FdLineChannel::Status FdLineChannel::ReadLine(Clock::time_point deadline, std::string* line,
                                              std::string* error) {
  while (true) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      line->assign(buffer_, 0, nl);
      buffer_.erase(0, nl + 1);
      return Status::kOk;
    }
    if (buffer_.size() > 4 * protocol::kMaxLineLength) {
      *line = std::move(buffer_);
      buffer_.clear();
      return Status::kOk;
    }
    const int wait_ms = MsUntil(deadline);
    if (wait_ms == 0) return Status::kTimeout;
    pollfd p{read_fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, wait_ms);
    if (r < 0) {
      if (errno == EINTR) continue;
      if (error) *error = std::string("poll failed: ") + std::strerror(errno);
      return Status::kError;
    }
    if (r == 0) continue;
    char buf[512];
    const ssize_t n = ::read(read_fd_, buf, sizeof buf);
    if (n > 0) {
      buffer_.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0) {
      if (error) *error = "end of file";
      return Status::kClosed;
    } else if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) {
      const int err = errno;
      if (error) *error = std::string("read failed: ") + std::strerror(err);
      return err == EIO || err == ENXIO ? Status::kClosed : Status::kError;
    }
  }
}

void FdLineChannel::DiscardInput() {
  buffer_.clear();
  char buf[512];
  pollfd p{read_fd_, POLLIN, 0};
  while (::poll(&p, 1, 0) > 0 && (p.revents & POLLIN) && ::read(read_fd_, buf, sizeof buf) > 0) {
  }
}

bool ProtocolRigOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  std::string why;
  if (!limits.IsValid(&why)) return fail(why);
  if (reply_timeout_ms < 1) return fail("reply timeout must be >= 1 ms");
  if (retries < 0 || retries > 20) return fail("retries must be within 0..20");
  if (connect_timeout_ms < reply_timeout_ms) return fail("connect timeout must be >= reply timeout");
  if (heartbeat_ms < 0) return fail("heartbeat period must be >= 0 ms");
  if (!(settle_tolerance_kpa > 0) || !std::isfinite(settle_tolerance_kpa)) {
    return fail("settle tolerance must be > 0 kPa");
  }
  if (settle_timeout_ms < 0 || settle_poll_ms < 1) return fail("settle timing must be >= 0 ms");
  if (dwell_ms < 0) return fail("dwell must be >= 0 ms");
  if (!(length_at_rest_mm >= 0) || !std::isfinite(length_at_rest_mm)) {
    return fail("length at rest must be >= 0 mm");
  }
  return true;
}

bool DeviceInfo::Has(const std::string& capability) const {
  for (const auto& c : capabilities) {
    if (c == capability) return true;
  }
  return false;
}

ProtocolRig::ProtocolRig(const ProtocolRigOptions& options, std::string what)
    : options_(options), what_(std::move(what)), limits_(options.limits) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError(what_ + ": " + why);
}

ProtocolRig::~ProtocolRig() { Disconnect(); }

void ProtocolRig::Connect(std::unique_ptr<FdLineChannel> channel) {
  std::unique_lock lock(mutex_);
  channel_ = std::move(channel);
  channel_->DiscardInput();
  last_tx_ = Clock::now();
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(options_.connect_timeout_ms);
  protocol::Reply hello;
  const std::uint64_t bad_before = stats_.bad_checksums;
  while (true) {
    try {
      hello = TransactLocked(protocol::Request(protocol::Verb::kHello), 1,
                             options_.reply_timeout_ms);
      break;
    } catch (const Error& e) {
      if (lost_) throw RuntimeError(lost_reason_ + ", before it answered HELLO");
      if (Clock::now() >= deadline && stats_.bad_checksums > bad_before) {
        throw RuntimeError(what_ + ": replies arrived with bad checksums (" +
                           std::to_string(stats_.bad_checksums - bad_before) +
                           " lines to HELLO within " + std::to_string(options_.connect_timeout_ms) +
                           " ms, none valid): does the device compute PROTOCOL.md's CRC-16, "
                           "at the right speed?");
      }
      if (Clock::now() >= deadline) {
        throw RuntimeError(what_ + ": no answer to HELLO within " +
                           std::to_string(options_.connect_timeout_ms) + " ms (" + e.what() +
                           "): is it a softik rig at the right speed?");
      }
    }
  }
  if (hello.args.size() < 3) throw RuntimeError(what_ + ": malformed HELLO reply");
  device_.protocol_version = std::atoi(hello.args[0].c_str());
  if (device_.protocol_version != protocol::kVersion) {
    throw RuntimeError(what_ + ": device speaks protocol version " + hello.args[0] +
                       ", softik speaks " + std::to_string(protocol::kVersion));
  }
  device_.name = hello.args[1];
  device_.firmware_version = hello.args[2];
  if (hello.args.size() >= 4) {
    std::stringstream caps(hello.args[3]);
    for (std::string c; std::getline(caps, c, ',');) {
      if (!c.empty()) device_.capabilities.push_back(c);
    }
  }
  const std::vector<double> lim =
      Numbers(TransactLocked(protocol::Request(protocol::Verb::kLimits), options_.retries + 1,
                             options_.reply_timeout_ms),
              2);
  device_.limits.min_kpa = lim[0];
  device_.limits.max_kpa = lim[1];
  if (!device_.limits.IsValid(nullptr)) {
    throw RuntimeError(what_ + ": device reports invalid limits " + device_.limits.ToString());
  }
  limits_.min_kpa = std::max(options_.limits.min_kpa, device_.limits.min_kpa);
  limits_.max_kpa = std::min(options_.limits.max_kpa, device_.limits.max_kpa);
  if (!(limits_.min_kpa < limits_.max_kpa)) {
    throw InputError(what_ + ": the limits " + options_.limits.ToString() +
                     " and the device's limits " + device_.limits.ToString() + " do not overlap");
  }
  TransactLocked(protocol::Request(protocol::Verb::kVent), options_.retries + 1,
                 options_.reply_timeout_ms);
  if (options_.length_at_rest_mm > 0) {
    length_at_rest_mm_ = options_.length_at_rest_mm;
  } else if (device_.Has("tip")) {
    const std::vector<double> tip =
        Numbers(TransactLocked(protocol::Request(protocol::Verb::kTip), options_.retries + 1,
                               options_.reply_timeout_ms),
                3);
    length_at_rest_mm_ = Vec3(tip[0], tip[1], tip[2]).norm();
  }
  if (options_.heartbeat_ms > 0) heartbeat_ = std::thread([this] { HeartbeatLoop(); });
}

void ProtocolRig::Disconnect() noexcept {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
  std::lock_guard lock(mutex_);
  if (channel_ && !lost_) {
    try {
      TransactLocked(protocol::Request(protocol::Verb::kVent), 1,
                     std::min(options_.reply_timeout_ms, 1000));
    } catch (...) {
      // Best effort: the firmware's watchdog vents anyway.
    }
  }
  channel_.reset();
}

void ProtocolRig::HeartbeatLoop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    if (lost_) {
      stop_cv_.wait(lock, [this] { return stop_; });
      break;
    }
    const Clock::time_point due = last_tx_ + std::chrono::milliseconds(options_.heartbeat_ms);
    if (Clock::now() >= due) {
      try {
        TransactLocked(protocol::Request(protocol::Verb::kPing), options_.retries + 1,
                       options_.reply_timeout_ms);
        ++stats_.heartbeats;
      } catch (const std::exception& e) {
        if (!lost_) {
          lost_ = true;
          lost_reason_ = what_ + ": heartbeat failed: " + e.what();
        }
      }
      continue;
    }
    stop_cv_.wait_until(lock, due);
  }
}

void ProtocolRig::Lose(const std::string& why) {
  lost_ = true;
  lost_reason_ = what_ + ": connection lost: " + why;
  throw RuntimeError(lost_reason_);
}

void ProtocolRig::HandleEvent(const protocol::Reply& event) {
  ++stats_.events;
  const std::string chamber = event.args.empty() ? std::string("?") : event.args[0];
  if (event.verb == "SENSOR") sensor_fault_chamber_ = chamber;
  if (event.verb == "WATCHDOG" || event.verb == "OVERPRESSURE" || event.verb == "SENSOR") {
    if (pressurised_) {
      vented_behind_back_ = true;
      vent_reason_ = event.verb == "WATCHDOG"       ? "its watchdog (the host was silent too long)"
                     : event.verb == "OVERPRESSURE" ? "an overpressure trip in chamber " + chamber
                                                    : "a sensor fault in chamber " + chamber;
    }
    pressurised_ = false;
  }
}

std::string ProtocolRig::SensorFaultMessage() const {
  return what_ + ": the device reports a sensor fault in chamber " + sensor_fault_chamber_ +
         " (its reading is outside the sensor's range: a broken or shorted wire, or a dead "
         "sensor) and keeps every chamber vented until it is repaired";
}

protocol::Reply ProtocolRig::Transact(const protocol::Request& request) {
  std::lock_guard lock(mutex_);
  return TransactLocked(request, options_.retries + 1, options_.reply_timeout_ms);
}

protocol::Reply ProtocolRig::TransactLocked(const protocol::Request& request, int attempts,
                                            int timeout_ms) {
  if (lost_) throw RuntimeError(lost_reason_);
  if (!channel_) throw RuntimeError(what_ + ": not connected");
  const std::string name(request.name());
  std::uint64_t bad_checksums = 0;  // lines of this exchange that failed their CRC
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (attempt > 0) ++stats_.retries;
    if (next_seq_ == 0) next_seq_ = 1;
    const std::uint16_t seq = next_seq_++;
    std::string error;
    const FdLineChannel::Status ws = channel_->Write(request.Encode(seq), timeout_ms, &error);
    ++stats_.requests;
    last_tx_ = Clock::now();
    if (ws == FdLineChannel::Status::kClosed) Lose(ClosedReason());
    if (ws == FdLineChannel::Status::kError) Lose(error);
    if (ws == FdLineChannel::Status::kTimeout) continue;
    const Clock::time_point deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    while (true) {
      std::string line;
      const FdLineChannel::Status rs = channel_->ReadLine(deadline, &line, &error);
      if (rs == FdLineChannel::Status::kTimeout) break;
      if (rs == FdLineChannel::Status::kClosed) Lose(ClosedReason());
      if (rs == FdLineChannel::Status::kError) Lose(error);
      protocol::Reply reply;
      if (!protocol::DecodeReply(line, &reply, &error)) {
        ++stats_.garbled_lines;
        if (error.find("checksum") != std::string::npos) {
          ++stats_.bad_checksums;
          ++bad_checksums;
        }
        continue;
      }
      if (reply.kind == protocol::Reply::Kind::kEvent) {
        HandleEvent(reply);
        continue;
      }
      if (reply.seq == 0 && reply.kind == protocol::Reply::Kind::kErr) {
        // The device could not read a line: most likely our request.
        ++stats_.garbled_lines;
        break;
      }
      if (reply.seq != seq) {
        ++stats_.stale_replies;
        continue;
      }
      if (reply.kind == protocol::Reply::Kind::kErr) {
        const std::string code = std::to_string(reply.raw_code) + " " +
                                 std::string(protocol::ToString(reply.code));
        switch (reply.code) {
          case protocol::ErrorCode::kCrc:
          case protocol::ErrorCode::kSyntax:
            ++stats_.garbled_lines;
            goto next_attempt;
          case protocol::ErrorCode::kLimit:
            throw InputError(what_ + ": the device refused " + name + " (ERR " + code +
                             "): outside its limits " + device_.limits.ToString());
          case protocol::ErrorCode::kFault:
            if (!sensor_fault_chamber_.empty()) throw RuntimeError(SensorFaultMessage());
            throw RuntimeError(what_ + ": the device refused " + name + " (ERR " + code +
                               "): overpressure fault latched; find the cause, then vent");
          case protocol::ErrorCode::kUnsupported:
            throw RuntimeError(what_ + ": the device does not support " + name);
          default:
            throw RuntimeError(what_ + ": the device answered ERR " + code + " to " + name);
        }
      }
      if (reply.verb != name) {
        ++stats_.garbled_lines;
        continue;
      }
      if (name == "SET") {
        pressurised_ = true;
        vented_behind_back_ = false;
      } else if (name == "VENT") {
        pressurised_ = false;
        vented_behind_back_ = false;
        sensor_fault_chamber_.clear();  // VENT clears the latch; a lasting fault is sent again
      } else if (name == "PING" && !reply.args.empty() &&
                 (reply.args[0] == "watchdog" || reply.args[0] == "fault") && pressurised_) {
        vented_behind_back_ = true;
        pressurised_ = false;
        vent_reason_ = reply.args[0] == "watchdog" ? "its watchdog (the host was silent too long)"
                                                   : "an overpressure or sensor fault";
      }
      // Pressures and tips mean nothing while a sensor is broken.
      if (!sensor_fault_chamber_.empty() && (name == "SET" || name == "READ" || name == "TIP")) {
        throw RuntimeError(SensorFaultMessage());
      }
      return reply;
    }
  next_attempt:;
  }
  if (bad_checksums > 0) {
    throw RuntimeError(what_ + ": no valid reply to " + name + " after " + std::to_string(attempts) +
                       " attempt(s) of " + std::to_string(timeout_ms) + " ms: replies arrived with bad checksums (" +
                       std::to_string(bad_checksums) + " lines)");
  }
  throw RuntimeError(what_ + ": no valid reply to " + name + " after " + std::to_string(attempts) +
                     " attempt(s) of " + std::to_string(timeout_ms) + " ms");
}

std::vector<double> ProtocolRig::Numbers(const protocol::Reply& reply, std::size_t count) {
  std::vector<double> v;
  if (!protocol::ReplyNumbers(reply, 0, &v) || v.size() != count) {
    throw RuntimeError(what_ + ": malformed " + reply.verb + " reply (expected " +
                       std::to_string(count) + " numbers)");
  }
  return v;
}

std::string ProtocolRig::Describe() const {
  return what_ + " " + device_.name + " " + device_.firmware_version + " protocol " +
         std::to_string(device_.protocol_version) + " limits " + limits_.ToString();
}

ProtocolStats ProtocolRig::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

Vec3 ProtocolRig::ReadPressures() {
  const std::vector<double> m = Numbers(Transact(protocol::Request(protocol::Verb::kRead)), 3);
  return Vec3(m[0], m[1], m[2]);
}

void ProtocolRig::CheckNotVentedBehindOurBack() {
  std::lock_guard lock(mutex_);
  if (vented_behind_back_) {
    throw RuntimeError(what_ + ": the device vented the chambers through " + vent_reason_ +
                       " since the pressures were set; set them again");
  }
}

Vec3 ProtocolRig::MeasureTip() {
  if (!device_.Has("tip")) {
    throw RuntimeError(what_ + ": " + device_.name +
                       " cannot measure the tip: give the cameras (--cameras cameras.yml)");
  }
  // Ask first: a pending watchdog event is read on the way.
  const std::vector<double> t = Numbers(Transact(protocol::Request(protocol::Verb::kTip)), 3);
  CheckNotVentedBehindOurBack();
  return Vec3(t[0], t[1], t[2]);
}

void ProtocolRig::Vent() { Transact(protocol::Request(protocol::Verb::kVent)); }

void ProtocolRig::DoSetPressures(const Vec3& p_kpa) {
  const std::optional<protocol::SetPoint> sp = protocol::SetPoint::Make(p_kpa, limits_);
  if (!sp) {
    throw InputError(what_ + ": refused to command " + Kpa(p_kpa) + ": outside the limits " +
                     limits_.ToString());
  }
  Transact(protocol::Request(*sp));
  if (options_.settle_timeout_ms > 0) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::milliseconds(options_.settle_timeout_ms);
    const Vec3 want = sp->kpa();
    while (true) {
      const Vec3 m = ReadPressures();
      int worst = 0;
      for (int i = 1; i < 3; ++i) {
        if (std::abs(m[i] - want[i]) > std::abs(m[worst] - want[worst])) worst = i;
      }
      if (std::abs(m[worst] - want[worst]) <= options_.settle_tolerance_kpa) break;
      if (Clock::now() >= deadline) {
        throw RuntimeError(what_ + ": chamber " + std::to_string(worst + 1) +
                           " did not settle at " + FormatDouble(want[worst]) + " kPa within " +
                           std::to_string(options_.settle_timeout_ms) + " ms (it reads " +
                           FormatDouble(m[worst]) + " kPa): check the supply and the valve");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(options_.settle_poll_ms));
    }
  }
  if (options_.dwell_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(options_.dwell_ms));
  CheckNotVentedBehindOurBack();
}

}  // namespace softik
