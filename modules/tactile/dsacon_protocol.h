// The DSACON32 tactile controller protocol (Weiss Robotics), as used by existing open
// drivers:
//   packet   AA AA AA | id u8 | length u16 LE | payload | CRC-16 LE over id, length, payload
//            (no CRC when the length is 0)
//   CRC-16   table of polynomial 0x1021 (MSB-first), reflected update
//            crc = (crc >> 8) ^ T[(crc ^ byte) & 0xFF], initial 0xFFFF, no final xor;
//            check value over "123456789": 0x6EB4
//   commands 0x01 controller configuration, 0x02 sensor configuration, 0x0B matrix
//            configuration (payload: matrix index), 0x03 acquisition (payload: flags u8 -
//            bit 7 start, bit 0 RLE - and frame rate u16; rate 0 with bit 7 = one frame;
//            flags 0 = stop); replies echo the id and start with an error code u16 (0 = ok)
//   frame    id 0x00, pushed: timestamp u32 (ms), flags u8 (bit 0 = RLE), then the cells of
//            all matrices in order, row-major; raw: u16 per cell (12 bits); RLE: u16 units,
//            low 12 bits the value, high 4 bits a repeat count 1..15
// The decoder resynchronises on the preamble after garbage, bad CRCs, impossible lengths or
// truncated packets, and counts each. Nothing here allocates after construction.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mca::tactile::dsa {

enum Command : uint8_t {
  kFrame = 0x00,
  kQueryController = 0x01,
  kQuerySensor = 0x02,
  kAcquisition = 0x03,
  kQueryMatrix = 0x0B,
};
constexpr uint8_t kStartFlag = 0x80, kRleFlag = 0x01;
constexpr size_t kMaxPayload = 4096;

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

// Appends a whole packet to `out`.
void encode_packet(uint8_t id, const uint8_t* payload, size_t n, std::vector<uint8_t>& out);

// Frame payloads.
void encode_frame(uint32_t timestamp_ms, const uint16_t* cells, size_t n, bool rle, std::vector<uint8_t>& payload);
// Returns false when the payload does not hold exactly `n` cells.
bool decode_frame(const uint8_t* payload, size_t len, uint16_t* cells, size_t n, uint32_t& timestamp_ms, bool& rle);

struct DecoderStats {
  uint64_t packets = 0;
  uint64_t skipped_bytes = 0;  // garbage before a preamble
  uint64_t crc_errors = 0;
  uint64_t bad_lengths = 0;
  uint64_t resyncs = 0;
};

// Streaming packet decoder: push bytes, pop whole packets.
class Decoder {
 public:
  Decoder();
  void push(const uint8_t* data, size_t n);
  // Next valid packet: id, payload pointer (valid until the next call) and length.
  bool next(uint8_t& id, const uint8_t*& payload, size_t& len);
  const DecoderStats& stats() const { return stats_; }
  void reset();  // after a reconnect
  size_t buffered() const { return end_ - begin_; }

 private:
  void compact();
  std::vector<uint8_t> buf_;
  size_t begin_ = 0, end_ = 0;
  DecoderStats stats_;
};

// Little-endian helpers.
inline void put_u16(std::vector<uint8_t>& v, uint16_t x) {
  v.push_back(uint8_t(x & 0xFF));
  v.push_back(uint8_t(x >> 8));
}
inline void put_u32(std::vector<uint8_t>& v, uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(uint8_t(x >> (8 * i)));
}
void put_f32(std::vector<uint8_t>& v, float f);
inline uint16_t get_u16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }
inline uint32_t get_u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
float get_f32(const uint8_t* p);

}  // namespace mca::tactile::dsa
