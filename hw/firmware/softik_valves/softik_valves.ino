// softik valve controller for an Arduino Mega 2560 (hw/README_real_rig.md).
// Three SMC ITV0030 proportional valves set by 12-bit PWM on Timer1 (pins 11,
// 12, 13) through an RC filter and a x2 op-amp stage (0-10 V = 0-500 kPa);
// three SMC ISE80H sensors on A0-A2 (1-5 V = 0-1 MPa). The protocol, the
// hard limit and the 250 ms host watchdog live in controller.cpp, which the
// host's tests also run. The AVR watchdog resets the board (valves vented)
// if this loop ever hangs.
//
// The loop never waits: the ADC converts in the background (one conversion
// started or collected per pass) and the serial port is read every pass, so
// a pass takes tens of microseconds and the receive buffer (256 bytes, set in
// the Makefile) holds whatever a host sends ahead of the replies.
#include <Arduino.h>
#include <avr/wdt.h>

#include "controller.h"

// Runs in the C runtime's start-up (.init3), before the data and bss set-up,
// the constructors and the Arduino core's init(): the valve pins become
// outputs driven low within microseconds of a reset, and a watchdog reset's
// short timeout is cleared. From the reset itself to here (and through the
// bootloader) the pins are inputs; pull-downs on the valve drivers' inputs
// hold the valves at 0 V then (hw/README_real_rig.md, Wiring).
void ValvePinsLowAtReset() __attribute__((naked, used, section(".init3")));
void ValvePinsLowAtReset() {
  PORTB &= static_cast<uint8_t>(~(_BV(PB5) | _BV(PB6) | _BV(PB7)));
  DDRB |= _BV(PB5) | _BV(PB6) | _BV(PB7);
  MCUSR = 0;
  wdt_disable();
}

namespace {

// ITV0030 command input: 0..10 V for 0..500 kPa; the PWM gives 0..5 V and the
// op-amp stage doubles it, so duty = p / 500 kPa.
const int32_t kValveFullScaleMilliKpa = 500000;
const uint16_t kPwmTop = 4095;  // 16 MHz / 4096 = 3.9 kHz, 12-bit
// ISE80H analog output: 1 V at 0 MPa, 5 V at 1 MPa (datasheet, 1-5 V type).
const int32_t kSensorFullScaleMilliKpa = 1000000;
const int kOversample = 8;
// A 1-5 V sensor never reads below 1 V: below 0.5 V its wire is broken; at
// 4.95 V the ADC (5 V reference) is at its rail, beyond the sensor's range.
const int32_t kSensorFaultLowMillivolts = 500;
const int32_t kSensorFaultHighMillivolts = 4950;

int32_t MillivoltsToMilliKpa(int32_t millivolts) {
  return (millivolts - 1000L) * (kSensorFullScaleMilliKpa / 4000L);
}

// The sensors of A0..A2, sampled in the background: Poll() collects a
// finished conversion and starts the next one (about 104 us each at the
// core's ADC clock of 125 kHz), so no pass of the loop waits for the ADC.
// A chamber's reading is the mean of its last kOversample conversions,
// renewed every 3 x 8 conversions (about 2.5 ms); when one of them is outside
// the sensor's range, that one, so a cut or shorted wire is reported as such
// and never as the pressures in between.
class Sensors {
 public:
  // Fills every reading once (blocking, at start-up), then starts sampling.
  void Begin() {
    for (int c = 0; c < softik_fw::kChambers; ++c) {
      int32_t sum = 0;
      for (int i = 0; i < kOversample; ++i) sum += analogRead(A0 + c);
      millivolts_[c] = sum * 5000L / (1023L * kOversample);
    }
    channel_ = 0;
    count_ = 0;
    sum_ = 0;
    Start();
  }

  void Poll() {
    if (ADCSRA & _BV(ADSC)) return;  // converting
    const int32_t counts = ADC;
    sum_ += counts;
    if (counts < min_) min_ = counts;
    if (counts > max_) max_ = counts;
    if (++count_ == kOversample) {
      int32_t mv = sum_ * 5000L / (1023L * kOversample);
      const int32_t min_mv = min_ * 5000L / 1023L, max_mv = max_ * 5000L / 1023L;
      if (min_mv < kSensorFaultLowMillivolts) mv = min_mv;
      if (max_mv > kSensorFaultHighMillivolts) mv = max_mv;
      millivolts_[channel_] = mv;
      count_ = 0;
      sum_ = 0;
      min_ = 1023;
      max_ = 0;
      channel_ = (channel_ + 1) % softik_fw::kChambers;
    }
    Start();
  }

  int32_t millivolts(int chamber) const { return millivolts_[chamber]; }

 private:
  void Start() {
    ADCSRB &= static_cast<uint8_t>(~_BV(MUX5));     // A0..A7
    ADMUX = _BV(REFS0) | (channel_ & 0x07);          // AVCC reference, as analogRead(DEFAULT)
    ADCSRA |= _BV(ADSC);
  }

  int32_t millivolts_[softik_fw::kChambers] = {0, 0, 0};
  uint8_t channel_ = 0;
  uint8_t count_ = 0;
  int32_t sum_ = 0;
  int32_t min_ = 1023;
  int32_t max_ = 0;
};

Sensors sensors;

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

  // 1..5 V -> 0..1 MPa.
  int32_t ReadSensor(int chamber) override {
    return MillivoltsToMilliKpa(sensors.millivolts(chamber));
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
  c.sensor_min_milli_kpa = MillivoltsToMilliKpa(kSensorFaultLowMillivolts);
  c.sensor_max_milli_kpa = MillivoltsToMilliKpa(kSensorFaultHighMillivolts);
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
  sensors.Begin();
  Serial.begin(115200);
  controller.Begin(millis());
  wdt_enable(WDTO_500MS);
}

void loop() {
  while (Serial.available() > 0) {
    controller.OnByte(static_cast<char>(Serial.read()), millis());
    sensors.Poll();
  }
  sensors.Poll();
  controller.Tick(millis());
  wdt_reset();
}
