// The firmware's logic (hw/firmware/softik_valves/controller.cpp) running on
// the host behind a pseudo-terminal, with a simulated plant, so SerialRig can
// be tested end to end; faults (garbled, truncated, dropped or slow lines, a
// pulled cable) are injected on request.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "controller.h"
#include "core/types.h"

namespace softik::testing {

// Valves -> sensors with a first-order lag; records what was sent.
class PlantHal : public softik_fw::Hal {
 public:
  explicit PlantHal(double tau_ms = 15.0) : tau_ms_(tau_ms) {}
  void WriteValve(int chamber, int32_t milli_kpa) override;
  int32_t ReadSensor(int chamber) override;
  void SendLine(const char* line) override { sent.emplace_back(line); }
  // Moves the plant to time `now_ms`.
  void Advance(double now_ms);

  std::vector<std::string> sent;
  int32_t valve_milli_kpa[3] = {0, 0, 0};
  int32_t max_valve_milli_kpa_seen = 0;
  double pressure_kpa[3] = {0, 0, 0};
  double sensor_offset_kpa = 0.0;  // added to every reading (overpressure tests)
  bool broken[3] = {false, false, false};  // the sensor's wire is cut: it reads 0 V

 private:
  double tau_ms_;
  double now_ms_ = 0.0;
};

// The controller's Hal behind the pty: the plant's valves and sensors, lines
// out through `send`.
class PtyHal : public softik_fw::Hal {
 public:
  PtyHal(PlantHal* plant, std::function<void(const std::string&)> send)
      : plant_(plant), send_(std::move(send)) {}
  void WriteValve(int c, int32_t m) override { plant_->WriteValve(c, m); }
  int32_t ReadSensor(int c) override { return plant_->ReadSensor(c); }
  void SendLine(const char* line) override { send_(line); }

 private:
  PlantHal* plant_;
  std::function<void(const std::string&)> send_;
};

class FirmwareOnPty {
 public:
  explicit FirmwareOnPty(const softik_fw::Config& config = softik_fw::Config());
  ~FirmwareOnPty();
  FirmwareOnPty(const FirmwareOnPty&) = delete;
  FirmwareOnPty& operator=(const FirmwareOnPty&) = delete;

  // The slave side, what SerialRig opens as its port.
  const std::string& port() const { return port_; }

  // Faults on the next n replies (or requests); n < 0: all from now on.
  void GarbleReplies(int n) { Set(&garble_replies_, n); }
  void TruncateReplies(int n) { Set(&truncate_replies_, n); }
  void DropReplies(int n) { Set(&drop_replies_, n); }
  void GarbleRequests(int n) { Set(&garble_requests_, n); }
  // Every reply waits `ms` before it is sent, for the next n replies.
  void DelayReplies(int ms, int n) {
    std::lock_guard lock(mutex_);
    delay_ms_ = ms;
    delayed_replies_ = n;
  }
  // Closes the master side: the cable is pulled.
  void Disconnect();
  // Cuts (or mends) the wire of chamber `c`'s sensor (0..2).
  void BreakSensor(int c, bool broken = true) {
    std::lock_guard lock(mutex_);
    hal_.broken[c] = broken;
  }

  // Every complete line received, as received.
  std::vector<std::string> ReceivedLines();
  softik_fw::State state();
  Vec3 valves_kpa();
  Vec3 pressures_kpa();
  double max_valve_kpa_seen();

 private:
  void Set(int* counter, int n) {
    std::lock_guard lock(mutex_);
    *counter = n;
  }
  static bool Take(int* counter);
  void Loop();
  void Send(const std::string& line);

  std::mutex mutex_;
  int master_ = -1;
  std::string port_;
  PlantHal hal_;
  PtyHal pty_hal_;
  softik_fw::Controller controller_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<bool> stop_{false};
  bool disconnect_ = false;
  int garble_replies_ = 0, truncate_replies_ = 0, drop_replies_ = 0, garble_requests_ = 0;
  int delay_ms_ = 0, delayed_replies_ = 0;
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::string>> outbox_;
  std::string rx_line_;
  bool garble_this_line_ = false;
  std::vector<std::string> received_;
  std::thread thread_;
};

}  // namespace softik::testing
