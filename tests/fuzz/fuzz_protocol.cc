// libFuzzer harness for the host side of the rig protocol (hw/protocol.h).
// The first byte picks what the rest is:
//   0: a received line, as is;
//   1: a line body, sent with its correct "*CRC" (so mutations reach the
//      word splitting and reply decoding behind the checksum);
//   2: five doubles (p1 p2 p3 min max) for a set-point.
// Properties: a decoded line re-encodes to a line no longer than it that
// decodes to the same message; reply numbers are finite; a SetPoint exists
// only within its limits and goes on the wire as exactly what it holds.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_util.h"
#include "hw/protocol.h"

namespace {

using namespace softik;

void CheckLine(std::string_view line) {
  protocol::Message m;
  std::string why;
  if (protocol::DecodeMessage(line, &m, &why)) {
    if (m.words.empty()) fuzz::Fail("a decoded message without a verb");
    for (const std::string& w : m.words) {
      if (w.empty()) fuzz::Fail("an empty word");
      for (unsigned char c : w) {
        if (c < 0x21 || c > 0x7e) fuzz::Fail("a non-printable byte in a word");
      }
    }
    const std::string again = protocol::EncodeMessage(m);
    if (again.size() - 1 > protocol::kMaxLineLength) fuzz::Fail("re-encoded line too long: " + again);
    protocol::Message m2;
    if (!protocol::DecodeMessage(again, &m2, &why) || m2.seq != m.seq || m2.words != m.words) {
      fuzz::Fail("a message does not survive encoding: " + again);
    }
  } else if (why.empty()) {
    fuzz::Fail("a refused line without a reason");
  }
  protocol::Reply r;
  why.clear();
  if (protocol::DecodeReply(line, &r, &why)) {
    if (r.kind != protocol::Reply::Kind::kErr && r.verb.empty()) fuzz::Fail("a reply without a verb");
    if (r.kind == protocol::Reply::Kind::kErr) {
      const bool known = r.raw_code >= 1 && r.raw_code <= 7;
      if (static_cast<int>(r.code) != (known ? r.raw_code : 2)) fuzz::Fail("an error code that is not the one received");
    }
    std::vector<double> numbers;
    if (protocol::ReplyNumbers(r, 0, &numbers)) {
      for (double v : numbers) {
        if (!std::isfinite(v)) fuzz::Fail("a reply number that is not finite");
      }
    }
  } else if (why.empty()) {
    fuzz::Fail("a refused reply without a reason");
  }
}

void CheckSetPoint(const std::uint8_t* data, std::size_t size) {
  double v[5] = {0, 0, 0, 0, 200};
  std::memcpy(v, data, size < sizeof v ? size : sizeof v);
  const PressureLimits limits{v[3], v[4]};
  const auto sp = protocol::SetPoint::Make(Vec3(v[0], v[1], v[2]), limits);
  if (!sp) return;
  if (!limits.IsValid(nullptr) || !limits.Contains(sp->kpa())) {
    fuzz::Fail("a set-point outside its limits");
  }
  const std::string line = protocol::EncodeSet(1, *sp);
  protocol::Message m;
  std::string why;
  if (line.size() - 1 > protocol::kMaxLineLength) return;  // refused by the receiver as too long
  if (!protocol::DecodeMessage(line, &m, &why) || m.words.size() != 4 || m.words[0] != "SET") {
    fuzz::Fail("an encoded SET does not decode: " + line);
  }
  for (int i = 0; i < 3; ++i) {
    if (m.words[1 + i] != protocol::FormatMilli(sp->milli_kpa()[i])) {
      fuzz::Fail("a SET does not carry its set-point: " + line);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0] % 3;
  const std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  if (mode == 0) {
    CheckLine(rest);
  } else if (mode == 1) {
    std::string line(rest);
    char crc[8];
    std::snprintf(crc, sizeof crc, "*%04X\n", static_cast<unsigned>(protocol::Crc16(line)));
    CheckLine(line + crc);
  } else {
    CheckSetPoint(data + 1, size - 1);
  }
  return 0;
}
