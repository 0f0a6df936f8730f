#include "hw/serial_rig.h"

#include <fcntl.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "hw/stereo_tracker.h"

namespace softik {
namespace {

bool BaudConstant(int baud, speed_t* speed) {
  switch (baud) {
    case 9600: *speed = B9600; return true;
    case 19200: *speed = B19200; return true;
    case 38400: *speed = B38400; return true;
    case 57600: *speed = B57600; return true;
    case 115200: *speed = B115200; return true;
    case 230400: *speed = B230400; return true;
    default: return false;
  }
}

}  // namespace

SerialOptions::SerialOptions() {
  protocol.reply_timeout_ms = 100;
  protocol.dwell_ms = 500;
}

bool SerialOptions::IsValid(std::string* error) const {
  speed_t speed;
  if (!BaudConstant(baud, &speed)) {
    if (error) *error = "unsupported baud rate " + std::to_string(baud);
    return false;
  }
  return protocol.IsValid(error);
}

SerialRig::SerialRig(const std::string& port, const SerialOptions& options,
                     std::unique_ptr<TipSensor> tip)
    : ProtocolRig(options.protocol, "serial " + port), port_(port), tip_(std::move(tip)) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("serial " + port + ": " + why);
  fd_ = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw InputError("serial " + port + ": cannot open: " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw RuntimeError("serial " + port + ": in use by another program");
  }
  termios tio{};
  speed_t speed = B115200;
  BaudConstant(options.baud, &speed);
  if (::tcgetattr(fd_, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw InputError("serial " + port + ": not a serial port: " + std::strerror(err));
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    throw RuntimeError("serial " + port + ": cannot configure: " + std::strerror(err));
  }
  ::tcflush(fd_, TCIOFLUSH);
  try {
    Connect(std::make_unique<FdLineChannel>(fd_, fd_));
  } catch (...) {
    Disconnect();
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

SerialRig::~SerialRig() {
  Disconnect();
  if (fd_ >= 0) ::close(fd_);
}

std::string SerialRig::ClosedReason() {
  return "the port " + port_ + " was closed or unplugged";
}

Vec3 SerialRig::MeasureTip() {
  if (!tip_) return ProtocolRig::MeasureTip();
  CheckNotVentedBehindOurBack();
  const Vec3 tip = tip_->MeasureTipMm();
  // The chambers must still hold their pressures after the frames were taken.
  ReadPressures();
  CheckNotVentedBehindOurBack();
  return tip;
}

std::unique_ptr<Rig> OpenSerialRig(const std::string& port, const RigOptions& options) {
  if (port.empty()) throw InputError("--rig serial:PORT: the port is empty");
  SerialOptions serial;
  serial.protocol.limits = options.limits;
  std::unique_ptr<TipSensor> tip;
  if (!options.cameras_path.empty()) {
    tip = OpenCameraTipSensor(options.cameras_path);
    serial.protocol.length_at_rest_mm = tip->length_at_rest_mm();
  }
  return std::make_unique<SerialRig>(port, serial, std::move(tip));
}

}  // namespace softik
