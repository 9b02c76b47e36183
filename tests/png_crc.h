#pragma once
// The CRC-32 of PNG chunks (ISO 3309, as the PNG specification gives it), for tests that write
// PNG bytes by hand.
#include <cstddef>
#include <cstdint>

namespace rw::test {

inline uint32_t png_crc32(const uint8_t* data, std::size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace rw::test
