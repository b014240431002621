#include "tactile/dsacon_protocol.h"

#include <cstring>

#include "common/weiss_framing.h"

namespace mca::tactile::dsa {

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc) { return device::crc16(data, n, crc); }

void encode_packet(uint8_t id, const uint8_t* payload, size_t n, std::vector<uint8_t>& out) {
  const size_t start = out.size();
  out.push_back(0xAA);
  out.push_back(0xAA);
  out.push_back(0xAA);
  out.push_back(id);
  put_u16(out, uint16_t(n));
  out.insert(out.end(), payload, payload + n);
  if (n) put_u16(out, crc16(out.data() + start + 3, 3 + n));
}

void put_f32(std::vector<uint8_t>& v, float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  put_u32(v, x);
}

float get_f32(const uint8_t* p) {
  uint32_t x = get_u32(p);
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

void encode_frame(uint32_t ts, const uint16_t* cells, size_t n, bool rle, std::vector<uint8_t>& p) {
  p.clear();
  put_u32(p, ts);
  p.push_back(rle ? kRleFlag : 0);
  if (!rle) {
    for (size_t i = 0; i < n; ++i) put_u16(p, uint16_t(cells[i] & 0x0FFF));
    return;
  }
  for (size_t i = 0; i < n;) {
    uint16_t v = cells[i] & 0x0FFF;
    size_t run = 1;
    while (i + run < n && run < 15 && (cells[i + run] & 0x0FFF) == v) ++run;
    put_u16(p, uint16_t(run << 12 | v));
    i += run;
  }
}

bool decode_frame(const uint8_t* payload, size_t len, uint16_t* cells, size_t n, uint32_t& ts, bool& rle) {
  if (len < 5) return false;
  ts = get_u32(payload);
  rle = payload[4] & kRleFlag;
  const uint8_t* p = payload + 5;
  const size_t units = (len - 5) / 2;
  if ((len - 5) % 2) return false;
  if (!rle) {
    if (units != n) return false;
    for (size_t i = 0; i < n; ++i) cells[i] = get_u16(p + 2 * i) & 0x0FFF;
    return true;
  }
  size_t k = 0;
  for (size_t u = 0; u < units; ++u) {
    uint16_t w = get_u16(p + 2 * u);
    size_t count = w >> 12;
    if (count == 0 || k + count > n) return false;
    for (size_t j = 0; j < count; ++j) cells[k++] = w & 0x0FFF;
  }
  return k == n;
}

Decoder::Decoder() : buf_(4 * (kMaxPayload + 16)) {}

void Decoder::reset() {
  begin_ = end_ = 0;
}

void Decoder::compact() { device::compact_buffer(buf_.data(), begin_, end_); }

void Decoder::push(const uint8_t* data, size_t n) {
  while (n) {
    if (end_ == buf_.size()) compact();
    if (end_ == buf_.size()) {  // full of undecodable bytes: drop the oldest half
      size_t drop = buf_.size() / 2;
      stats_.skipped_bytes += drop;
      begin_ += drop;
      compact();
    }
    size_t k = std::min(n, buf_.size() - end_);
    std::memcpy(buf_.data() + end_, data, k);
    end_ += k;
    data += k;
    n -= k;
  }
}

bool Decoder::next(uint8_t& id, const uint8_t*& payload, size_t& len) {
  for (;;) {
    // find the preamble
    size_t i = begin_;
    while (i + 3 <= end_ && !(buf_[i] == 0xAA && buf_[i + 1] == 0xAA && buf_[i + 2] == 0xAA)) ++i;
    if (i + 3 > end_) {  // keep a possible partial preamble at the end
      size_t keep = 0;
      while (keep < 2 && end_ - keep > begin_ && buf_[end_ - keep - 1] == 0xAA) ++keep;
      stats_.skipped_bytes += (end_ - keep) - begin_;
      begin_ = end_ - keep;
      return false;
    }
    // a run of AA longer than three: the packet starts at the last three
    while (i + 3 < end_ && buf_[i + 3] == 0xAA) ++i;
    stats_.skipped_bytes += i - begin_;
    begin_ = i;
    if (end_ - begin_ < 6) return false;  // header incomplete
    const uint8_t* h = buf_.data() + begin_;
    const uint16_t n = get_u16(h + 4);
    if (n > kMaxPayload) {
      ++stats_.bad_lengths;
      ++stats_.resyncs;
      begin_ += 1;  // not a packet after all: look for the next preamble
      continue;
    }
    const size_t total = 6 + n + (n ? 2 : 0);
    // Wait for the rest. A truncated packet swallows the start of the next one, fails its CRC
    // and the scan resumes one byte later, at the next preamble.
    if (end_ - begin_ < total) return false;
    if (n) {
      const uint16_t got = get_u16(h + 6 + n);
      if (crc16(h + 3, 3 + n) != got) {
        ++stats_.crc_errors;
        ++stats_.resyncs;
        begin_ += 1;
        continue;
      }
    }
    id = h[3];
    payload = h + 6;
    len = n;
    begin_ += total;
    ++stats_.packets;
    return true;
  }
}

}  // namespace mca::tactile::dsa
