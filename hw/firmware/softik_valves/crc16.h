// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor;
// check value 0x29B1 for "123456789"), the checksum of every protocol line
// (hw/PROTOCOL.md). Plain C++11, no library: shared by the firmware and the host.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace softik_fw {

// Continues a CRC over `n` bytes; start with 0xFFFF.
inline uint16_t Crc16Update(uint16_t crc, const char* data, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(static_cast<uint8_t>(data[i])) << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u) ? static_cast<uint16_t>((crc << 1) ^ 0x1021u)
                            : static_cast<uint16_t>(crc << 1);
    }
  }
  return crc;
}

inline uint16_t Crc16(const char* data, size_t n) { return Crc16Update(0xFFFFu, data, n); }

}  // namespace softik_fw
