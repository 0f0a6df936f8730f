// The valve firmware's ELF (hw/firmware) running on an emulated ATmega2560
// (Debian's libsimavr): UART0 bridged to the test at the wire's byte rate,
// the sensor voltages set on ADC0-ADC2, the valve duty measured from the
// edges of the PWM pins (PB5, PB6, PB7 = Arduino pins 11, 12, 13).
//
//   SimChip chip(SOFTIK_FIRMWARE_ELF);
//   chip.SetSensorVolts(0, 1.0);                // 0 kPa on chamber 1
//   chip.Send(Framed("1 HELLO"));
//   auto line = chip.RunUntilLine(20.0);        // simulated ms
//
// Time is the chip's own (cycles at 16 MHz since reset); nothing here waits
// for the wall clock except RunPaced, which keeps the chip from running ahead
// of it (for a host on the other end of a pty).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

struct avr_t;
struct avr_irq_t;

namespace softik::testing {

// "<body>*CRC\n" as the host sends it.
std::string Framed(const std::string& body);

class SimChip {
 public:
  static constexpr int kChambers = 3;

  // Loads `elf_path` and resets the chip; throws std::runtime_error when the
  // file cannot be read.
  explicit SimChip(const std::string& elf_path);
  ~SimChip();
  SimChip(const SimChip&) = delete;
  SimChip& operator=(const SimChip&) = delete;

  struct Line {
    double t_first_ms;  // when its first byte left the chip
    double t_ms;        // when its '\n' did
    std::string text;   // without the '\n'
  };

  // Simulated time since reset.
  double now_ms() const;
  std::uint64_t cycle() const;
  // Runs the chip for `ms` of simulated time. A crashed or stopped core
  // throws std::runtime_error.
  void RunFor(double ms);
  // Runs until a complete line has arrived (returned and removed from the
  // received lines) or `timeout_ms` passed (nullopt).
  std::optional<Line> RunUntilLine(double timeout_ms);
  // Runs until `n` lines have arrived or `timeout_ms` passed; returns them all.
  std::vector<Line> RunUntilLines(std::size_t n, double timeout_ms);
  // Runs the chip for `ms` of wall time, never ahead of the wall clock
  // (it may fall behind on a slow machine), calling `between` about every
  // simulated millisecond.
  void RunPaced(double ms, const std::function<void()>& between);

  // Queues bytes for the chip's RX pin; they arrive one per byte time of the
  // baud rate the firmware set (about 87 us at 115200), as on a wire.
  void Send(const std::string& bytes);
  bool sending() const { return !tx_queue_.empty(); }
  // When the last byte queued by Send reached the chip's receiver.
  double last_byte_in_ms() const { return last_byte_in_ms_; }
  // Lines received so far and not yet taken; a partial line stays.
  std::vector<Line> TakeLines();
  // Every byte the chip has sent.
  const std::string& received_bytes() const { return rx_all_; }

  // The voltage on ADC0..2 (sensors of chambers 1..3), volts.
  void SetSensorVolts(int chamber, double volts);
  // Called at each conversion start on a sensor channel: returns the volts
  // (overrides SetSensorVolts), e.g. from a plant driven by Duty().
  void SetSensorModel(std::function<double(int chamber, double t_ms)> model) {
    sensor_model_ = std::move(model);
  }

  // The duty (0..1) of chamber `c`'s PWM pin over its last 8 full periods
  // (fewer if it has not toggled that often), or the steady level when it
  // has not toggled for two periods (and, until it has toggled for a full
  // period, the steady level before).
  double Duty(int c) const;
  // The pin's direction and level now.
  bool PinIsOutput(int c) const;
  bool PinLevel(int c) const;
  // The simulated time at which the pin first became an output driven low,
  // or a negative number if it has not.
  double PinOutputLowSinceMs(int c) const { return pin_output_low_ms_[c]; }

  // Reads a data-space byte (registers, RAM).
  std::uint8_t Peek(std::uint16_t address) const;

 private:
  static void OnUartOut(avr_irq_t* irq, std::uint32_t value, void* self);
  static void OnPin(avr_irq_t* irq, std::uint32_t value, void* self);
  static void OnAdcTrigger(avr_irq_t* irq, std::uint32_t value, void* self);
  static std::uint64_t FeedByte(avr_t* avr, std::uint64_t when, void* self);
  void ScheduleFeed();
  void NotePinStates();
  void Step(std::uint64_t until_cycle);

  avr_t* avr_ = nullptr;
  avr_irq_t* uart_in_ = nullptr;
  avr_irq_t* adc_in_ = nullptr;
  avr_irq_t* pin_irq_[kChambers] = {nullptr, nullptr, nullptr};
  std::deque<char> tx_queue_;
  bool feeding_ = false;
  std::string rx_partial_;
  double rx_partial_start_ms_ = 0;
  double last_byte_in_ms_ = -1;
  bool pins_settled_ = false;
  std::string rx_all_;
  std::vector<Line> lines_;
  std::function<double(int, double)> sensor_model_;
  double volts_[kChambers] = {1.0, 1.0, 1.0};

  struct PinEdges {
    static constexpr int kPeriods = 8;
    bool level = false;
    std::uint64_t last_rise = 0, last_fall = 0, last_edge = 0;
    std::uint64_t period[kPeriods] = {}, high[kPeriods] = {};
    int periods = 0;  // measured since it began toggling, at most kPeriods kept
    bool level_before = false;  // the steady level before it began toggling
    bool has_rise = false;
  };
  PinEdges pins_[kChambers];
  double pin_output_low_ms_[kChambers] = {-1, -1, -1};
};

}  // namespace softik::testing
