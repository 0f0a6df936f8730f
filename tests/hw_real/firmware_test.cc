// The firmware's protocol and safety logic (hw/firmware/softik_valves/
// controller.cpp) compiled for the host: limits, watchdog venting,
// overpressure, garbled lines, and agreement with the host's encoder.
#include "controller.h"

#include <gtest/gtest.h>

#include <random>

#include "crc16.h"
#include "fake_firmware.h"
#include "hw/protocol.h"

namespace softik::testing {
namespace {

std::string Line(const std::string& body) {
  char crc[8];
  std::snprintf(crc, sizeof crc, "*%04X\n", softik_fw::Crc16(body.data(), body.size()));
  return body + crc;
}

class FirmwareTest : public ::testing::Test {
 protected:
  FirmwareTest() : controller_(softik_fw::Config(), &hal_) { controller_.Begin(0); }
  // Feeds `text` at time `t_ms`; returns the replies it produced.
  std::vector<std::string> Feed(const std::string& text, uint32_t t_ms) {
    hal_.sent.clear();
    for (char c : text) controller_.OnByte(c, t_ms);
    return hal_.sent;
  }
  // The single reply to `body`, decoded by the host's decoder.
  protocol::Reply Ask(const std::string& body, uint32_t t_ms = 0) {
    const auto out = Feed(Line(body), t_ms);
    EXPECT_EQ(out.size(), 1u) << body;
    protocol::Reply r;
    std::string why;
    EXPECT_TRUE(!out.empty() && protocol::DecodeReply(out.back(), &r, &why)) << why;
    return r;
  }
  Vec3 Valves() const {
    return Vec3(hal_.valve_milli_kpa[0], hal_.valve_milli_kpa[1], hal_.valve_milli_kpa[2]) / 1000.0;
  }
  PlantHal hal_;
  softik_fw::Controller controller_;
};

TEST_F(FirmwareTest, StartsVentedAndAnswersHelloAndLimits) {
  EXPECT_EQ(controller_.state(), softik_fw::kVented);
  EXPECT_EQ(Valves(), Vec3::Zero());
  protocol::Reply r = Ask("1 HELLO");
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk);
  EXPECT_EQ(r.seq, 1);
  ASSERT_EQ(r.args.size(), 4u);
  EXPECT_EQ(r.args[0], "1");
  EXPECT_EQ(r.args[1], "softik-valves");
  EXPECT_EQ(r.args[3], "set,read,vent,ping,limits");
  r = Ask("2 LIMITS");
  EXPECT_EQ(r.args, (std::vector<std::string>{"0.000", "200.000"}));
}

TEST_F(FirmwareTest, SetsPressuresWithinTheLimitsAndEchoesThem) {
  const protocol::Reply r = Ask("3 SET 40 80.5 200.000");
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk);
  EXPECT_EQ(r.args, (std::vector<std::string>{"40.000", "80.500", "200.000"}));
  EXPECT_EQ(Valves(), Vec3(40, 80.5, 200));
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
  EXPECT_EQ(Ask("4 PING").args[0], "active");
  Ask("5 VENT");
  EXPECT_EQ(Valves(), Vec3::Zero());
  EXPECT_EQ(Ask("6 PING").args[0], "vented");
}

TEST_F(FirmwareTest, RefusesASetPointOutsideItsLimitsAndChangesNothing) {
  Ask("1 SET 10 20 30");
  for (const char* bad : {"2 SET 200.001 0 0", "2 SET 0 250 0", "2 SET 0 0 -0.001",
                          "2 SET 9999999 0 0"}) {
    const protocol::Reply r = Ask(bad);
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kErr) << bad;
    EXPECT_EQ(r.code, protocol::ErrorCode::kLimit) << bad;
    EXPECT_EQ(Valves(), Vec3(10, 20, 30)) << bad;
  }
  for (const char* bad : {"2 SET 1 2", "2 SET 1 2 3 4", "2 SET nan 0 0", "2 SET 1e3 0 0",
                          "2 SET 1.2.3 0 0", "2 SET - 0 0", "2 SET 99999999 0 0"}) {
    const protocol::Reply r = Ask(bad);
    EXPECT_EQ(r.code, protocol::ErrorCode::kArgument) << bad;
    EXPECT_EQ(Valves(), Vec3(10, 20, 30)) << bad;
  }
  EXPECT_EQ(hal_.max_valve_milli_kpa_seen, 30000);
}

TEST_F(FirmwareTest, ALowerHardLimitIsEnforcedToo) {
  softik_fw::Config config;
  config.max_milli_kpa = 150000;
  PlantHal hal;
  softik_fw::Controller c(config, &hal);
  c.Begin(0);
  for (char ch : Line("1 SET 150.001 0 0")) c.OnByte(ch, 0);
  EXPECT_NE(hal.sent.back().find("ERR 4 LIMIT"), std::string::npos);
  EXPECT_EQ(hal.max_valve_milli_kpa_seen, 0);
}

TEST_F(FirmwareTest, GarbledLinesAreRejectedAndChangeNothing) {
  std::string bad = Line("1 SET 100 0 0");
  bad[3] = 'X';
  auto out = Feed(bad, 0);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].substr(0, 10), "0 ERR 1 CR");
  EXPECT_EQ(Valves(), Vec3::Zero());
  out = Feed("1 SET 100 0 0\n", 0);  // no checksum
  EXPECT_EQ(out[0].substr(0, 7), "0 ERR 1");
  out = Feed(std::string(300, 'A') + "\n", 0);  // too long
  EXPECT_EQ(out[0].substr(0, 7), "0 ERR 2");
  out = Feed(Line("SET 100 0 0"), 0);  // no sequence number
  EXPECT_EQ(out[0].substr(0, 7), "0 ERR 2");
  out = Feed(Line("0 PING"), 0);  // 0 is reserved
  EXPECT_EQ(out[0].substr(0, 7), "0 ERR 2");
  out = Feed(Line("7 FLY"), 0);
  EXPECT_EQ(out[0].substr(0, 7), "7 ERR 3");
  out = Feed(Line("8 TIP"), 0);
  EXPECT_EQ(out[0].substr(0, 7), "8 ERR 6");
  out = Feed(Line("9 READ extra"), 0);
  EXPECT_EQ(out[0].substr(0, 7), "9 ERR 5");
  out = Feed("\r\n\n", 0);  // empty lines are ignored
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(Valves(), Vec3::Zero());
  // After all that, a good line works.
  EXPECT_EQ(Ask("10 SET 1 2 3").kind, protocol::Reply::Kind::kOk);
}

TEST_F(FirmwareTest, RandomBytesNeverDriveAValveOutsideTheLimits) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 130);
  const char* alphabet = "0123456789 .-SETPINGVENTREADHLO*ABCDEF\n";
  for (int i = 0; i < 4000; ++i) {
    std::string junk;
    const int n = len(rng);
    for (int k = 0; k < n; ++k) {
      junk += (k % 3 == 0) ? static_cast<char>(byte(rng)) : alphabet[byte(rng) % 40];
    }
    Feed(junk + "\n", static_cast<uint32_t>(i));
    // And now and then a well-formed line with a random, often excessive, value.
    if (i % 7 == 0) {
      Feed(Line(std::to_string(i % 60000 + 1) + " SET " + std::to_string(byte(rng) * 3) + " 0 0"),
           static_cast<uint32_t>(i));
    }
    for (int c = 0; c < 3; ++c) {
      ASSERT_GE(hal_.valve_milli_kpa[c], 0);
      ASSERT_LE(hal_.valve_milli_kpa[c], 200000);
    }
  }
  EXPECT_LE(hal_.max_valve_milli_kpa_seen, 200000);
  EXPECT_GT(controller_.lines_rejected(), 1000u);
}

TEST_F(FirmwareTest, WatchdogVentsAfter250MsOfHostSilence) {
  Ask("1 SET 100 100 100", 1000);
  controller_.Tick(1200);
  controller_.Tick(1250);
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
  EXPECT_EQ(Valves(), Vec3(100, 100, 100));
  hal_.sent.clear();
  controller_.Tick(1251);
  EXPECT_EQ(controller_.state(), softik_fw::kWatchdog);
  EXPECT_EQ(Valves(), Vec3::Zero());
  ASSERT_EQ(hal_.sent.size(), 1u);
  protocol::Reply evt;
  ASSERT_TRUE(protocol::DecodeReply(hal_.sent[0], &evt, nullptr));
  EXPECT_EQ(evt.kind, protocol::Reply::Kind::kEvent);
  EXPECT_EQ(evt.verb, "WATCHDOG");
  EXPECT_EQ(controller_.watchdog_trips(), 1u);
  EXPECT_EQ(Ask("2 PING", 1300).args[0], "watchdog");
  // A new SET re-arms it.
  Ask("3 SET 50 0 0", 1400);
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
}

TEST_F(FirmwareTest, ValidLinesFeedTheWatchdogGarbledOnesDoNot) {
  Ask("1 SET 100 0 0", 0);
  for (uint32_t t = 200; t <= 2000; t += 200) {
    Ask("2 PING", t);
    controller_.Tick(t + 1);
  }
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
  for (uint32_t t = 2100; t <= 2300; t += 100) {
    Feed("2 PING*0000\n", t);  // wrong checksum
    controller_.Tick(t);
  }
  EXPECT_EQ(controller_.state(), softik_fw::kWatchdog);
  EXPECT_EQ(Valves(), Vec3::Zero());
}

TEST_F(FirmwareTest, OverpressureVentsAndLatchesUntilVent) {
  Ask("1 SET 150 0 0", 0);
  hal_.pressure_kpa[0] = 231.0;  // a stuck valve
  hal_.sent.clear();
  controller_.Tick(10);
  EXPECT_EQ(controller_.state(), softik_fw::kFault);
  EXPECT_EQ(Valves(), Vec3::Zero());
  ASSERT_FALSE(hal_.sent.empty());
  EXPECT_NE(hal_.sent[0].find("EVT OVERPRESSURE 1"), std::string::npos);
  hal_.pressure_kpa[0] = 0.0;
  EXPECT_EQ(Ask("2 SET 10 0 0", 20).code, protocol::ErrorCode::kFault);
  EXPECT_EQ(Valves(), Vec3::Zero());
  Ask("3 VENT", 30);
  EXPECT_EQ(Ask("4 SET 10 0 0", 40).kind, protocol::Reply::Kind::kOk);
}

TEST_F(FirmwareTest, OnlyALineThatParsesFeedsTheWatchdog) {
  Ask("1 SET 100 0 0", 0);
  // "*FFFF" has a correct CRC (of nothing) but no words: ERR 2 SYNTAX, and
  // the host is not thereby alive.
  for (uint32_t t : {100u, 200u}) {
    const auto out = Feed(Line(""), t);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].substr(0, 14), "0 ERR 2 SYNTAX");
    EXPECT_EQ(Feed(Line("0 PING"), t)[0].substr(0, 7), "0 ERR 2");
    controller_.Tick(t);
  }
  controller_.Tick(251);
  EXPECT_EQ(controller_.state(), softik_fw::kWatchdog);
  // A readable line with an error (unknown verb) is the host speaking.
  Ask("2 SET 100 0 0", 300);
  EXPECT_EQ(Ask("3 FLY", 500).code, protocol::ErrorCode::kUnknown);
  controller_.Tick(700);
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
}

TEST_F(FirmwareTest, MoreThanEightWordsIsAnArgumentErrorWithTheSequenceNumber) {
  protocol::Reply r = Ask("6 SET 1 2 3 4 5 6 7 8");
  EXPECT_EQ(r.kind, protocol::Reply::Kind::kErr);
  EXPECT_EQ(r.seq, 6);
  EXPECT_EQ(r.code, protocol::ErrorCode::kArgument);
  r = Ask("7 PING a b c d e f g h i j k l m n o p q r s t u v w x y z");
  EXPECT_EQ(r.seq, 7);
  EXPECT_EQ(r.code, protocol::ErrorCode::kArgument);
  EXPECT_EQ(Valves(), Vec3::Zero());
}

TEST_F(FirmwareTest, NonPrintableBytesMakeTheWholeLineASyntaxError) {
  // CRC-correct lines. A NUL used to end the line early: the first one was
  // applied as "5 SET 10 0 0", what followed the NUL ignored.
  for (const std::string& body :
       {std::string("5 SET 10 0 0\0 99", 16), std::string("5 SET 1\0 0 0", 12),
        std::string("5 SET\t10 0 0"), std::string("5 SET 10 0 0\x7f"),
        std::string("5 SET 10\x01 0 0"), std::string("5 SET 10 0 0\xff")}) {
    const auto out = Feed(Line(body), 0);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].substr(0, 14), "0 ERR 2 SYNTAX");
    EXPECT_EQ(Valves(), Vec3::Zero());
  }
  // The next line is read afresh.
  EXPECT_EQ(Ask("6 SET 1 2 3").kind, protocol::Reply::Kind::kOk);
}

TEST_F(FirmwareTest, ABrokenSensorVentsSendsEvtSensorAndLatchesUntilVent) {
  Ask("1 SET 150 150 150", 0);
  hal_.pressure_kpa[1] = -120.0;  // 0.52 V: implausible, not yet a fault
  controller_.Tick(5);
  EXPECT_EQ(controller_.state(), softik_fw::kActive);
  hal_.pressure_kpa[1] = -250.0;  // 0 V: the wire is cut
  hal_.sent.clear();
  controller_.Tick(10);
  EXPECT_EQ(controller_.state(), softik_fw::kFault);
  EXPECT_EQ(Valves(), Vec3::Zero());
  ASSERT_EQ(hal_.sent.size(), 1u);
  protocol::Reply evt;
  ASSERT_TRUE(protocol::DecodeReply(hal_.sent[0], &evt, nullptr));
  EXPECT_EQ(evt.kind, protocol::Reply::Kind::kEvent);
  EXPECT_EQ(evt.verb, "SENSOR");
  EXPECT_EQ(evt.args, (std::vector<std::string>{"2"}));
  EXPECT_EQ(Ask("2 PING", 20).args[0], "fault");
  EXPECT_EQ(Ask("3 SET 10 0 0", 20).code, protocol::ErrorCode::kFault);
  // VENT with the wire still cut: a SET before the next Tick is refused too.
  Ask("4 VENT", 30);
  hal_.sent.clear();
  for (char ch : Line("5 SET 10 0 0")) controller_.OnByte(ch, 30);
  ASSERT_EQ(hal_.sent.size(), 2u);
  EXPECT_NE(hal_.sent[0].find("0 EVT SENSOR 2"), std::string::npos);
  EXPECT_NE(hal_.sent[1].find("5 ERR 7 FAULT"), std::string::npos);
  EXPECT_EQ(Valves(), Vec3::Zero());
  // Repaired: latched until VENT.
  hal_.pressure_kpa[1] = 0.0;
  controller_.Tick(40);
  EXPECT_EQ(controller_.state(), softik_fw::kFault);
  Ask("6 VENT", 50);
  controller_.Tick(51);
  EXPECT_EQ(Ask("7 SET 10 0 0", 60).kind, protocol::Reply::Kind::kOk);
  // Above the sensor's range (the ADC's rail) is a sensor fault, not an
  // overpressure.
  hal_.pressure_kpa[2] = 1000.0;
  hal_.sent.clear();
  controller_.Tick(70);
  ASSERT_EQ(hal_.sent.size(), 1u);
  EXPECT_NE(hal_.sent[0].find("0 EVT SENSOR 3"), std::string::npos);
}

TEST_F(FirmwareTest, AcceptsWhatTheHostEncodesAndTheHostReadsWhatItSends) {
  const auto sp = protocol::SetPoint::Make(Vec3(12.345, 0.001, 199.999), PressureLimits{});
  ASSERT_TRUE(sp);
  const auto out = Feed(protocol::EncodeSet(42, *sp), 0);
  ASSERT_EQ(out.size(), 1u);
  protocol::Reply r;
  ASSERT_TRUE(protocol::DecodeReply(out[0], &r, nullptr));
  EXPECT_EQ(r.seq, 42);
  EXPECT_EQ(r.args, (std::vector<std::string>{"12.345", "0.001", "199.999"}));
  EXPECT_EQ(hal_.valve_milli_kpa[0], 12345);
  for (auto verb : {protocol::Verb::kHello, protocol::Verb::kLimits, protocol::Verb::kRead,
                    protocol::Verb::kVent, protocol::Verb::kPing}) {
    const auto o = Feed(protocol::EncodeRequest(7, verb), 0);
    ASSERT_EQ(o.size(), 1u);
    ASSERT_TRUE(protocol::DecodeReply(o[0], &r, nullptr)) << o[0];
    EXPECT_EQ(r.kind, protocol::Reply::Kind::kOk) << o[0];
    EXPECT_EQ(r.verb, protocol::ToString(verb));
  }
}

TEST(FirmwareParse, MilliUnits) {
  int32_t m = 0;
  ASSERT_TRUE(softik_fw::ParseMilli("12.3456", &m));
  EXPECT_EQ(m, 12345);
  ASSERT_TRUE(softik_fw::ParseMilli("-0.5", &m));
  EXPECT_EQ(m, -500);
  ASSERT_TRUE(softik_fw::ParseMilli(".25", &m));
  EXPECT_EQ(m, 250);
  ASSERT_TRUE(softik_fw::ParseMilli("7.", &m));
  EXPECT_EQ(m, 7000);
  for (const char* bad : {"", "-", ".", "1e3", "12a", "+1", "12345678"}) {
    EXPECT_FALSE(softik_fw::ParseMilli(bad, &m)) << bad;
  }
}

}  // namespace
}  // namespace softik::testing
