// softik valve controller for an Arduino Mega 2560 (hw/README_real_rig.md).
// Three SMC ITV0030 proportional valves set by 12-bit PWM on Timer1 (pins 11,
// 12, 13) through an RC filter and a x2 op-amp stage (0-10 V = 0-500 kPa);
// three SMC ISE80H sensors on A0-A2 (1-5 V = 0-1 MPa). The protocol, the
// hard limit and the 250 ms host watchdog live in controller.cpp, which the
// host's tests also run. The AVR watchdog resets the board (valves vented)
// if this loop ever hangs.
#include <Arduino.h>
#include <avr/wdt.h>

#include "controller.h"

namespace {

// ITV0030 command input: 0..10 V for 0..500 kPa; the PWM gives 0..5 V and the
// op-amp stage doubles it, so duty = p / 500 kPa.
const int32_t kValveFullScaleMilliKpa = 500000;
const uint16_t kPwmTop = 4095;  // 16 MHz / 4096 = 3.9 kHz, 12-bit
// ISE80H analog output: 1 V at 0 MPa, 5 V at 1 MPa (datasheet, 1-5 V type).
const int32_t kSensorFullScaleMilliKpa = 1000000;
const uint8_t kSensorPins[softik_fw::kChambers] = {A0, A1, A2};
const int kOversample = 8;

class MegaHal : public softik_fw::Hal {
 public:
  void WriteValve(int chamber, int32_t milli_kpa) override {
    if (milli_kpa < 0) milli_kpa = 0;
    if (milli_kpa > kValveFullScaleMilliKpa) milli_kpa = kValveFullScaleMilliKpa;
    const uint16_t duty = static_cast<uint16_t>(
        (static_cast<uint32_t>(milli_kpa) * kPwmTop + kValveFullScaleMilliKpa / 2) /
        kValveFullScaleMilliKpa);
    switch (chamber) {
      case 0: OCR1A = duty; break;
      case 1: OCR1B = duty; break;
      case 2: OCR1C = duty; break;
      default: break;
    }
  }

  int32_t ReadSensor(int chamber) override {
    int32_t sum = 0;
    for (int i = 0; i < kOversample; ++i) sum += analogRead(kSensorPins[chamber]);
    // counts (0..1023 for 0..5 V) -> volts x 1000, then 1..5 V -> 0..1 MPa.
    const int32_t millivolts = sum * 5000L / (1023L * kOversample);
    return (millivolts - 1000L) * (kSensorFullScaleMilliKpa / 4000L);
  }

  void SendLine(const char* line) override {
    Serial.print(line);
    Serial.print('\n');
  }
};

MegaHal hal;
softik_fw::Config MakeConfig() {
  softik_fw::Config c;
  c.min_milli_kpa = 0;
  c.max_milli_kpa = 200000;   // the paper's rig: 200 kPa, enforced here whatever the host says
  c.trip_milli_kpa = 230000;  // a sensor above this vents everything and latches a fault
  c.watchdog_ms = 250;
  return c;
}
softik_fw::Controller controller(MakeConfig(), &hal);

void SetupPwm() {
  // Outputs low (vented) before the timer runs.
  DDRB |= _BV(PB5) | _BV(PB6) | _BV(PB7);
  OCR1A = 0;
  OCR1B = 0;
  OCR1C = 0;
  // Fast PWM, TOP = ICR1 (mode 14), non-inverting on A, B and C, no prescaler.
  TCCR1A = _BV(COM1A1) | _BV(COM1B1) | _BV(COM1C1) | _BV(WGM11);
  TCCR1B = _BV(WGM13) | _BV(WGM12) | _BV(CS10);
  ICR1 = kPwmTop;
}

}  // namespace

void setup() {
  wdt_disable();
  SetupPwm();
  analogReference(DEFAULT);
  Serial.begin(115200);
  controller.Begin(millis());
  wdt_enable(WDTO_500MS);
}

void loop() {
  while (Serial.available() > 0) controller.OnByte(static_cast<char>(Serial.read()), millis());
  controller.Tick(millis());
  wdt_reset();
}
