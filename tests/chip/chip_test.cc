// The built valve firmware (hw/firmware, the ELF flashed onto the Mega) on an
// emulated ATmega2560: every behaviour hw/PROTOCOL.md states, with its timing,
// seen from the UART, the ADC inputs and the PWM pins.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "hw/protocol.h"
#include "sim_chip.h"

namespace softik::testing {
namespace {

// The ELF under test; SOFTIK_TEST_FIRMWARE_ELF runs the suite against another
// build (an older firmware, to see which tests it fails).
std::string FirmwareElf() {
  const char* other = std::getenv("SOFTIK_TEST_FIRMWARE_ELF");
  return other != nullptr && *other != '\0' ? other : SOFTIK_FIRMWARE_ELF;
}

// 1-5 V = 0-1 MPa (hw/README_real_rig.md).
double SensorVolts(double kpa) { return 1.0 + kpa / 250.0; }

// ITV0030 command: duty = p / 500 kPa, 12-bit PWM (4096 cycles a period).
// The emulator stamps a pin edge at the end of the instruction running when
// it happens (up to ~5 cycles late), and a duty of 0 is a 1-2 cycle spike
// each period in fast PWM: 8 cycles of 4096, 1 kPa at the valve.
constexpr double kDutyPerKpa = 1.0 / 500.0;
constexpr double kDutyTolerance = 8.0 / 4096.0;

class ChipTest : public ::testing::Test {
 protected:
  ChipTest() : chip_(FirmwareElf()) {
    // Boot: the core's init, the serial port and the first sensor readings.
    chip_.RunFor(5.0);
    EXPECT_TRUE(chip_.TakeLines().empty());
  }

  // Sends `body` framed with its CRC and returns the first reply line with
  // the same sequence number (or a seq-0 ERR), decoded; events that arrive
  // meanwhile go to events_. Fails the test if none comes within 50 ms.
  protocol::Reply Ask(const std::string& body) { return AskRaw(Framed(body)); }

  protocol::Reply AskRaw(const std::string& line) {
    protocol::Message request;
    std::uint16_t seq = 0;
    if (protocol::DecodeMessage(line, &request, nullptr)) seq = request.seq;
    chip_.Send(line);
    const double deadline = chip_.now_ms() + 50.0;
    while (chip_.now_ms() < deadline) {
      const auto l = chip_.RunUntilLine(deadline - chip_.now_ms());
      if (!l) break;
      protocol::Reply r;
      std::string why;
      EXPECT_TRUE(protocol::DecodeReply(l->text, &r, &why)) << l->text << ": " << why;
      if (r.kind == protocol::Reply::Kind::kEvent) {
        events_.push_back(*l);
        continue;
      }
      if (r.seq == seq || r.seq == 0) {
        last_reply_ = *l;
        return r;
      }
      ADD_FAILURE() << "reply to another request: " << l->text;
    }
    ADD_FAILURE() << "no reply within 50 ms to " << line;
    return {};
  }

  // The text of the reply, CRC stripped.
  static std::string Body(const SimChip::Line& l) { return l.text.substr(0, l.text.rfind('*')); }

  // The next line not yet read (an event, most often) within `timeout_ms`:
  // its body, or ""; *at_ms: when its first byte left the chip.
  std::string NextEvent(double timeout_ms, double* at_ms = nullptr) {
    if (!events_.empty()) {
      const SimChip::Line l = events_.front();
      events_.erase(events_.begin());
      if (at_ms) *at_ms = l.t_first_ms;
      return Body(l);
    }
    const auto l = chip_.RunUntilLine(timeout_ms);
    if (!l) return "";
    if (at_ms) *at_ms = l->t_first_ms;
    return Body(*l);
  }

  // Duty() averages 8 PWM periods of 0.256 ms: let 10 pass after a change.
  void SettlePwm() { chip_.RunFor(2.6); }

  void ExpectDuties(double k1, double k2, double k3, const char* where) {
    const double kpa[3] = {k1, k2, k3};
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(chip_.Duty(c), kpa[c] * kDutyPerKpa, kDutyTolerance)
          << where << ": chamber " << c + 1;
    }
  }

  // The firmware vents once millis() shows more than 250 ms since the last
  // valid line (millis() counts in steps of about 1 ms; the line's last byte
  // takes one byte time, 0.085 ms, to be read).
  static void ExpectWatchdogDelay(double ms) {
    EXPECT_GT(ms, 250.0);
    EXPECT_LT(ms, 253.0);
  }

  std::string State() {
    const protocol::Reply r = Ask("99 PING");
    return r.args.empty() ? "" : r.args[0];
  }

  SimChip chip_;
  std::vector<SimChip::Line> events_;
  SimChip::Line last_reply_;
};

TEST_F(ChipTest, ValvePinsAreOutputsDrivenLowWithinMicrosecondsOfAReset) {
  for (int c = 0; c < 3; ++c) {
    // .init3 runs about 20 instructions after the reset vector: ~1.5 us.
    EXPECT_GE(chip_.PinOutputLowSinceMs(c), 0.0) << "chamber " << c + 1;
    EXPECT_LT(chip_.PinOutputLowSinceMs(c), 0.005) << "chamber " << c + 1;
    EXPECT_TRUE(chip_.PinIsOutput(c));
  }
  ExpectDuties(0, 0, 0, "after boot");
}

TEST_F(ChipTest, HelloAndLimitsAnsweredAtOnce) {
  protocol::Reply r = Ask("1 HELLO");
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk);
  EXPECT_EQ(r.seq, 1);
  EXPECT_EQ(r.verb, "HELLO");
  EXPECT_EQ(r.args, (std::vector<std::string>{"1", "softik-valves", "1.0.0",
                                              "set,read,vent,ping,limits"}));
  // The reply starts within 2 ms of the request's last byte (reading it and
  // two CRCs take about 1 ms) and is on the wire whole well inside the
  // host's 100 ms reply timeout.
  EXPECT_LT(last_reply_.t_first_ms - chip_.last_byte_in_ms(), 2.0);
  EXPECT_LT(last_reply_.t_ms - chip_.last_byte_in_ms(), 10.0);
  r = Ask("2 LIMITS");
  EXPECT_EQ(r.verb, "LIMITS");
  EXPECT_EQ(r.args, (std::vector<std::string>{"0.000", "200.000"}));
  EXPECT_EQ(State(), "vented");
}

TEST_F(ChipTest, SetInsideTheLimitsDrivesThePinsAndEchoes) {
  protocol::Reply r = Ask("3 SET 40 80.5 200.000");
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk);
  EXPECT_EQ(r.args, (std::vector<std::string>{"40.000", "80.500", "200.000"}));
  SettlePwm();
  ExpectDuties(40, 80.5, 200, "SET 40 80.5 200");
  EXPECT_EQ(State(), "active");
  r = Ask("4 SET 0 0.001 199.999");
  EXPECT_EQ(r.args, (std::vector<std::string>{"0.000", "0.001", "199.999"}));
  SettlePwm();
  ExpectDuties(0, 0, 200, "SET 0 0.001 199.999");
  EXPECT_EQ(Ask("5 VENT").verb, "VENT");
  SettlePwm();
  ExpectDuties(0, 0, 0, "VENT");
  EXPECT_EQ(State(), "vented");
}

TEST_F(ChipTest, SetOutsideTheLimitsIsRefusedAndChangesNothing) {
  Ask("1 SET 10 20 30");
  for (const char* bad : {"2 SET 200.001 0 0", "2 SET 0 250 0", "2 SET 0 0 -0.001",
                          "2 SET 9999999 0 0", "2 SET -50 300 0"}) {
    const protocol::Reply r = Ask(bad);
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kErr) << bad;
    EXPECT_EQ(r.code, protocol::ErrorCode::kLimit) << bad;
    EXPECT_EQ(r.seq, 2) << bad;
  }
  SettlePwm();
  ExpectDuties(10, 20, 30, "after refused SETs");
  for (const char* bad : {"2 SET 1 2", "2 SET 1 2 3 4", "2 SET nan 0 0", "2 SET 1e3 0 0"}) {
    EXPECT_EQ(Ask(bad).code, protocol::ErrorCode::kArgument) << bad;
  }
  ExpectDuties(10, 20, 30, "after malformed SETs");
}

TEST_F(ChipTest, CrcErrorsComeWithSequenceZeroAndChangeNothing) {
  std::string bad = Framed("1 SET 100 0 0");
  bad[3] = 'X';
  protocol::Reply r = AskRaw(bad);
  EXPECT_EQ(r.seq, 0);
  EXPECT_EQ(r.code, protocol::ErrorCode::kCrc);
  r = AskRaw("1 SET 100 0 0\n");  // no checksum
  EXPECT_EQ(r.code, protocol::ErrorCode::kCrc);
  r = AskRaw("1 SET 100 0 0*12G4\n");  // not hex
  EXPECT_EQ(r.code, protocol::ErrorCode::kCrc);
  std::string lower = Framed("2 PING");
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  lower.replace(0, 6, "2 PING");  // receivers accept lower-case hex
  r = AskRaw(lower);
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk) << lower;
  SettlePwm();
  ExpectDuties(0, 0, 0, "after garbled SETs");
}

TEST_F(ChipTest, SyntaxErrorsAndTheHundredCharacterLimit) {
  for (const char* body : {"SET 1 2 3", "0 PING", "65536 PING", "12a PING", "7", ""}) {
    const protocol::Reply r = Ask(body);
    EXPECT_EQ(r.seq, 0) << body;
    EXPECT_EQ(r.code, protocol::ErrorCode::kSyntax) << "'" << body << "'";
  }
  // A NUL, a tab or an 8-bit byte in a CRC-correct line: the whole line is
  // refused, nothing after the byte is acted upon.
  for (const std::string& body : {std::string("5 SET 1", 7) + '\0' + "0 0 0",
                                 std::string("5 SET\t10 0 0"), std::string("5 SET 10 0 0\x80")}) {
    const protocol::Reply r = Ask(body);
    EXPECT_EQ(r.seq, 0);
    EXPECT_EQ(r.code, protocol::ErrorCode::kSyntax);
  }
  ExpectDuties(0, 0, 0, "after bad bytes");
  // More than 8 words: a readable line with too many arguments.
  protocol::Reply r = Ask("6 SET 1 2 3 4 5 6 7 8");
  EXPECT_EQ(r.seq, 6);
  EXPECT_EQ(r.code, protocol::ErrorCode::kArgument);
  // Exactly 100 characters before the '\n' are read; 101 are not.
  std::string body = "7 PING";
  body.insert(1, 100 - 5 - body.size(), ' ');
  std::string line = Framed(body);
  ASSERT_EQ(line.size(), 101u);
  r = AskRaw(line);
  EXPECT_EQ(r.seq, 7);
  EXPECT_EQ(r.verb, "PING");
  body.insert(1, " ");
  line = Framed(body);
  ASSERT_EQ(line.size(), 102u);
  r = AskRaw(line);
  EXPECT_EQ(r.seq, 0);
  EXPECT_EQ(r.code, protocol::ErrorCode::kSyntax);
  r = AskRaw(std::string(300, 'A') + "\n");
  EXPECT_EQ(r.code, protocol::ErrorCode::kSyntax);
  // Other errors carry the request's number.
  EXPECT_EQ(Ask("8 FLY").code, protocol::ErrorCode::kUnknown);
  EXPECT_EQ(Ask("9 TIP").code, protocol::ErrorCode::kUnsupported);
  EXPECT_EQ(Ask("10 READ extra").code, protocol::ErrorCode::kArgument);
  EXPECT_EQ(Ask("11 PING").verb, "PING");
}

TEST_F(ChipTest, SequenceNumbersAreEchoedAndZeroMarksTheDevicesOwnLines) {
  for (int seq : {1, 2, 9, 10, 99, 1000, 4242, 65534, 65535}) {
    const protocol::Reply r = Ask(std::to_string(seq) + " PING");
    EXPECT_EQ(r.seq, seq);
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk);
  }
  // An error about a line it could not read, and an event, come with seq 0.
  EXPECT_EQ(AskRaw("5 PING*0000\n").seq, 0);
  Ask("6 SET 10 0 0");
  EXPECT_EQ(NextEvent(300.0).rfind("0 EVT WATCHDOG", 0), 0u);
}

TEST_F(ChipTest, WatchdogVents250MsAfterTheLastValidLineWhenPressurised) {
  Ask("1 SET 100 100 100");
  const double t0 = chip_.last_byte_in_ms();
  chip_.RunFor(t0 + 248.0 - chip_.now_ms());
  ExpectDuties(100, 100, 100, "248 ms after the SET");
  ASSERT_TRUE(chip_.TakeLines().empty());
  double at = 0;
  EXPECT_EQ(NextEvent(20.0, &at), "0 EVT WATCHDOG");
  ExpectWatchdogDelay(at - t0);
  SettlePwm();
  ExpectDuties(0, 0, 0, "after the watchdog");
  EXPECT_EQ(State(), "watchdog");
  // A new SET re-arms it.
  Ask("2 SET 50 0 0");
  EXPECT_EQ(State(), "active");
}

TEST_F(ChipTest, PingKeepsTheWatchdogFromVenting) {
  Ask("1 SET 80 0 40");
  for (int i = 0; i < 6; ++i) {
    chip_.RunFor(200.0);
    EXPECT_EQ(Ask("2 PING").args[0], "active");
  }
  EXPECT_TRUE(events_.empty());
  ExpectDuties(80, 0, 40, "after 1.2 s of PINGs");
  const double t0 = chip_.last_byte_in_ms();
  double at = 0;
  EXPECT_EQ(NextEvent(300.0, &at), "0 EVT WATCHDOG");
  ExpectWatchdogDelay(at - t0);
}

TEST_F(ChipTest, LinesItCannotReadDoNotFeedTheWatchdog) {
  Ask("1 SET 100 0 0");
  const double t0 = chip_.last_byte_in_ms();
  // Every 60 ms: a CRC-correct line with no words ("*FFFF", answered ERR 2
  // SYNTAX), a wrong checksum, a line too long.
  const std::string garbage[] = {"*FFFF\n", "2 PING*0000\n", std::string(120, '7') + "\n"};
  for (int i = 0; i < 3; ++i) {
    chip_.RunFor(t0 + 60.0 * (i + 1) - chip_.now_ms());
    const protocol::Reply r = AskRaw(garbage[i]);
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kErr) << garbage[i];
  }
  double at = 0;
  EXPECT_EQ(NextEvent(150.0, &at), "0 EVT WATCHDOG");
  ExpectWatchdogDelay(at - t0);
}

TEST_F(ChipTest, NoWatchdogWhileVented) {
  Ask("1 PING");
  chip_.RunFor(400.0);
  EXPECT_TRUE(chip_.TakeLines().empty());
  EXPECT_EQ(State(), "vented");
}

TEST_F(ChipTest, ReadReportsTheSensorVoltagesAsKpa) {
  chip_.SetSensorVolts(0, SensorVolts(0));
  chip_.SetSensorVolts(1, SensorVolts(100));
  chip_.SetSensorVolts(2, SensorVolts(200));
  chip_.RunFor(5.0);  // a fresh mean of 8 conversions on each input
  const protocol::Reply r = Ask("1 READ");
  std::vector<double> m;
  ASSERT_TRUE(protocol::ReplyNumbers(r, 0, &m));
  ASSERT_EQ(m.size(), 3u);
  // 10-bit ADC at 5 V: 1.22 kPa a count.
  EXPECT_NEAR(m[0], 0.0, 2.5);
  EXPECT_NEAR(m[1], 100.0, 2.5);
  EXPECT_NEAR(m[2], 200.0, 2.5);
}

TEST_F(ChipTest, OverpressureOnEachChamberVentsAndLatchesUntilVent) {
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE("chamber " + std::to_string(c + 1));
    Ask("1 SET 150 150 150");
    chip_.SetSensorVolts(c, SensorVolts(225));  // below the 230 kPa trip
    chip_.RunFor(10.0);
    EXPECT_TRUE(events_.empty() && chip_.TakeLines().empty());
    EXPECT_EQ(Ask("2 PING").args[0], "active");
    chip_.SetSensorVolts(c, SensorVolts(236));
    const double t0 = chip_.now_ms();
    double at = 0;
    EXPECT_EQ(NextEvent(20.0, &at), "0 EVT OVERPRESSURE " + std::to_string(c + 1));
    // A reading is the mean of the last 8 conversions, renewed every 2.5 ms.
    EXPECT_LT(at - t0, 6.0);
    SettlePwm();
    ExpectDuties(0, 0, 0, "after the trip");
    // Latched: the pressure falls, the fault stays; SET is refused.
    chip_.SetSensorVolts(c, SensorVolts(0));
    chip_.RunFor(20.0);
    EXPECT_EQ(State(), "fault");
    EXPECT_EQ(Ask("3 SET 10 10 10").code, protocol::ErrorCode::kFault);
    SettlePwm();
    ExpectDuties(0, 0, 0, "after a refused SET");
    EXPECT_EQ(Ask("4 VENT").verb, "VENT");
    EXPECT_EQ(State(), "vented");
    EXPECT_EQ(Ask("5 SET 10 10 10").kind, protocol::Reply::Kind::kOk);
    SettlePwm();
    ExpectDuties(10, 10, 10, "after VENT and SET");
    Ask("6 VENT");
  }
}

TEST_F(ChipTest, ACutSensorWireOnEachChamberVentsAndLatchesUntilVent) {
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE("chamber " + std::to_string(c + 1));
    const std::string event = "0 EVT SENSOR " + std::to_string(c + 1);
    Ask("1 SET 100 100 100");
    chip_.SetSensorVolts(c, 0.6);  // implausible but not yet a fault
    chip_.RunFor(10.0);
    EXPECT_TRUE(events_.empty() && chip_.TakeLines().empty());
    chip_.SetSensorVolts(c, 0.0);  // the wire is cut
    const double t0 = chip_.now_ms();
    double at = 0;
    EXPECT_EQ(NextEvent(20.0, &at), event);
    EXPECT_LT(at - t0, 6.0);
    SettlePwm();
    ExpectDuties(0, 0, 0, "after the sensor fault");
    EXPECT_EQ(State(), "fault");
    EXPECT_EQ(Ask("2 SET 10 10 10").code, protocol::ErrorCode::kFault);
    // VENT with the wire still cut: the fault is found again at once, and a
    // SET right behind the VENT is refused.
    chip_.Send(Framed("3 VENT") + Framed("4 SET 10 10 10"));
    const auto lines = chip_.RunUntilLines(3, 20.0);
    ASSERT_EQ(lines.size(), 3u);
    EXPECT_EQ(Body(lines[0]), "3 OK VENT");
    EXPECT_EQ(Body(lines[1]), event);
    EXPECT_EQ(Body(lines[2]), "4 ERR 7 FAULT");
    SettlePwm();
    ExpectDuties(0, 0, 0, "VENT and SET with a cut wire");
    // Repaired: VENT clears it.
    chip_.SetSensorVolts(c, SensorVolts(0));
    chip_.RunFor(5.0);
    EXPECT_EQ(State(), "fault");
    Ask("5 VENT");
    EXPECT_EQ(Ask("6 SET 10 10 10").kind, protocol::Reply::Kind::kOk);
    EXPECT_TRUE(events_.empty());
    Ask("7 VENT");
  }
}

TEST_F(ChipTest, ASensorAboveItsRangeIsAFaultNotAnOverpressure) {
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE("chamber " + std::to_string(c + 1));
    // Above the sensor's 5 V at 1 MPa: the ADC's rail. On the way up the mean
    // of 8 conversions passes through the trip band; the fault is still a
    // sensor fault.
    chip_.SetSensorVolts(c, 4.99);
    EXPECT_EQ(NextEvent(20.0), "0 EVT SENSOR " + std::to_string(c + 1));
    EXPECT_EQ(State(), "fault");
    chip_.SetSensorVolts(c, SensorVolts(0));
    chip_.RunFor(5.0);
    Ask("1 VENT");
    EXPECT_EQ(State(), "vented");
  }
}

TEST_F(ChipTest, RequestsSentBackToBackAreAllAnswered) {
  // As many requests as fit in 255 bytes, sent without waiting for replies:
  // hw/PROTOCOL.md's limit for requests ahead of their replies.
  std::string burst;
  std::vector<std::string> sent;
  for (int seq = 100;; ++seq) {
    const std::string line = Framed(std::to_string(seq) + (seq % 2 ? " READ" : " PING"));
    if (burst.size() + line.size() > 255) break;
    burst += line;
    sent.push_back(std::to_string(seq));
  }
  ASSERT_GE(sent.size(), 18u);
  chip_.Send(burst);
  const auto lines = chip_.RunUntilLines(sent.size(), 200.0);
  ASSERT_EQ(lines.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    protocol::Reply r;
    ASSERT_TRUE(protocol::DecodeReply(lines[i].text, &r, nullptr)) << lines[i].text;
    EXPECT_EQ(std::to_string(r.seq), sent[i]);
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk) << lines[i].text;
  }
  // And a READ is answered within 2 ms of its last byte: no pass of the
  // loop waits for the ADC.
  Ask("1 READ");
  EXPECT_LT(last_reply_.t_first_ms - chip_.last_byte_in_ms(), 2.0);
}

}  // namespace
}  // namespace softik::testing
