#include "hw/protocol.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "hw/firmware/softik_valves/crc16.h"

namespace softik::protocol {

std::uint16_t Crc16(std::string_view bytes) {
  return softik_fw::Crc16(bytes.data(), bytes.size());
}

std::string_view ToString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kCrc: return "CRC";
    case ErrorCode::kSyntax: return "SYNTAX";
    case ErrorCode::kUnknown: return "UNKNOWN";
    case ErrorCode::kLimit: return "LIMIT";
    case ErrorCode::kArgument: return "ARGUMENT";
    case ErrorCode::kUnsupported: return "UNSUPPORTED";
    case ErrorCode::kFault: return "FAULT";
  }
  return "ERROR";
}

std::string_view ToString(Verb verb) {
  switch (verb) {
    case Verb::kHello: return "HELLO";
    case Verb::kLimits: return "LIMITS";
    case Verb::kRead: return "READ";
    case Verb::kVent: return "VENT";
    case Verb::kPing: return "PING";
    case Verb::kTip: return "TIP";
  }
  return "PING";
}

std::optional<SetPoint> SetPoint::Make(const Vec3& p_kpa, const PressureLimits& limits) {
  if (!limits.IsValid(nullptr) || !limits.Contains(p_kpa)) return std::nullopt;
  // The integer milli-kPa range inside the limits, cut to what a double
  // converts to an int64 exactly (limits far beyond any rig's are valid).
  constexpr double kMaxMilli = 9e15;
  const double lo_milli = std::clamp(std::ceil(limits.min_kpa * 1000.0 - 1e-6), -kMaxMilli, kMaxMilli);
  const double hi_milli = std::clamp(std::floor(limits.max_kpa * 1000.0 + 1e-6), -kMaxMilli, kMaxMilli);
  const auto lo = static_cast<std::int64_t>(lo_milli);
  const auto hi = static_cast<std::int64_t>(hi_milli);
  if (lo > hi) return std::nullopt;
  SetPoint sp;
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(p_kpa[i] * 1000.0) <= kMaxMilli)) return std::nullopt;
    std::int64_t m = std::llround(p_kpa[i] * 1000.0);
    if (m > hi) m = hi;
    if (m < lo) m = lo;
    sp.milli_kpa_[static_cast<std::size_t>(i)] = m;
  }
  // What goes on the wire must itself be within the limits.
  if (!limits.Contains(sp.kpa())) return std::nullopt;
  return sp;
}

Vec3 SetPoint::kpa() const {
  return Vec3(static_cast<double>(milli_kpa_[0]) / 1000.0,
              static_cast<double>(milli_kpa_[1]) / 1000.0,
              static_cast<double>(milli_kpa_[2]) / 1000.0);
}

std::string FormatMilli(std::int64_t milli) {
  const bool negative = milli < 0;
  const std::uint64_t m = negative ? static_cast<std::uint64_t>(-milli) : static_cast<std::uint64_t>(milli);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s%llu.%03llu", negative ? "-" : "",
                static_cast<unsigned long long>(m / 1000), static_cast<unsigned long long>(m % 1000));
  return buf;
}

namespace {

std::string WithCrc(const std::string& body) {
  char crc[8];
  std::snprintf(crc, sizeof crc, "*%04X\n", static_cast<unsigned>(Crc16(body)));
  return body + crc;
}

bool ParseUnsigned16(std::string_view text, std::uint16_t* value) {
  if (text.empty() || text.size() > 5) return false;
  unsigned v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || v > 65535) return false;
  *value = static_cast<std::uint16_t>(v);
  return true;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

std::string EncodeSet(std::uint16_t seq, const SetPoint& set_point) {
  std::string body = std::to_string(seq) + " SET";
  for (std::int64_t m : set_point.milli_kpa()) body += " " + FormatMilli(m);
  return WithCrc(body);
}

std::string EncodeRequest(std::uint16_t seq, Verb verb) {
  return WithCrc(std::to_string(seq) + " " + std::string(ToString(verb)));
}

std::string EncodeMessage(const Message& message) {
  std::string body = std::to_string(message.seq);
  for (const auto& w : message.words) body += " " + w;
  return WithCrc(body);
}

bool DecodeMessage(std::string_view line, Message* message, std::string* error) {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!line.empty() && line.back() == '\n') line.remove_suffix(1);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.size() > kMaxLineLength) return fail("line too long");
  const auto star = line.rfind('*');
  if (star == std::string_view::npos || line.size() - star != 5) return fail("no checksum");
  unsigned expected = 0;
  for (std::size_t i = star + 1; i < line.size(); ++i) {
    const int v = HexValue(line[i]);
    if (v < 0) return fail("malformed checksum");
    expected = (expected << 4) | static_cast<unsigned>(v);
  }
  const std::string_view body = line.substr(0, star);
  if (Crc16(body) != expected) return fail("checksum mismatch");
  Message m;
  std::size_t pos = 0;
  bool first = true;
  while (pos < body.size()) {
    while (pos < body.size() && body[pos] == ' ') ++pos;
    if (pos == body.size()) break;
    std::size_t end = pos;
    while (end < body.size() && body[end] != ' ') {
      const unsigned char c = static_cast<unsigned char>(body[end]);
      if (c < 0x21 || c > 0x7e) return fail("non-printable character");
      ++end;
    }
    const std::string_view word = body.substr(pos, end - pos);
    if (first) {
      if (!ParseUnsigned16(word, &m.seq)) return fail("no sequence number");
      first = false;
    } else {
      m.words.emplace_back(word);
    }
    pos = end;
  }
  if (first) return fail("empty line");
  if (m.words.empty()) return fail("no verb");
  *message = std::move(m);
  return true;
}

bool DecodeReply(std::string_view line, Reply* reply, std::string* error) {
  Message m;
  if (!DecodeMessage(line, &m, error)) return false;
  Reply r;
  r.seq = m.seq;
  const std::string& kind = m.words[0];
  if (kind == "OK" && m.words.size() >= 2) {
    r.kind = Reply::Kind::kOk;
    r.verb = m.words[1];
    r.args.assign(m.words.begin() + 2, m.words.end());
  } else if (kind == "EVT" && m.words.size() >= 2) {
    r.kind = Reply::Kind::kEvent;
    r.verb = m.words[1];
    r.args.assign(m.words.begin() + 2, m.words.end());
  } else if (kind == "ERR" && m.words.size() >= 2) {
    r.kind = Reply::Kind::kErr;
    int code = 0;
    const std::string& c = m.words[1];
    auto [ptr, ec] = std::from_chars(c.data(), c.data() + c.size(), code);
    if (ec != std::errc() || ptr != c.data() + c.size()) {
      if (error) *error = "malformed error code";
      return false;
    }
    r.raw_code = code;
    r.code = (code >= 1 && code <= 7) ? static_cast<ErrorCode>(code) : ErrorCode::kSyntax;
    r.args.assign(m.words.begin() + 2, m.words.end());
  } else {
    if (error) *error = "expected OK, ERR or EVT";
    return false;
  }
  *reply = std::move(r);
  return true;
}

bool ReplyNumbers(const Reply& reply, std::size_t first, std::vector<double>* numbers) {
  numbers->clear();
  for (std::size_t i = first; i < reply.args.size(); ++i) {
    const std::string& a = reply.args[i];
    double v = 0;
    auto [ptr, ec] = std::from_chars(a.data(), a.data() + a.size(), v);
    if (ec != std::errc() || ptr != a.data() + a.size() || !std::isfinite(v)) return false;
    numbers->push_back(v);
  }
  return true;
}

}  // namespace softik::protocol
