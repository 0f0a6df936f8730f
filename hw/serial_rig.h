// The real rig over a serial port: the softik valve firmware (hw/firmware/)
// spoken to with the rig protocol (hw/PROTOCOL.md) through termios, and the
// tip measured by the stereo cameras (hw/stereo_tracker.h) or, for a
// simulator behind a serial port, by the device's own TIP.
//
//   auto rig = OpenSerialRig("/dev/ttyACM0", rig_options);   // --rig serial:/dev/ttyACM0
#pragma once

#include <memory>
#include <string>

#include "hw/protocol_client.h"
#include "hw/rig.h"
#include "hw/tip_sensor.h"

namespace softik {

struct SerialOptions {
  SerialOptions();
  // Serial defaults: 100 ms per attempt (a reply takes < 10 ms; keep it well
  // below the firmware's 250 ms watchdog, so a lost reply cannot leave the
  // line silent long enough to vent), 3 retries, 100 ms heartbeat, 500 ms
  // dwell after the pressures settle.
  ProtocolRigOptions protocol;
  int baud = 115200;            // one of 9600, 19200, 38400, 57600, 115200, 230400

  bool IsValid(std::string* error) const;
};

class SerialRig : public ProtocolRig {
 public:
  // Opens and locks `port`, sets it raw at options.baud, connects (HELLO,
  // LIMITS, VENT). `tip` may be null: then MeasureTip asks the device.
  // Throws an input Error for a port that cannot be opened, a runtime Error
  // when the device does not answer.
  SerialRig(const std::string& port, const SerialOptions& options,
            std::unique_ptr<TipSensor> tip = nullptr);
  ~SerialRig() override;

  Vec3 MeasureTip() override;

 private:
  std::string ClosedReason() override;
  int fd_ = -1;
  std::string port_;
  std::unique_ptr<TipSensor> tip_;
};

// The factory's "serial:PORT" branch: limits from options.limits, cameras
// from options.cameras_path when given.
std::unique_ptr<Rig> OpenSerialRig(const std::string& port, const RigOptions& options);

}  // namespace softik
