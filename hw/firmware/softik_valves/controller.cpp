#include "controller.h"

#include "crc16.h"

namespace softik_fw {
namespace {

bool Equal(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// "1".."65535" -> seq; false for 0, overflow or non-digits.
bool ParseSeq(const char* text, uint16_t* seq) {
  uint32_t value = 0;
  int digits = 0;
  for (; *text != '\0'; ++text, ++digits) {
    if (*text < '0' || *text > '9' || digits >= 5) return false;
    value = value * 10u + static_cast<uint32_t>(*text - '0');
  }
  if (digits == 0 || value == 0 || value > 65535u) return false;
  *seq = static_cast<uint16_t>(value);
  return true;
}

}  // namespace

const char* ErrorName(int code) {
  switch (code) {
    case kErrCrc: return "CRC";
    case kErrSyntax: return "SYNTAX";
    case kErrUnknown: return "UNKNOWN";
    case kErrLimit: return "LIMIT";
    case kErrArgument: return "ARGUMENT";
    case kErrUnsupported: return "UNSUPPORTED";
    case kErrFault: return "FAULT";
    default: return "ERROR";
  }
}

const char* StateName(State state) {
  switch (state) {
    case kVented: return "vented";
    case kActive: return "active";
    case kWatchdog: return "watchdog";
    case kFault: return "fault";
  }
  return "fault";
}

bool ParseMilli(const char* text, int32_t* milli) {
  bool negative = false;
  if (*text == '-') {
    negative = true;
    ++text;
  }
  int32_t whole = 0;
  int int_digits = 0;
  while (*text >= '0' && *text <= '9') {
    if (++int_digits > 7) return false;
    whole = whole * 10 + (*text - '0');
    ++text;
  }
  int32_t frac = 0;
  int frac_digits = 0;
  if (*text == '.') {
    ++text;
    while (*text >= '0' && *text <= '9') {
      if (frac_digits < 3) frac = frac * 10 + (*text - '0');
      ++frac_digits;
      ++text;
    }
  }
  if (*text != '\0' || (int_digits == 0 && frac_digits == 0)) return false;
  for (int d = frac_digits; d < 3; ++d) frac *= 10;
  // Seven integer digits overflow int32 milli-units: saturate, which is still
  // outside any pressure limit and so refused as such.
  const int32_t kMaxMilli = 2147483647;
  const int32_t value = whole > (kMaxMilli - 999) / 1000 ? kMaxMilli : whole * 1000 + frac;
  *milli = negative ? -value : value;
  return true;
}

Controller::Controller(const Config& config, Hal* hal) : config_(config), hal_(hal) {
  line_[0] = '\0';
  body_[0] = '\0';
}

void Controller::Begin(uint32_t now_ms) {
  last_rx_ms_ = now_ms;
  line_len_ = 0;
  overflow_ = false;
  bad_byte_ = false;
  VentAll();
  state_ = kVented;
}

void Controller::OnByte(char c, uint32_t now_ms) {
  if (c == '\r') return;
  if (c == '\n') {
    if (overflow_ || bad_byte_) {
      ++lines_rejected_;
      SendErr(0, kErrSyntax);
    } else if (line_len_ > 0) {
      line_[line_len_] = '\0';
      HandleLine(now_ms);
    }
    line_len_ = 0;
    overflow_ = false;
    bad_byte_ = false;
    return;
  }
  // Lines are printable ASCII: a NUL or any other control or 8-bit byte
  // makes the whole line a SYNTAX error (and is never stored).
  if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) {
    bad_byte_ = true;
    return;
  }
  if (line_len_ >= kMaxLineLength) {
    overflow_ = true;
    return;
  }
  line_[line_len_++] = c;
}

void Controller::Tick(uint32_t now_ms) {
  if (state_ == kActive && static_cast<uint32_t>(now_ms - last_rx_ms_) > config_.watchdog_ms) {
    VentAll();
    state_ = kWatchdog;
    ++watchdog_trips_;
    body_len_ = 0;
    Append("0 EVT WATCHDOG");
    SendBody();
  }
  CheckSensors();
}

bool Controller::CheckSensors() {
  if (state_ == kFault) return true;
  for (int i = 0; i < kChambers; ++i) {
    const int32_t m = hal_->ReadSensor(i);
    const bool broken = m < config_.sensor_min_milli_kpa || m > config_.sensor_max_milli_kpa;
    if (broken || m > config_.trip_milli_kpa) {
      VentAll();
      state_ = kFault;
      body_len_ = 0;
      Append(broken ? "0 EVT SENSOR " : "0 EVT OVERPRESSURE ");
      AppendUnsigned(static_cast<uint32_t>(i + 1));
      SendBody();
      return true;
    }
  }
  return false;
}

void Controller::HandleLine(uint32_t now_ms) {
  // "<body>*XXXX": the checksum covers the body.
  int star = -1;
  for (int i = line_len_ - 1; i >= 0; --i) {
    if (line_[i] == '*') {
      star = i;
      break;
    }
  }
  if (star < 0 || line_len_ - star != 5) {
    ++lines_rejected_;
    SendErr(0, kErrCrc);
    return;
  }
  uint16_t expected = 0;
  for (int i = star + 1; i < line_len_; ++i) {
    const int v = HexValue(line_[i]);
    if (v < 0) {
      ++lines_rejected_;
      SendErr(0, kErrCrc);
      return;
    }
    expected = static_cast<uint16_t>((expected << 4) | v);
  }
  if (Crc16(line_, static_cast<size_t>(star)) != expected) {
    ++lines_rejected_;
    SendErr(0, kErrCrc);
    return;
  }
  line_[star] = '\0';
  // Words: the first kMaxWords are kept, the rest only counted (OnByte has
  // already refused every byte outside 0x20..0x7E).
  const int kMaxWords = 8;
  char* words[kMaxWords];
  int n = 0;
  char* p = line_;
  while (*p != '\0') {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    if (n < kMaxWords) words[n] = p;
    ++n;
    while (*p != '\0' && *p != ' ') ++p;
  }
  uint16_t seq = 0;
  if (n < 2 || !ParseSeq(words[0], &seq)) {
    ++lines_rejected_;
    SendErr(0, kErrSyntax);
    return;
  }
  // A valid line: the host is alive. Only here does a line feed the watchdog.
  last_rx_ms_ = now_ms;
  ++lines_ok_;
  if (n > kMaxWords) {
    SendErr(seq, kErrArgument);
    return;
  }
  HandleCommand(seq, words + 1, n - 1);
}

void Controller::HandleCommand(uint16_t seq, char** words, int n) {
  const char* verb = words[0];
  body_len_ = 0;
  AppendUnsigned(seq);
  if (Equal(verb, "HELLO") || Equal(verb, "LIMITS") || Equal(verb, "READ") ||
      Equal(verb, "VENT") || Equal(verb, "PING") || Equal(verb, "TIP")) {
    if (n != 1) {
      SendErr(seq, kErrArgument);
      return;
    }
  }
  if (Equal(verb, "HELLO")) {
    Append(" OK HELLO ");
    AppendUnsigned(kProtocolVersion);
    Append(" ");
    Append(config_.name);
    Append(" ");
    Append(config_.version);
    Append(" set,read,vent,ping,limits");
  } else if (Equal(verb, "LIMITS")) {
    Append(" OK LIMITS ");
    AppendMilli(config_.min_milli_kpa);
    Append(" ");
    AppendMilli(config_.max_milli_kpa);
  } else if (Equal(verb, "READ")) {
    Append(" OK READ");
    for (int i = 0; i < kChambers; ++i) {
      Append(" ");
      AppendMilli(hal_->ReadSensor(i));
    }
  } else if (Equal(verb, "VENT")) {
    VentAll();
    state_ = kVented;
    Append(" OK VENT");
  } else if (Equal(verb, "PING")) {
    Append(" OK PING ");
    Append(StateName(state_));
  } else if (Equal(verb, "SET")) {
    int32_t p[kChambers];
    if (n != 1 + kChambers) {
      SendErr(seq, kErrArgument);
      return;
    }
    for (int i = 0; i < kChambers; ++i) {
      if (!ParseMilli(words[1 + i], &p[i])) {
        SendErr(seq, kErrArgument);
        return;
      }
    }
    for (int i = 0; i < kChambers; ++i) {
      if (p[i] < config_.min_milli_kpa || p[i] > config_.max_milli_kpa) {
        SendErr(seq, kErrLimit);
        return;
      }
    }
    // The sensors are checked once more right before a SET is applied, so a
    // fault is latched even when VENT and SET arrive between two Ticks.
    if (CheckSensors()) {
      SendErr(seq, kErrFault);
      return;
    }
    ApplySetpoints(p);
    state_ = kActive;
    Append(" OK SET");
    for (int i = 0; i < kChambers; ++i) {
      Append(" ");
      AppendMilli(setpoint_[i]);
    }
  } else if (Equal(verb, "TIP")) {
    SendErr(seq, kErrUnsupported);
    return;
  } else {
    SendErr(seq, kErrUnknown);
    return;
  }
  SendBody();
}

void Controller::ApplySetpoints(const int32_t* milli_kpa) {
  for (int i = 0; i < kChambers; ++i) {
    int32_t p = milli_kpa[i];
    if (p > config_.max_milli_kpa) p = config_.max_milli_kpa;
    if (p < config_.min_milli_kpa) p = config_.min_milli_kpa;
    setpoint_[i] = p;
    hal_->WriteValve(i, p);
  }
}

void Controller::VentAll() {
  // Vented is 0 kPa gauge, or the lower limit when that is above 0.
  const int32_t safe = config_.min_milli_kpa > 0 ? config_.min_milli_kpa : 0;
  const int32_t p[kChambers] = {safe, safe, safe};
  ApplySetpoints(p);
}

void Controller::SendErr(uint16_t seq, int code) {
  body_len_ = 0;
  AppendUnsigned(seq);
  Append(" ERR ");
  AppendUnsigned(static_cast<uint32_t>(code));
  Append(" ");
  Append(ErrorName(code));
  SendBody();
}

void Controller::Append(const char* text) {
  while (*text != '\0' && body_len_ < kMaxLineLength - 5) body_[body_len_++] = *text++;
  body_[body_len_] = '\0';
}

void Controller::AppendUnsigned(uint32_t value) {
  char digits[11];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0 && n < 10);
  char text[11];
  for (int i = 0; i < n; ++i) text[i] = digits[n - 1 - i];
  text[n] = '\0';
  Append(text);
}

void Controller::AppendMilli(int32_t milli) {
  if (milli < 0) {
    Append("-");
    milli = -milli;
  }
  const uint32_t m = static_cast<uint32_t>(milli);
  AppendUnsigned(m / 1000u);
  char frac[5] = {'.', static_cast<char>('0' + (m / 100u) % 10u),
                  static_cast<char>('0' + (m / 10u) % 10u), static_cast<char>('0' + m % 10u),
                  '\0'};
  Append(frac);
}

void Controller::SendBody() {
  static const char kHex[] = "0123456789ABCDEF";
  const uint16_t crc = Crc16(body_, static_cast<size_t>(body_len_));
  body_[body_len_++] = '*';
  for (int shift = 12; shift >= 0; shift -= 4) body_[body_len_++] = kHex[(crc >> shift) & 0xF];
  body_[body_len_] = '\0';
  hal_->SendLine(body_);
}

}  // namespace softik_fw
