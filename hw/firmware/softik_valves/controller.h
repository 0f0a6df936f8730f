// The valve controller's protocol and safety logic (hw/PROTOCOL.md), in plain
// C++11 with no heap and no library, so the same file runs on the Arduino
// Mega (softik_valves.ino) and on the host, where tests/hw_real drive it.
//
//   softik_fw::Controller c(config, &hal);   // hal: valves, sensors, serial
//   c.Begin(millis());
//   while (true) { while (byte available) c.OnByte(b, millis()); c.Tick(millis()); }
//
// Safety, enforced here whatever the host sends: a set-point outside
// [min, max] is refused with ERR LIMIT and changes nothing; the valves are
// written only through one function that clamps to the limits again; every
// chamber is vented when no valid line has arrived for watchdog_ms while
// pressurised, and when a sensor reads above trip or outside its range (a
// fault latched until VENT).
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace softik_fw {

const int kChambers = 3;
const int kProtocolVersion = 1;
const int kMaxLineLength = 100;  // characters before the '\n'

// Error codes of ERR replies (hw/PROTOCOL.md).
enum ErrorCode {
  kErrCrc = 1,          // checksum missing or wrong: the line was ignored
  kErrSyntax = 2,       // no sequence number, line too long, bad characters
  kErrUnknown = 3,      // unknown command
  kErrLimit = 4,        // a set-point outside the firmware's limits: nothing changed
  kErrArgument = 5,     // wrong number of arguments or not a number
  kErrUnsupported = 6,  // a command this device does not implement (TIP on the bench)
  kErrFault = 7,        // an overpressure or sensor fault latched: VENT clears it
};
const char* ErrorName(int code);

struct Config {
  int32_t min_milli_kpa = 0;         // hard limits, milli-kPa gauge
  int32_t max_milli_kpa = 200000;
  int32_t trip_milli_kpa = 230000;   // any sensor above this: vent, latch a fault
  // A reading outside [sensor_min, sensor_max] is no pressure but a broken
  // sensor or wire (a 1-5 V sensor below 0.5 V, or at the ADC's rail): vent,
  // send EVT SENSOR, latch a fault. The defaults are 0.5 V and 4.95 V of a
  // 1-5 V = 0-1 MPa sensor.
  int32_t sensor_min_milli_kpa = -125000;
  int32_t sensor_max_milli_kpa = 987500;
  uint32_t watchdog_ms = 250;        // host silence that vents every chamber
  const char* name = "softik-valves";
  const char* version = "1.0.0";
};

// The hardware seen by the controller. The host tests implement it with a
// simulated plant; the sketch with PWM outputs and the ADC.
class Hal {
 public:
  // Commands valve `chamber` (0..2) to `milli_kpa` (already within the limits).
  virtual void WriteValve(int chamber, int32_t milli_kpa) = 0;
  // The sensor of `chamber`, milli-kPa gauge.
  virtual int32_t ReadSensor(int chamber) = 0;
  // Sends one protocol line; `line` has no '\n', the Hal appends it.
  virtual void SendLine(const char* line) = 0;

 protected:
  ~Hal() {}
};

enum State {
  kVented = 0,    // all chambers at 0 (start, VENT)
  kActive = 1,    // holding set-points
  kWatchdog = 2,  // vented by the watchdog; the next SET re-arms
  kFault = 3,     // vented by an overpressure trip or a sensor fault; VENT clears
};
const char* StateName(State state);

class Controller {
 public:
  Controller(const Config& config, Hal* hal);

  // Vents every chamber; call once at start-up.
  void Begin(uint32_t now_ms);
  // Feeds one received byte; a complete line is handled at its '\n'.
  void OnByte(char c, uint32_t now_ms);
  // Runs the watchdog, the overpressure and the sensor checks; call often
  // (every few ms).
  void Tick(uint32_t now_ms);

  State state() const { return state_; }
  int32_t setpoint_milli_kpa(int chamber) const { return setpoint_[chamber]; }
  uint32_t lines_ok() const { return lines_ok_; }
  uint32_t lines_rejected() const { return lines_rejected_; }
  uint32_t watchdog_trips() const { return watchdog_trips_; }

 private:
  void HandleLine(uint32_t now_ms);
  // Vents and latches a fault (sending its event) if a sensor reads above
  // the trip level or outside its range; true if a fault is latched.
  bool CheckSensors();
  void HandleCommand(uint16_t seq, char** words, int n);
  // The only writer of the valves: clamps to the limits once more.
  void ApplySetpoints(const int32_t* milli_kpa);
  void VentAll();
  void SendErr(uint16_t seq, int code);
  // Appends "*CRC" to body_ (length body_len_) and sends it.
  void SendBody();
  void Append(const char* text);
  void AppendUnsigned(uint32_t value);
  void AppendMilli(int32_t milli);

  Config config_;
  Hal* hal_;
  State state_ = kVented;
  int32_t setpoint_[kChambers] = {0, 0, 0};
  uint32_t last_rx_ms_ = 0;
  char line_[kMaxLineLength + 1];
  int line_len_ = 0;
  bool overflow_ = false;  // the line grew past kMaxLineLength
  bool bad_byte_ = false;  // the line holds a byte outside 0x20..0x7E
  char body_[kMaxLineLength + 8];
  int body_len_ = 0;
  uint32_t lines_ok_ = 0;
  uint32_t lines_rejected_ = 0;
  uint32_t watchdog_trips_ = 0;
};

// Parses a decimal "-12.345" (at most 7 integer digits; digits past the
// third decimal are dropped, toward zero) into milli-units; false otherwise.
bool ParseMilli(const char* text, int32_t* milli);

}  // namespace softik_fw
