#include "sim_chip.h"

#include <simavr/avr_adc.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "crc16.h"

// simavr keeps a few blocks to the end of the process (its ELF symbol
// table among them): not this test's leaks.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() { return "leak:libsimavr\n"; }

namespace softik::testing {
namespace {

constexpr std::uint32_t kFrequency = 16000000;
// ATmega2560 data-space addresses.
constexpr std::uint16_t kDdrB = 0x24, kPortB = 0x25;
constexpr std::uint16_t kUcsr0A = 0xC0, kUcsr0B = 0xC1, kUbrr0L = 0xC4, kUbrr0H = 0xC5;
constexpr int kValvePin[SimChip::kChambers] = {5, 6, 7};  // PB5..PB7 = OC1A..OC1C

}  // namespace

std::string Framed(const std::string& body) {
  char crc[8];
  std::snprintf(crc, sizeof crc, "*%04X\n", softik_fw::Crc16(body.data(), body.size()));
  return body + crc;
}

SimChip::SimChip(const std::string& elf_path) {
  elf_firmware_t fw;
  std::memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(elf_path.c_str(), &fw) != 0) {
    throw std::runtime_error("cannot read the firmware " + elf_path);
  }
  std::strcpy(fw.mmcu, "atmega2560");
  fw.frequency = kFrequency;
  fw.vcc = fw.avcc = fw.aref = 5000;
  avr_ = avr_make_mcu_by_name("atmega2560");
  if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega2560");
  avr_init(avr_);
  avr_load_firmware(avr_, &fw);
  // avr_load_firmware copied the flash and EEPROM images.
  std::free(fw.flash);
  std::free(fw.eeprom);
  avr_->frequency = kFrequency;
  avr_->vcc = avr_->avcc = avr_->aref = 5000;
  // Neither console echo nor sleeping while the firmware polls the UART.
  std::uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);

  uart_in_ = avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          &SimChip::OnUartOut, this);
  adc_in_ = avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, 0);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER),
                          &SimChip::OnAdcTrigger, this);
  for (int c = 0; c < kChambers; ++c) {
    pin_irq_[c] = avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('B'), IOPORT_IRQ_PIN0 + kValvePin[c]);
    avr_irq_register_notify(pin_irq_[c], &SimChip::OnPin, this);
  }
  for (int c = 0; c < kChambers; ++c) SetSensorVolts(c, volts_[c]);
}

SimChip::~SimChip() {
  if (avr_ != nullptr) {
    avr_terminate(avr_);
    std::free(avr_);
  }
}

double SimChip::now_ms() const { return static_cast<double>(avr_->cycle) * 1000.0 / kFrequency; }
std::uint64_t SimChip::cycle() const { return avr_->cycle; }
std::uint8_t SimChip::Peek(std::uint16_t address) const { return avr_->data[address]; }

void SimChip::Step(std::uint64_t until_cycle) {
  while (avr_->cycle < until_cycle) {
    // Until every valve pin is an output driven low, look after each instruction.
    if (!pins_settled_) NotePinStates();
    const int state = avr_run(avr_);
    if (state == cpu_Done || state == cpu_Crashed || state == cpu_Stopped) {
      throw std::runtime_error("the emulated chip stopped (state " + std::to_string(state) +
                               ") at " + std::to_string(now_ms()) + " ms");
    }
  }
}

void SimChip::RunFor(double ms) {
  Step(avr_->cycle + static_cast<std::uint64_t>(ms * kFrequency / 1000.0));
}

std::optional<SimChip::Line> SimChip::RunUntilLine(double timeout_ms) {
  const std::uint64_t end = avr_->cycle + static_cast<std::uint64_t>(timeout_ms * kFrequency / 1000.0);
  const std::uint64_t slice = kFrequency / 10000;  // 0.1 ms
  while (lines_.empty() && avr_->cycle < end) Step(std::min(end, avr_->cycle + slice));
  if (lines_.empty()) return std::nullopt;
  Line l = lines_.front();
  lines_.erase(lines_.begin());
  return l;
}

std::vector<SimChip::Line> SimChip::RunUntilLines(std::size_t n, double timeout_ms) {
  const std::uint64_t end = avr_->cycle + static_cast<std::uint64_t>(timeout_ms * kFrequency / 1000.0);
  const std::uint64_t slice = kFrequency / 10000;
  while (lines_.size() < n && avr_->cycle < end) Step(std::min(end, avr_->cycle + slice));
  return TakeLines();
}

void SimChip::RunPaced(double ms, const std::function<void()>& between) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point wall0 = Clock::now();
  const std::uint64_t cycle0 = avr_->cycle;
  const std::uint64_t slice = kFrequency / 1000;  // 1 ms
  while (true) {
    const double wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - wall0).count();
    if (wall_ms >= ms) break;
    const auto allowed = cycle0 + static_cast<std::uint64_t>(wall_ms * kFrequency / 1000.0);
    if (avr_->cycle + slice / 4 > allowed) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    } else {
      Step(std::min(allowed, avr_->cycle + slice));
    }
    if (between) between();
  }
}

std::vector<SimChip::Line> SimChip::TakeLines() {
  std::vector<Line> out;
  out.swap(lines_);
  return out;
}

void SimChip::OnUartOut(avr_irq_t*, std::uint32_t value, void* self) {
  auto* chip = static_cast<SimChip*>(self);
  const char c = static_cast<char>(value & 0xFF);
  chip->rx_all_ += c;
  if (c == '\n') {
    const double start = chip->rx_partial_.empty() ? chip->now_ms() : chip->rx_partial_start_ms_;
    chip->lines_.push_back({start, chip->now_ms(), chip->rx_partial_});
    chip->rx_partial_.clear();
  } else {
    if (chip->rx_partial_.empty()) chip->rx_partial_start_ms_ = chip->now_ms();
    chip->rx_partial_ += c;
  }
}

void SimChip::Send(const std::string& bytes) {
  tx_queue_.insert(tx_queue_.end(), bytes.begin(), bytes.end());
  ScheduleFeed();
}

void SimChip::ScheduleFeed() {
  if (feeding_ || tx_queue_.empty()) return;
  feeding_ = true;
  // The byte time of the baud rate the firmware configured (1 start, 8 data,
  // 1 stop bit); the last byte may take one byte time to arrive.
  const unsigned ubrr = avr_->data[kUbrr0L] | (avr_->data[kUbrr0H] << 8);
  const bool u2x = (avr_->data[kUcsr0A] & 0x02) != 0;
  const std::uint64_t cycles = 10ull * (ubrr + 1) * (u2x ? 8 : 16);
  avr_cycle_timer_register(avr_, cycles, &SimChip::FeedByte, this);
}

std::uint64_t SimChip::FeedByte(avr_t*, std::uint64_t, void* self) {
  auto* chip = static_cast<SimChip*>(self);
  chip->feeding_ = false;
  if (chip->tx_queue_.empty()) return 0;
  const char c = chip->tx_queue_.front();
  chip->tx_queue_.pop_front();
  // The receiver drops what arrives while it is disabled, as a real one does.
  if (chip->avr_->data[kUcsr0B] & 0x10) {
    avr_raise_irq(chip->uart_in_, static_cast<std::uint8_t>(c));
  }
  chip->last_byte_in_ms_ = chip->now_ms();
  chip->ScheduleFeed();
  return 0;
}

void SimChip::SetSensorVolts(int chamber, double volts) {
  volts_[chamber] = volts;
  const double mv = std::max(0.0, std::min(5000.0, volts * 1000.0));
  avr_raise_irq(adc_in_ + ADC_IRQ_ADC0 + chamber, static_cast<std::uint32_t>(std::lround(mv)));
}

void SimChip::OnAdcTrigger(avr_irq_t*, std::uint32_t value, void* self) {
  auto* chip = static_cast<SimChip*>(self);
  union {
    avr_adc_mux_t mux;
    std::uint32_t raw;
  } e{};
  e.raw = value;
  const avr_adc_mux_t mux = e.mux;
  if (!chip->sensor_model_ || mux.kind != ADC_MUX_SINGLE || mux.src >= kChambers) return;
  const double v = chip->sensor_model_(mux.src, chip->now_ms());
  const double mv = std::max(0.0, std::min(5000.0, v * 1000.0));
  avr_raise_irq(chip->adc_in_ + ADC_IRQ_ADC0 + mux.src, static_cast<std::uint32_t>(std::lround(mv)));
}

void SimChip::OnPin(avr_irq_t* irq, std::uint32_t value, void* self) {
  auto* chip = static_cast<SimChip*>(self);
  for (int c = 0; c < kChambers; ++c) {
    if (irq != chip->pin_irq_[c]) continue;
    PinEdges& p = chip->pins_[c];
    const bool level = value != 0;
    if (level == p.level) return;
    const std::uint64_t now = chip->avr_->cycle;
    if (p.last_edge == 0 || now - p.last_edge > 2 * 4096) {
      // It starts toggling after a steady stretch: a new run of periods.
      p.level_before = p.level;
      p.periods = 0;
      p.has_rise = false;
    }
    if (level) {
      if (p.has_rise && p.last_fall >= p.last_rise) {
        const int i = p.periods++ % PinEdges::kPeriods;
        p.period[i] = now - p.last_rise;
        p.high[i] = p.last_fall - p.last_rise;
      }
      p.last_rise = now;
      p.has_rise = true;
    } else {
      p.last_fall = now;
    }
    p.last_edge = now;
    p.level = level;
  }
}

void SimChip::NotePinStates() {
  bool all = true;
  for (int c = 0; c < kChambers; ++c) {
    if (pin_output_low_ms_[c] < 0 && PinIsOutput(c) && !PinLevel(c)) pin_output_low_ms_[c] = now_ms();
    all = all && pin_output_low_ms_[c] >= 0;
  }
  pins_settled_ = all;
}

bool SimChip::PinIsOutput(int c) const { return (avr_->data[kDdrB] >> kValvePin[c]) & 1; }

bool SimChip::PinLevel(int c) const {
  if (pins_[c].last_edge != 0) return pins_[c].level;
  return (avr_->data[kPortB] >> kValvePin[c]) & 1;
}

double SimChip::Duty(int c) const {
  const PinEdges& p = pins_[c];
  // 12-bit fast PWM at 16 MHz: a period is 4096 cycles.
  if (p.last_edge == 0 || avr_->cycle - p.last_edge > 2 * 4096) return PinLevel(c) ? 1.0 : 0.0;
  // Toggling, but no full period yet: the level it held before.
  if (p.periods == 0) return p.level_before ? 1.0 : 0.0;
  std::uint64_t period = 0, high = 0;
  for (int i = 0; i < std::min(p.periods, PinEdges::kPeriods); ++i) {
    period += p.period[i];
    high += p.high[i];
  }
  return static_cast<double>(high) / static_cast<double>(period);
}

}  // namespace softik::testing
