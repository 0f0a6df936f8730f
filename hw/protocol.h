// The softik rig protocol, version 1 (hw/PROTOCOL.md), host side: pure
// encoding and decoding of lines "<seq> <words...>*<CRC>", no I/O. Requests
// are built only by the functions here; a SET can only be encoded from a
// SetPoint, which only exists for pressures within given limits.
//
//   auto sp = protocol::SetPoint::Make(Vec3(40, 0, 0), limits);   // nullopt if outside
//   std::string line = protocol::EncodeSet(7, *sp);               // "7 SET 40.000 0.000 0.000*XXXX\n"
//   protocol::Reply r;  protocol::DecodeReply(received, &r, &why);
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"

namespace softik::protocol {

inline constexpr int kVersion = 1;
inline constexpr std::size_t kMaxLineLength = 100;  // characters before '\n'

// CRC-16/CCITT-FALSE of `bytes` (hw/firmware/softik_valves/crc16.h).
std::uint16_t Crc16(std::string_view bytes);

// Error codes of ERR replies; the numbers are the protocol's.
enum class ErrorCode : int {
  kCrc = 1,
  kSyntax = 2,
  kUnknown = 3,
  kLimit = 4,
  kArgument = 5,
  kUnsupported = 6,
  kFault = 7,
};
std::string_view ToString(ErrorCode code);

// The requests without arguments.
enum class Verb { kHello, kLimits, kRead, kVent, kPing, kTip };
std::string_view ToString(Verb verb);

// Three pressures (kPa) proven within limits, stored as the integer
// milli-kPa that go on the wire. The only way to make one is Make().
class SetPoint {
 public:
  // The pressures rounded to 0.001 kPa, or nullopt if any is not finite or
  // outside `limits` (or the limits are invalid). Rounding never leaves the
  // limits: a value that would round past a limit is rounded inwards.
  static std::optional<SetPoint> Make(const Vec3& p_kpa, const PressureLimits& limits);
  const std::array<std::int64_t, 3>& milli_kpa() const { return milli_kpa_; }
  Vec3 kpa() const;

 private:
  SetPoint() = default;
  std::array<std::int64_t, 3> milli_kpa_{};
};

// "7 SET 40.000 0.000 0.000*XXXX\n"
std::string EncodeSet(std::uint16_t seq, const SetPoint& set_point);
// "7 PING*XXXX\n"
std::string EncodeRequest(std::uint16_t seq, Verb verb);

// A request waiting for its sequence number: the only thing a rig client can
// send. It is made from a Verb or from a SetPoint, nothing else.
class Request {
 public:
  explicit Request(Verb verb) : verb_(verb) {}
  explicit Request(const SetPoint& set_point) : set_point_(set_point) {}
  // "SET" or the verb's name.
  std::string_view name() const { return set_point_ ? "SET" : ToString(verb_); }
  std::string Encode(std::uint16_t seq) const {
    return set_point_ ? EncodeSet(seq, *set_point_) : EncodeRequest(seq, verb_);
  }

 private:
  Verb verb_ = Verb::kPing;
  std::optional<SetPoint> set_point_;
};

// Any line: the words between the sequence number and '*'.
struct Message {
  std::uint16_t seq = 0;
  std::vector<std::string> words;
};
// Builds "<seq> <words joined by ' '>*<CRC>\n" (device side and tests).
std::string EncodeMessage(const Message& message);
// Checks and splits one line (a trailing "\r\n" or "\n" is allowed). False,
// with the reason in *error, when it is too long, lacks or fails the CRC, or
// has no sequence number.
bool DecodeMessage(std::string_view line, Message* message, std::string* error);

// A device's reply to a request, or an unsolicited event (seq 0, "EVT").
struct Reply {
  enum class Kind { kOk, kErr, kEvent };
  Kind kind = Kind::kOk;
  std::uint16_t seq = 0;
  std::string verb;                   // OK: the request's verb; EVT: the event's name
  std::vector<std::string> args;      // what follows the verb
  ErrorCode code = ErrorCode::kSyntax;  // ERR only
  int raw_code = 0;                     // ERR: the number as received
};
// Decodes a reply line; false with *error for a malformed one.
bool DecodeReply(std::string_view line, Reply* reply, std::string* error);
// The finite decimal numbers in reply.args[first..]; false if any is not one.
bool ReplyNumbers(const Reply& reply, std::size_t first, std::vector<double>* numbers);

// "40.000" for 40000 milli-units.
std::string FormatMilli(std::int64_t milli);

}  // namespace softik::protocol
