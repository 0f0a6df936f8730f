// ExecRig against the example adapter (hw/examples/rig_adapter.py) and
// against commands that misbehave: exit at once, never answer, print junk.
#include "hw/exec_rig.h"

#include <signal.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "core/error.h"
#include "hw/rig_factory.h"

namespace softik::testing {
namespace {

using Clock = std::chrono::steady_clock;

// /usr/bin/python3 when present: a version manager's shim can take a second to start.
std::string Adapter(const std::string& args = "") {
  const char* python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  return std::string(python) + " '" + std::string(SOFTIK_SOURCE_DIR) + "/hw/examples/rig_adapter.py' " + args;
}

TEST(ExecRig, DrivesTheExampleAdapter) {
  ExecOptions o;
  pid_t pid = -1;
  {
    ExecRig rig(Adapter(), o);
    pid = rig.pid();
    EXPECT_GT(pid, 0);
    EXPECT_EQ(rig.device().name, "rig-adapter");
    EXPECT_TRUE(rig.device().Has("tip"));
    EXPECT_NEAR(rig.length_at_rest_mm(), 210.0, 1e-3);  // measured at connect
    EXPECT_EQ(rig.limits().ToString(), "0:200");
    const Vec3 rest = rig.MeasureTip();
    EXPECT_LT((rest - Vec3(0, 0, 210)).norm(), 1e-3);
    // DATA.md's frame: chamber 1 (at +y) alone bends the tip towards -y.
    rig.SetPressures(Vec3(120, 0, 0));
    const Vec3 bent = rig.MeasureTip();
    EXPECT_LT(bent.y(), -10.0);
    EXPECT_NEAR(bent.x(), 0.0, 1e-3);
    EXPECT_EQ(rig.ReadPressures(), Vec3(120, 0, 0));
    // Equal pressures lengthen it.
    rig.SetPressures(Vec3(100, 100, 100));
    EXPECT_GT(rig.MeasureTip().z(), 215.0);
    EXPECT_THROW(rig.SetPressures(Vec3(201, 0, 0)), Error);
    rig.Vent();
    EXPECT_EQ(rig.ReadPressures(), Vec3::Zero());
  }
  // Reaped: no such process any more.
  EXPECT_EQ(::kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
}

TEST(ExecRig, TheAdaptersLowerLimitWins) {
  ExecRig rig(Adapter("--max-kpa 150"), ExecOptions());
  EXPECT_EQ(rig.limits().ToString(), "0:150");
  try {
    rig.SetPressures(Vec3(160, 0, 0));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
}

TEST(ExecRig, JunkOnStdoutIsSkipped) {
  ExecRig rig("echo 'starting the simulator...'; exec " + Adapter(), ExecOptions());
  rig.SetPressures(Vec3(0, 50, 0));
  EXPECT_GT(rig.MeasureTip().norm(), 200.0);
  EXPECT_GE(rig.stats().garbled_lines, 1u);
}

TEST(ExecRig, ACommandThatExitsIsARuntimeErrorNamingItsStatus) {
  const auto t0 = Clock::now();
  try {
    ExecRig rig("exit 3", ExecOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 1);
    EXPECT_NE(std::string(e.what()).find("exit status 3"), std::string::npos) << e.what();
  }
  try {
    ExecRig rig("no-such-simulator-xyz 2>/dev/null", ExecOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 127"), std::string::npos) << e.what();
  }
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(5));
}

TEST(ExecRig, ACommandThatNeverAnswersTimesOutAndIsKilled) {
  ExecOptions o;
  o.protocol.reply_timeout_ms = 200;
  o.protocol.connect_timeout_ms = 400;
  o.exit_timeout_ms = 100;
  const auto t0 = Clock::now();
  EXPECT_THROW(ExecRig("sleep 30", o), Error);
  // sleep ignores its stdin: it had to be terminated.
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(4));
}

TEST(ExecRig, ASimulatorThatDiesMidRunFailsPromptly) {
  // After exec, the shell's pid is the adapter's: kill it mid-run.
  ExecRig rig("exec " + Adapter(), ExecOptions());
  rig.SetPressures(Vec3(10, 0, 0));
  ASSERT_EQ(::kill(rig.pid(), SIGKILL), 0);
  const auto t0 = Clock::now();
  EXPECT_THROW(rig.SetPressures(Vec3(10, 0, 0)), Error);
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(3));
}

TEST(ExecRig, TheSeedReachesTheSimulator) {
  auto tip_with_seed = [](std::uint64_t seed) {
    ExecOptions o;
    o.seed = seed;
    ExecRig rig(Adapter("--noise-mm 0.5"), o);
    rig.SetPressures(Vec3(50, 0, 0));
    return rig.MeasureTip();
  };
  EXPECT_EQ(tip_with_seed(7), tip_with_seed(7));
  EXPECT_NE(tip_with_seed(7), tip_with_seed(8));
}

TEST(ExecRig, RigConfigAndIdealReachTheSimulator) {
  char dir[] = "/tmp/softik_exec_cfg_XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  const std::string config = std::string(dir) + "/rig.json";
  {
    std::ofstream f(config);
    f << R"({"l0_mm": 150.0, "max_kpa": 120, "noise_mm": 0.5, "unknown_key": 1})";
  }
  RigOptions o;
  o.spec = "exec:" + Adapter();
  o.config_path = config;
  {
    std::unique_ptr<Rig> rig = MakeRig(o);
    EXPECT_NEAR(rig->length_at_rest_mm(), 150.0, 3.0);  // noisy: 0.5 mm per axis
    EXPECT_EQ(rig->limits().ToString(), "0:120");
    const Vec3 a = rig->MeasureTip(), b = rig->MeasureTip();
    EXPECT_NE(a, b);  // the file's noise is on
  }
  o.ideal = true;
  {
    std::unique_ptr<Rig> rig = MakeRig(o);
    EXPECT_NEAR(rig->length_at_rest_mm(), 150.0, 1e-3);
    EXPECT_EQ(rig->MeasureTip(), rig->MeasureTip());  // --ideal: no noise
  }
  // The parent's own SOFTIK_RIG_CONFIG does not leak into a rig without one.
  ::setenv("SOFTIK_RIG_CONFIG", config.c_str(), 1);
  o.config_path.clear();
  o.ideal = false;
  {
    std::unique_ptr<Rig> rig = MakeRig(o);
    EXPECT_NEAR(rig->length_at_rest_mm(), 210.0, 1e-3);
  }
  ::unsetenv("SOFTIK_RIG_CONFIG");
  std::filesystem::remove_all(dir);
}

TEST(ExecRig, AMissingRigConfigIsSoftiksInputError) {
  RigOptions o;
  o.spec = "exec:" + Adapter();
  o.config_path = "/nonexistent/rig.json";
  try {
    MakeRig(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.json"), std::string::npos);
  }
}

TEST(RigFactory, OptionsARigCannotHonourAreRefused) {
  auto refused = [](RigOptions o, const std::string& option) {
    try {
      MakeRig(o);
      return std::string("accepted");
    } catch (const Error& e) {
      if (e.exit_status() != 2) return std::string("exit status ") + std::to_string(e.exit_status());
      return std::string(e.what()).rfind(option, 0) == 0 ? std::string("refused")
                                                          : std::string("message: ") + e.what();
    }
  };
  RigOptions sim;
  sim.cameras_path = "cameras.yml";
  EXPECT_EQ(refused(sim, "--cameras"), "refused");
  RigOptions exec;
  exec.spec = "exec:" + Adapter();
  exec.cameras_path = "cameras.yml";
  EXPECT_EQ(refused(exec, "--cameras"), "refused");
  // Refused before the port is opened: no device is needed.
  RigOptions serial;
  serial.spec = "serial:/dev/nonexistent-softik";
  serial.config_path = "rig.json";
  EXPECT_EQ(refused(serial, "--rig-config"), "refused");
  serial.config_path.clear();
  serial.ideal = true;
  EXPECT_EQ(refused(serial, "--ideal"), "refused");
}

TEST(ExecRig, EmptyCommandIsAnInputError) {
  try {
    ExecRig rig("", ExecOptions());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 2);
  }
}

}  // namespace
}  // namespace softik::testing
