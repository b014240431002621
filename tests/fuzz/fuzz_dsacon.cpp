// Fuzz target: the DSACON32 streaming decoder (tactile/dsacon_protocol.h). The input is a
// byte stream fed in chunks whose sizes come from the input itself: byte 0 seeds the chunk
// sizes, the rest is the stream. After each chunk every complete packet is popped; each must
// be well formed (preamble, id, length <= kMaxPayload, CRC), frame payloads go through
// decode_frame (and must survive an encode/decode round trip), and the decoder's buffer stays
// bounded. Now and then, between chunks, the decoder is reset (a reconnect).
#include <cstring>

#include "fuzz_util.h"
#include "tactile/dsacon_protocol.h"

namespace dsa = mca::tactile::dsa;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static dsa::Decoder dec;  // constructed once: the decoder allocates only then
  dec.reset();
  uint32_t seed = data[0] * 2654435761u + 1;
  const uint8_t* p = data + 1;
  size_t left = size - 1;
  constexpr size_t kCells = 112;  // two 7x8 pads (DSA 9205), as the driver
  uint16_t cells[kCells];
  while (left) {
    seed = seed * 1103515245u + 12345u;
    size_t chunk = 1 + (seed >> 16) % 600;  // 1..600 bytes
    if (chunk > left) chunk = left;
    dec.push(p, chunk);
    p += chunk;
    left -= chunk;
    if (dec.buffered() > 4 * (dsa::kMaxPayload + 16)) mca::fuzz::broken("dsacon", "decoder buffer grew past its capacity");
    uint8_t id;
    const uint8_t* payload;
    size_t len;
    while (dec.next(id, payload, len)) {
      if (len > dsa::kMaxPayload) mca::fuzz::broken("dsacon", "packet longer than kMaxPayload");
      const uint8_t* h = payload - 6;
      if (h[0] != 0xAA || h[1] != 0xAA || h[2] != 0xAA || h[3] != id || dsa::get_u16(h + 4) != len)
        mca::fuzz::broken("dsacon", "packet header does not match the returned id/length");
      if (len && dsa::crc16(h + 3, 3 + len) != dsa::get_u16(payload + len)) mca::fuzz::broken("dsacon", "packet with a bad CRC returned");
      if (id == dsa::kFrame) {
        uint32_t ts;
        bool rle;
        if (dsa::decode_frame(payload, len, cells, kCells, ts, rle)) {
          // round trip: the decoded cells encode to a payload that decodes to the same cells
          std::vector<uint8_t> again;
          dsa::encode_frame(ts, cells, kCells, rle, again);
          uint16_t back[kCells];
          uint32_t ts2;
          bool rle2;
          if (!dsa::decode_frame(again.data(), again.size(), back, kCells, ts2, rle2) || ts2 != ts || rle2 != rle ||
              std::memcmp(back, cells, sizeof cells) != 0)
            mca::fuzz::broken("dsacon", "encode_frame/decode_frame round trip differs");
        }
      }
    }
    if (left && (seed >> 8) % 64 == 0) dec.reset();
  }
  return 0;
}
