#include "fake_firmware.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace softik::testing {

void PlantHal::WriteValve(int chamber, int32_t milli_kpa) {
  valve_milli_kpa[chamber] = milli_kpa;
  if (milli_kpa > max_valve_milli_kpa_seen) max_valve_milli_kpa_seen = milli_kpa;
}

void PlantHal::Advance(double now_ms) {
  const double dt = now_ms - now_ms_;
  if (dt <= 0) return;
  const double a = 1.0 - std::exp(-dt / tau_ms_);
  for (int i = 0; i < 3; ++i) pressure_kpa[i] += (valve_milli_kpa[i] / 1000.0 - pressure_kpa[i]) * a;
  now_ms_ = now_ms;
}

int32_t PlantHal::ReadSensor(int chamber) {
  if (broken[chamber]) return -250000;  // 0 V on a 1-5 V = 0-1 MPa sensor
  return static_cast<int32_t>(std::lround((pressure_kpa[chamber] + sensor_offset_kpa) * 1000.0));
}


FirmwareOnPty::FirmwareOnPty(const softik_fw::Config& config)
    : pty_hal_(&hal_, [this](const std::string& l) { Send(l); }),
      controller_(config, &pty_hal_),
      start_(std::chrono::steady_clock::now()) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
    throw std::runtime_error("posix_openpt failed");
  }
  port_ = ::ptsname(master_);
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  // Raw from the start, as a real serial port would be set up by SerialRig.
  const int slave = ::open(port_.c_str(), O_RDWR | O_NOCTTY);
  if (slave >= 0) {
    termios tio{};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);
    ::tcsetattr(slave, TCSANOW, &tio);
    ::close(slave);
  }
  controller_.Begin(0);
  thread_ = std::thread([this] { Loop(); });
}

FirmwareOnPty::~FirmwareOnPty() {
  stop_ = true;
  thread_.join();
  if (master_ >= 0) ::close(master_);
}

bool FirmwareOnPty::Take(int* counter) {
  if (*counter == 0) return false;
  if (*counter > 0) --*counter;
  return true;
}

void FirmwareOnPty::Send(const std::string& line) {
  // Called from Loop with mutex_ held.
  if (Take(&drop_replies_)) return;
  std::string out = line + "\n";
  if (Take(&garble_replies_)) out[out.size() / 2] = static_cast<char>(out[out.size() / 2] ^ 0x04);
  if (Take(&truncate_replies_)) out = out.substr(0, out.size() / 2);
  auto due = std::chrono::steady_clock::now();
  if (Take(&delayed_replies_)) due += std::chrono::milliseconds(delay_ms_);
  outbox_.emplace_back(due, out);
}

void FirmwareOnPty::Disconnect() {
  std::lock_guard lock(mutex_);
  disconnect_ = true;
}

void FirmwareOnPty::Loop() {
  while (!stop_) {
    int fd;
    {
      std::lock_guard lock(mutex_);
      if (disconnect_ && master_ >= 0) {
        ::close(master_);
        master_ = -1;
      }
      fd = master_;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 1);
    char buf[256];
    ssize_t n = 0;
    if (r > 0 && (p.revents & POLLIN)) n = ::read(fd, buf, sizeof buf);
    if (r > 0 && n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // no slave open
    std::lock_guard lock(mutex_);
    const double now_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
    const auto now32 = static_cast<uint32_t>(now_ms);
    hal_.Advance(now_ms);
    for (ssize_t i = 0; i < n; ++i) {
      char c = buf[i];
      if (rx_line_.empty() && c != '\n') garble_this_line_ = Take(&garble_requests_);
      if (c == '\n') {
        received_.push_back(rx_line_);
        rx_line_.clear();
      } else {
        if (garble_this_line_ && rx_line_.size() == 1) c = static_cast<char>(c ^ 0x02);
        rx_line_ += c;
      }
      controller_.OnByte(c, now32);
    }
    controller_.Tick(now32);
    const auto t = std::chrono::steady_clock::now();
    while (!outbox_.empty() && outbox_.front().first <= t) {
      const std::string& out = outbox_.front().second;
      if (master_ >= 0) {
        std::size_t off = 0;
        while (off < out.size()) {
          const ssize_t w = ::write(master_, out.data() + off, out.size() - off);
          if (w > 0) {
            off += static_cast<std::size_t>(w);
          } else if (w < 0 && errno == EAGAIN) {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
          } else {
            break;
          }
        }
      }
      outbox_.pop_front();
    }
  }
}

std::vector<std::string> FirmwareOnPty::ReceivedLines() {
  std::lock_guard lock(mutex_);
  return received_;
}

softik_fw::State FirmwareOnPty::state() {
  std::lock_guard lock(mutex_);
  return controller_.state();
}

Vec3 FirmwareOnPty::valves_kpa() {
  std::lock_guard lock(mutex_);
  return Vec3(hal_.valve_milli_kpa[0], hal_.valve_milli_kpa[1], hal_.valve_milli_kpa[2]) / 1000.0;
}

Vec3 FirmwareOnPty::pressures_kpa() {
  std::lock_guard lock(mutex_);
  return Vec3(hal_.pressure_kpa[0], hal_.pressure_kpa[1], hal_.pressure_kpa[2]);
}

double FirmwareOnPty::max_valve_kpa_seen() {
  std::lock_guard lock(mutex_);
  return hal_.max_valve_milli_kpa_seen / 1000.0;
}

}  // namespace softik::testing
