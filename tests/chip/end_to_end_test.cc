// The softik executable against the built valve firmware on an emulated
// ATmega2560, over a pseudo-terminal bridged to the chip's UART0, as against
// the real Mega on /dev/ttyACM0. A first-order pneumatic plant turns the
// valve pins' PWM duty into chamber pressures and the sensors' voltages on
// ADC0-ADC2. The chip runs in step with the wall clock, so the firmware's
// 250 ms watchdog and the host's 100 ms heartbeat meet as on the bench.
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "core/dataset.h"
#include "hw/cameras.h"
#include "sim_chip.h"
#include "test_util.h"

namespace softik::testing {
namespace {

// A duty of 0 in fast PWM is a 1-2 cycle spike each 4096-cycle period.
constexpr double kZeroDuty = 3.0 / 4096.0;

std::string FirmwareElf() {
  const char* other = std::getenv("SOFTIK_TEST_FIRMWARE_ELF");
  return other != nullptr && *other != '\0' ? other : SOFTIK_FIRMWARE_ELF;
}

// The chip behind a pty, with the plant: valve duty d -> pressure target
// d x 500 kPa (the ITV0030), reached with time constant tau; the sensor reads
// 1 V + p / 250 kPa per V (the ISE80H, 1-5 V = 0-1 MPa).
class ChipOnPty {
 public:
  explicit ChipOnPty(double tau_ms = 30.0) : chip_(FirmwareElf()), tau_ms_(tau_ms) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      throw std::runtime_error("posix_openpt failed");
    }
    port_ = ::ptsname(master_);
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    const int slave = ::open(port_.c_str(), O_RDWR | O_NOCTTY);
    if (slave >= 0) {
      termios tio{};
      ::tcgetattr(slave, &tio);
      ::cfmakeraw(&tio);
      ::tcsetattr(slave, TCSANOW, &tio);
      ::close(slave);
    }
    chip_.SetSensorModel([this](int c, double t_ms) { return SensorVolts(c, t_ms); });
    thread_ = std::thread([this] { Loop(); });
  }
  ~ChipOnPty() {
    stop_ = true;
    thread_.join();
    ::close(master_);
  }

  const std::string& port() const { return port_; }
  // Cuts the wire of chamber c's sensor (0..2): it reads 0 V.
  void CutSensorWire(int c) { cut_[c] = true; }
  // The largest valve duty and chamber pressure seen so far.
  double max_duty() {
    std::lock_guard lock(mutex_);
    return max_duty_;
  }
  // The largest compare value the firmware wrote into OCR1A-C (of TOP 4095).
  int max_ocr() {
    std::lock_guard lock(mutex_);
    return max_ocr_;
  }
  double max_pressure_kpa() {
    std::lock_guard lock(mutex_);
    return max_p_;
  }
  double duty(int c) {
    std::lock_guard lock(mutex_);
    return duty_[c];
  }
  // Every line the chip received, as the host sent it.
  std::vector<std::string> host_lines() {
    std::lock_guard lock(mutex_);
    return host_lines_;
  }

 private:
  double SensorVolts(int c, double t_ms) {
    // Called from the chip's thread at each conversion start.
    const double dt = t_ms - t_ms_[c];
    t_ms_[c] = t_ms;
    const double target = chip_.Duty(c) * 500.0;
    NoteOcr();
    p_[c] += (target - p_[c]) * (1.0 - std::exp(-std::max(0.0, dt) / tau_ms_));
    {
      std::lock_guard lock(mutex_);
      max_p_ = std::max(max_p_, p_[c]);
    }
    return cut_[c] ? 0.0 : 1.0 + p_[c] / 250.0;
  }

  // The firmware writes OCR1x only when a SET or a vent is applied, never
  // twice within one conversion (104 us): looking at each conversion sees
  // every value it wrote.
  void NoteOcr() {
    std::lock_guard lock(mutex_);
    for (std::uint16_t lo : {0x88, 0x8A, 0x8C}) {
      max_ocr_ = std::max(max_ocr_, chip_.Peek(lo) | (chip_.Peek(static_cast<std::uint16_t>(lo + 1)) << 8));
    }
  }

  void Pump() {
    NoteOcr();
    char buf[256];
    const ssize_t n = ::read(master_, buf, sizeof buf);
    if (n > 0) {
      const std::string in(buf, static_cast<std::size_t>(n));
      chip_.Send(in);
      for (char c : in) {
        if (c == '\n') {
          std::lock_guard lock(mutex_);
          host_lines_.push_back(rx_line_);
          rx_line_.clear();
        } else {
          rx_line_ += c;
        }
      }
    }
    const std::string& out = chip_.received_bytes();
    while (sent_ < out.size()) {
      const ssize_t w = ::write(master_, out.data() + sent_, out.size() - sent_);
      if (w <= 0) {
        if (w < 0 && errno == EAGAIN) break;  // no reader yet: keep it
        sent_ = out.size();                    // nobody on the other end: dropped
        break;
      }
      sent_ += static_cast<std::size_t>(w);
    }
    std::lock_guard lock(mutex_);
    for (int c = 0; c < 3; ++c) {
      duty_[c] = chip_.Duty(c);
      max_duty_ = std::max(max_duty_, duty_[c]);
    }
  }

  void Loop() {
    while (!stop_) chip_.RunPaced(20.0, [this] { Pump(); });
  }

  SimChip chip_;
  double tau_ms_;
  int master_ = -1;
  std::string port_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> cut_[3] = {false, false, false};
  double p_[3] = {0, 0, 0};
  double t_ms_[3] = {0, 0, 0};
  std::size_t sent_ = 0;
  std::string rx_line_;
  std::mutex mutex_;
  double max_duty_ = 0, max_p_ = 0;
  int max_ocr_ = 0;
  double duty_[3] = {0, 0, 0};
  std::vector<std::string> host_lines_;
  std::thread thread_;
};

// Two cameras looking at a green marker at `tip`, as cameras.yml and image
// sequences (frames a_0000.png... link to one rendered view per camera).
void WriteCameraRig(const ScratchDir& dir, const Vec3& tip, int frames) {
  CameraSetup setup;
  for (std::size_t i = 0; i < 2; ++i) {
    CameraModel& c = setup.cameras[i];
    c.width_px = 640;
    c.height_px = 480;
    c.camera_matrix << 700, 0, 320, 0, 700, 240, 0, 0, 1;
    c.source = dir / (i == 0 ? "a_%04d.png" : "b_%04d.png");
  }
  setup.cameras[0].rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  setup.cameras[0].translation_mm = -setup.cameras[0].rotation * Vec3(0, -500, 200);
  setup.cameras[1].rotation << 0, 1, 0, 0, 0, -1, -1, 0, 0;
  setup.cameras[1].translation_mm = -setup.cameras[1].rotation * Vec3(500, 0, 200);
  setup.length_at_rest_mm = 210.0;
  WriteCameras(dir / "cameras.yml", setup);
  for (std::size_t i = 0; i < 2; ++i) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(50, 50, 50));
    const Eigen::Vector2d px = ProjectPoint(setup.cameras[i], tip);
    cv::circle(img, cv::Point(static_cast<int>(px.x() * 256), static_cast<int>(px.y() * 256)),
               8 * 256, cv::Scalar(40, 200, 40), cv::FILLED, cv::LINE_AA, 8);
    const std::string view = dir / (i == 0 ? "a.png" : "b.png");
    cv::imwrite(view, img);
    for (int k = 0; k < frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "%s_%04d.png", i == 0 ? "a" : "b", k);
      std::filesystem::create_symlink(view, dir / name);
    }
  }
}

TEST(FirmwareEndToEnd, RigCheckOverAPty) {
  ScratchDir dir;
  ChipOnPty chip;
  const RunResult r = RunSoftik("rig check --rig serial:" + chip.port(), dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rig: serial " + chip.port() +
                       " softik-valves 1.0.0 protocol 1 limits 0:200"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("limits: 0:200 kPa"), std::string::npos) << r.out;
  // The plant at rest: 1 V on every sensor, read within one ADC count.
  const auto at = r.out.find("sensors: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  double m[3];
  ASSERT_EQ(std::sscanf(r.out.c_str() + at, "sensors: %lf %lf %lf", &m[0], &m[1], &m[2]), 3);
  for (double v : m) EXPECT_NEAR(v, 0.0, 1.5) << r.out;
  EXPECT_NE(r.out.find("tip: not measured"), std::string::npos) << r.out;
  EXPECT_LT(chip.max_duty(), kZeroDuty);
  // What went over the wire: HELLO (again while the chip boots or, under
  // load, answers later than the reply timeout: the client retries it until
  // the connect timeout), LIMITS, VENT, VENT, READ (and PINGs), VENT.
  const auto lines = chip.host_lines();
  std::size_t hellos = 0;
  while (hellos < lines.size() && lines[hellos].find(" HELLO*") != std::string::npos) ++hellos;
  ASSERT_GE(hellos, 1u);
  ASSERT_GE(lines.size(), hellos + 4);
  EXPECT_NE(lines[hellos].find(" LIMITS*"), std::string::npos) << lines[hellos];
  EXPECT_NE(lines.back().find(" VENT*"), std::string::npos) << lines.back();
}

TEST(FirmwareEndToEnd, CollectElongationOverAPty) {
  ScratchDir dir;
  const Vec3 tip(5, -3, 210);
  WriteCameraRig(dir, tip, 200);
  ChipOnPty chip;
  const RunResult r = RunSoftik("collect elongation --rig serial:" + chip.port() +
                                    " --cameras cameras.yml --step 100 --repeats 1 --out e.csv",
                                dir.path());
  ASSERT_EQ(r.status, 0) << r.err;
  const SampleFile s = ReadSamples(dir / "e.csv");
  ASSERT_EQ(s.rows.size(), 3u);
  const double levels[3] = {0, 100, 200};
  for (std::size_t i = 0; i < 3; ++i) {
    const SampleRow& row = s.rows[i];
    EXPECT_EQ(row.pressures_kpa, Vec3::Constant(levels[i])) << "row " << i;
    ASSERT_TRUE(row.measured_kpa.has_value());
    // The host waits until every sensor is within 3 kPa of the set-point.
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR((*row.measured_kpa)[c], levels[i], 3.0) << "row " << i << " chamber " << c + 1;
    }
    EXPECT_LT((row.tip_mm - tip).norm(), 0.5) << "row " << i;
  }
  // Never above the limit at the valves: 200 kPa is OCR 1638 of 4095. (The
  // register is the measure here: in the period where OCR falls the
  // emulator's pin can stay high longer, so the measured duty overshoots
  // for a moment.) Vented at the end.
  EXPECT_EQ(chip.max_ocr(), 1638);
  EXPECT_GT(chip.max_duty(), 200.0 / 500.0 - 2.0 / 4096.0);
  // The plant follows the measured duty (edges stamped to ~5 cycles: 1 kPa),
  // far from the firmware's 230 kPa trip.
  EXPECT_LT(chip.max_pressure_kpa(), 202.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  for (int c = 0; c < 3; ++c) EXPECT_LT(chip.duty(c), kZeroDuty) << "chamber " << c + 1;
}

TEST(FirmwareEndToEnd, ACutSensorWireStopsRigCheckWithOneLine) {
  ScratchDir dir;
  ChipOnPty chip;
  chip.CutSensorWire(1);
  const RunResult r = RunSoftik("rig check --rig serial:" + chip.port(), dir.path());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("softik: error: serial " + chip.port() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("sensor fault in chamber 2"), std::string::npos) << r.err;
  EXPECT_LT(chip.max_duty(), kZeroDuty);
}

}  // namespace
}  // namespace softik::testing
