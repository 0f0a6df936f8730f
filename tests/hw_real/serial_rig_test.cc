// SerialRig end to end against the firmware's logic behind a pseudo-terminal:
// normal operation, refused set-points, garbled, truncated, dropped and slow
// lines, a pulled cable, the watchdog and the heartbeat.
#include "hw/serial_rig.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

#include "core/error.h"
#include "fake_firmware.h"

namespace softik::testing {
namespace {

using Clock = std::chrono::steady_clock;

// Firmware with a 1 s watchdog, so that a loaded CI machine does not trip it
// in the fault tests; the watchdog test uses the real 250 ms.
softik_fw::Config RelaxedFirmware() {
  softik_fw::Config c;
  c.watchdog_ms = 1000;
  return c;
}

SerialOptions TestOptions() {
  SerialOptions o;
  // Generous (the pty answers in well under 1 ms), and below the watchdog:
  // a lost reply must not leave the line silent long enough to vent.
  o.protocol.reply_timeout_ms = 300;
  o.protocol.retries = 3;
  o.protocol.connect_timeout_ms = 2000;
  o.protocol.heartbeat_ms = 100;
  o.protocol.settle_timeout_ms = 3000;
  o.protocol.dwell_ms = 0;
  return o;
}

// A fixed tip, to show MeasureTip's checks around the cameras.
class FixedTip : public TipSensor {
 public:
  Vec3 MeasureTipMm() override { return Vec3(1, 2, 210); }
};

// Every SET that reached the wire, parsed.
std::vector<Vec3> SetsOnTheWire(FirmwareOnPty& fw) {
  std::vector<Vec3> sets;
  for (const std::string& line : fw.ReceivedLines()) {
    protocol::Message m;
    if (protocol::DecodeMessage(line, &m, nullptr) && m.words[0] == "SET" && m.words.size() == 4) {
      sets.emplace_back(std::stod(m.words[1]), std::stod(m.words[2]), std::stod(m.words[3]));
    }
  }
  return sets;
}

TEST(SerialRig, NormalOperation) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialRig rig(fw.port(), TestOptions());
  EXPECT_EQ(rig.device().name, "softik-valves");
  EXPECT_EQ(rig.device().protocol_version, 1);
  EXPECT_EQ(rig.limits().ToString(), "0:200");
  EXPECT_DOUBLE_EQ(rig.length_at_rest_mm(), 210.0);
  EXPECT_NE(rig.Describe().find("softik-valves 1.0.0"), std::string::npos);
  rig.SetPressures(Vec3(40, 80, 120));
  EXPECT_EQ(fw.valves_kpa(), Vec3(40, 80, 120));
  const Vec3 m = rig.ReadPressures();
  EXPECT_LT((m - Vec3(40, 80, 120)).cwiseAbs().maxCoeff(), 3.0 + 1e-9);
  rig.SetPressures(Vec3(200, 0, 0));
  EXPECT_EQ(fw.valves_kpa(), Vec3(200, 0, 0));
  rig.Vent();
  EXPECT_EQ(fw.valves_kpa(), Vec3::Zero());
  EXPECT_EQ(fw.state(), softik_fw::kVented);
  // No tip sensor and no TIP on the bench firmware: a clear error.
  try {
    rig.MeasureTip();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 1);
    EXPECT_NE(std::string(e.what()).find("--cameras"), std::string::npos);
  }
  EXPECT_EQ(rig.stats().garbled_lines, 0u);
}

TEST(SerialRig, RefusesAboveTheHostLimitSendingNothing) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialOptions o = TestOptions();
  o.protocol.limits = PressureLimits{0, 120};
  SerialRig rig(fw.port(), o);
  EXPECT_EQ(rig.limits().ToString(), "0:120");
  rig.SetPressures(Vec3(120, 0, 0));
  for (const Vec3& bad : {Vec3(120.001, 0, 0), Vec3(0, 500, 0), Vec3(0, 0, -1),
                          Vec3(std::nan(""), 0, 0), Vec3(INFINITY, 0, 0)}) {
    try {
      rig.SetPressures(bad);
      FAIL() << bad.transpose();
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 2);
    }
  }
  const std::vector<Vec3> sets = SetsOnTheWire(fw);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0], Vec3(120, 0, 0));
  EXPECT_LE(fw.max_valve_kpa_seen(), 120.0);
}

TEST(SerialRig, RefusesAboveTheFirmwaresLimitAndTheFirmwareRefusesToo) {
  softik_fw::Config config;
  config.max_milli_kpa = 150000;  // a firmware built for a weaker actuator
  config.watchdog_ms = 1000;
  FirmwareOnPty fw(config);
  SerialRig rig(fw.port(), TestOptions());  // host limits 0:200
  EXPECT_EQ(rig.device().limits.ToString(), "0:150");
  EXPECT_EQ(rig.limits().ToString(), "0:150");
  EXPECT_THROW(rig.SetPressures(Vec3(180, 0, 0)), Error);
  EXPECT_TRUE(SetsOnTheWire(fw).empty());
  rig.SetPressures(Vec3(150, 0, 0));
  EXPECT_LE(fw.max_valve_kpa_seen(), 150.0);
}

TEST(SerialRig, SurvivesGarbledTruncatedAndDroppedReplies) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialRig rig(fw.port(), TestOptions());
  fw.GarbleReplies(2);
  rig.SetPressures(Vec3(10, 20, 30));
  EXPECT_EQ(fw.valves_kpa(), Vec3(10, 20, 30));
  fw.TruncateReplies(1);
  const Vec3 read = rig.ReadPressures();
  EXPECT_LT((read - Vec3(10, 20, 30)).norm(), 6.0) << read.transpose() << " valves "
                                                   << fw.valves_kpa().transpose();
  fw.DropReplies(1);
  rig.SetPressures(Vec3(30, 20, 10));
  EXPECT_EQ(fw.valves_kpa(), Vec3(30, 20, 10));
  const ProtocolStats s = rig.stats();
  EXPECT_GE(s.garbled_lines, 2u);
  EXPECT_GE(s.retries, 3u);
}

TEST(SerialRig, SurvivesGarbledRequests) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialOptions o = TestOptions();
  o.protocol.heartbeat_ms = 0;  // so the garbled line is ours
  SerialRig rig(fw.port(), o);
  fw.GarbleRequests(1);
  rig.SetPressures(Vec3(50, 0, 0));
  EXPECT_EQ(fw.valves_kpa(), Vec3(50, 0, 0));
  EXPECT_GE(rig.stats().retries, 1u);
}

TEST(SerialRig, SlowRepliesWithinTheTimeoutAndStaleOnesBeyondIt) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialOptions o = TestOptions();
  o.protocol.heartbeat_ms = 0;
  SerialRig rig(fw.port(), o);
  fw.DelayReplies(150, 1);  // slow, but within 300 ms
  rig.Vent();
  EXPECT_EQ(rig.stats().retries, 0u);
  fw.DelayReplies(450, 1);  // later than the timeout: the late reply is recognised as stale
  rig.SetPressures(Vec3(25, 25, 25));
  EXPECT_EQ(fw.valves_kpa(), Vec3(25, 25, 25));
  const ProtocolStats s = rig.stats();
  EXPECT_GE(s.retries, 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  rig.ReadPressures();  // the stale reply, if still pending, is skipped
  EXPECT_GE(rig.stats().stale_replies, 1u);
}

TEST(SerialRig, ADisconnectMidRunFailsPromptlyAndStaysFailed) {
  auto fw = std::make_unique<FirmwareOnPty>(RelaxedFirmware());
  SerialRig rig(fw->port(), TestOptions());
  rig.SetPressures(Vec3(60, 0, 0));
  rig.SetPressures(Vec3(0, 60, 0));
  fw->Disconnect();
  const auto t0 = Clock::now();
  try {
    for (int i = 0; i < 5; ++i) rig.SetPressures(Vec3(0, 0, 60));
    FAIL() << "no error after the cable was pulled";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 1);
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(3));
  EXPECT_THROW(rig.ReadPressures(), Error);
  EXPECT_THROW(rig.Vent(), Error);
  fw.reset();  // and the rig's destructor does not hang
}

TEST(SerialRig, NoAnswerAtAllIsARuntimeErrorWithinTheConnectTimeout) {
  FirmwareOnPty fw(RelaxedFirmware());
  fw.DropReplies(-1);
  SerialOptions o = TestOptions();
  o.protocol.connect_timeout_ms = 600;
  const auto t0 = Clock::now();
  try {
    SerialRig rig(fw.port(), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 1);
    EXPECT_NE(std::string(e.what()).find("HELLO"), std::string::npos);
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(3));
}

TEST(SerialRig, BadPortIsAnInputError) {
  try {
    SerialRig rig("/nonexistent/ttyACM9", TestOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
  SerialOptions o = TestOptions();
  o.baud = 12345;
  EXPECT_FALSE(o.IsValid(nullptr));
}

TEST(SerialRig, WatchdogVentsWhenTheHostFallsSilent) {
  FirmwareOnPty fw;  // the real 250 ms watchdog
  SerialOptions o = TestOptions();
  o.protocol.heartbeat_ms = 0;  // a host that hangs
  SerialRig rig(fw.port(), o, std::make_unique<FixedTip>());
  rig.SetPressures(Vec3(100, 100, 100));
  EXPECT_EQ(fw.valves_kpa(), Vec3(100, 100, 100));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(fw.state(), softik_fw::kWatchdog);
  EXPECT_EQ(fw.valves_kpa(), Vec3::Zero());
  // The rig notices and refuses to report a tip for pressures no longer held.
  try {
    rig.MeasureTip();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("watchdog"), std::string::npos) << e.what();
  }
  EXPECT_LT(rig.ReadPressures().maxCoeff(), 5.0);
  // Setting the pressures again re-arms.
  rig.SetPressures(Vec3(20, 0, 0));
  EXPECT_EQ(rig.MeasureTip(), Vec3(1, 2, 210));
}

TEST(SerialRig, HeartbeatHoldsThePressuresWhileTheHostIsBusy) {
  FirmwareOnPty fw;  // the real 250 ms watchdog
  SerialRig rig(fw.port(), TestOptions(), std::make_unique<FixedTip>());
  rig.SetPressures(Vec3(100, 0, 50));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // e.g. cameras or training
  EXPECT_EQ(fw.state(), softik_fw::kActive);
  EXPECT_EQ(fw.valves_kpa(), Vec3(100, 0, 50));
  EXPECT_GE(rig.stats().heartbeats, 3u);
  EXPECT_EQ(rig.MeasureTip(), Vec3(1, 2, 210));
}

// The firmware's EVT SENSOR (a cut sensor wire) becomes one clear error on
// every command that pressurises or measures, until VENT finds it repaired.
TEST(SerialRig, ABrokenSensorIsReportedAsOneClearError) {
  FirmwareOnPty fw(RelaxedFirmware());
  SerialRig rig(fw.port(), TestOptions(), std::make_unique<FixedTip>());
  rig.SetPressures(Vec3(60, 60, 60));
  fw.BreakSensor(1);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(fw.state(), softik_fw::kFault);
  EXPECT_EQ(fw.valves_kpa(), Vec3::Zero());
  auto expect_sensor_error = [](const std::function<void()>& f) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_status(), 1);
      const std::string what = e.what();
      EXPECT_NE(what.find("sensor fault in chamber 2"), std::string::npos) << what;
      EXPECT_NE(what.find("broken or shorted wire"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  expect_sensor_error([&] { rig.ReadPressures(); });
  expect_sensor_error([&] { rig.SetPressures(Vec3(10, 10, 10)); });
  // VENT clears the latch; the fault is found again at once.
  rig.Vent();
  expect_sensor_error([&] { rig.SetPressures(Vec3(10, 10, 10)); });
  EXPECT_LE(fw.max_valve_kpa_seen(), 60.0);
  // Repaired.
  fw.BreakSensor(1, false);
  rig.Vent();
  rig.SetPressures(Vec3(10, 10, 10));
  EXPECT_EQ(fw.valves_kpa(), Vec3(10, 10, 10));
}

TEST(SerialRig, DestructorVents) {
  FirmwareOnPty fw(RelaxedFirmware());
  {
    SerialRig rig(fw.port(), TestOptions());
    rig.SetPressures(Vec3(70, 70, 70));
  }
  EXPECT_EQ(fw.valves_kpa(), Vec3::Zero());
  EXPECT_EQ(fw.state(), softik_fw::kVented);
}

}  // namespace
}  // namespace softik::testing
