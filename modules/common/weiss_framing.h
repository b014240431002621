// Framing pieces shared by the two Weiss Robotics protocols, the WSG 50's (gripper) and the
// DSACON32's (tactile); what each protocol checksums and how it frames stays in its module.
//   crc16            CRC-16 with the table of polynomial 0x1021 (MSB-first), reflected update
//                    crc = T[(crc ^ byte) & 0xFF] ^ (crc >> 8), no final xor
//   compact_buffer   moves the unread bytes [begin, end) of a decoder's buffer to its front
// Header only and private to the module libraries' sources (no installed header includes it).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mca::device {

struct Crc16Table {
  uint16_t t[256];
  constexpr Crc16Table() : t{} {
    for (int i = 0; i < 256; ++i) {
      uint16_t c = uint16_t(i << 8);
      for (int b = 0; b < 8; ++b) c = uint16_t((c & 0x8000) ? (c << 1) ^ 0x1021 : c << 1);
      t[i] = c;
    }
  }
};
inline constexpr Crc16Table kCrc16Table;

inline uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) crc = uint16_t(kCrc16Table.t[(crc ^ data[i]) & 0xFF] ^ (crc >> 8));
  return crc;
}

inline void compact_buffer(uint8_t* buf, size_t& begin, size_t& end) {
  if (begin == 0) return;
  std::memmove(buf, buf + begin, end - begin);
  end -= begin;
  begin = 0;
}

}  // namespace mca::device
