// libFuzzer harness for the valve firmware's line handling
// (hw/firmware/softik_valves/controller.cpp) built for the host, as
// tests/hw_real does. Input: a mode byte (bit 0: append the correct "*CRC" to
// every line, so mutations reach the command parser; bit 1: a configuration
// with a lower limit above 0), three bytes that offset each chamber's sensor
// from its valve (driving the overpressure trip), then the bytes the host
// sends, one millisecond apart, with a Tick after every line and a silence
// of 300 ms at the end (the watchdog).
// Properties: no valve is ever written outside the limits; every request
// line gets exactly one reply; every line the firmware sends is at most 100
// characters and decodes with the host's decoder (hw/protocol.h); whenever
// the controller is not active its valves are vented.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "controller.h"
#include "crc16.h"
#include "fuzz_util.h"
#include "hw/protocol.h"

namespace {

using softik::fuzz::Fail;

class FuzzHal : public softik_fw::Hal {
 public:
  explicit FuzzHal(const softik_fw::Config& config) : config_(config) {}
  void WriteValve(int chamber, int32_t milli_kpa) override {
    if (chamber < 0 || chamber >= softik_fw::kChambers) Fail("a valve index out of range");
    if (milli_kpa < config_.min_milli_kpa || milli_kpa > config_.max_milli_kpa) {
      Fail("a valve written outside the limits: " + std::to_string(milli_kpa));
    }
    valve[chamber] = milli_kpa;
  }
  // What the sketch can report: 1..5 V mapped to 0..1 MPa, so -250..1000 kPa.
  int32_t ReadSensor(int chamber) override {
    int64_t v = static_cast<int64_t>(valve[chamber]) + offset[chamber];
    if (v < -250000) v = -250000;
    if (v > 1000000) v = 1000000;
    return static_cast<int32_t>(v);
  }
  void SendLine(const char* line) override {
    const std::string text(line);
    if (text.size() > softik_fw::kMaxLineLength) Fail("a sent line longer than 100: " + text);
    softik::protocol::Reply r;
    std::string why;
    if (!softik::protocol::DecodeReply(text + "\n", &r, &why)) {
      Fail("the host cannot decode a sent line (" + why + "): " + text);
    }
    ++sent;
  }

  int32_t valve[softik_fw::kChambers] = {0, 0, 0};
  int32_t offset[softik_fw::kChambers] = {0, 0, 0};
  int sent = 0;

 private:
  softik_fw::Config config_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return 0;
  const bool fix_crc = (data[0] & 1) != 0;
  softik_fw::Config config;
  if ((data[0] & 2) != 0) {
    config.min_milli_kpa = 20000;
    config.max_milli_kpa = 150000;
    config.trip_milli_kpa = 180000;
  }
  FuzzHal hal(config);
  for (int i = 0; i < softik_fw::kChambers; ++i) hal.offset[i] = (static_cast<int32_t>(data[1 + i]) - 128) * 2000;
  softik_fw::Controller controller(config, &hal);
  uint32_t now_ms = 1000;
  controller.Begin(now_ms);

  const auto check_vented = [&] {
    if (controller.state() == softik_fw::kActive) return;
    const int32_t safe = config.min_milli_kpa > 0 ? config.min_milli_kpa : 0;
    for (int i = 0; i < softik_fw::kChambers; ++i) {
      if (hal.valve[i] != safe) Fail("not active, yet a valve holds pressure");
    }
  };
  // Feeds one line (without its '\n'), then the '\n', and checks the reply count.
  const auto feed_line = [&](const std::string& line) {
    int counted = 0;
    for (char c : line) {
      controller.OnByte(c, ++now_ms);
      if (c != '\r') ++counted;
    }
    const int before = hal.sent;
    controller.OnByte('\n', ++now_ms);
    const int replies = hal.sent - before;
    if (replies != (counted > 0 ? 1 : 0)) {
      Fail(std::to_string(replies) + " replies to a line of " + std::to_string(counted) + " bytes");
    }
    controller.Tick(now_ms);
    check_vented();
  };

  std::string line;
  for (std::size_t i = 4; i < size; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c != '\n') {
      line += c;
      continue;
    }
    if (fix_crc) {
      char crc[8];
      std::snprintf(crc, sizeof crc, "*%04X", static_cast<unsigned>(softik_fw::Crc16(line.data(), line.size())));
      line += crc;
    }
    feed_line(line);
    line.clear();
  }
  // An unterminated tail is fed without its '\n': no reply yet.
  const int before = hal.sent;
  for (char c : line) controller.OnByte(c, ++now_ms);
  if (hal.sent != before) Fail("a reply before the line ended");
  now_ms += 300;
  controller.Tick(now_ms);
  check_vented();
  return 0;
}
