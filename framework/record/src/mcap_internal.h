// Little-endian encoding and bounds-checked decoding of MCAP fields (internal).
#pragma once
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "mca/mcap.h"

namespace mca::mcap::detail {

inline void put_u16(std::string& o, uint16_t v) {
  o += char(v & 0xFF);
  o += char(v >> 8);
}
inline void put_u32(std::string& o, uint32_t v) {
  for (int i = 0; i < 4; ++i) o += char((v >> (8 * i)) & 0xFF);
}
inline void put_u64(std::string& o, uint64_t v) {
  for (int i = 0; i < 8; ++i) o += char((v >> (8 * i)) & 0xFF);
}
inline void put_str(std::string& o, std::string_view s) {
  put_u32(o, uint32_t(s.size()));
  o += s;
}
inline void put_map(std::string& o, const StringMap& m) {
  std::string body;
  for (const auto& kv : m) {
    put_str(body, kv.first);
    put_str(body, kv.second);
  }
  put_u32(o, uint32_t(body.size()));
  o += body;
}
void put_record(std::string& out, uint8_t op, const std::string& content);
// "a directory", "a FIFO", ... for st_mode bits of a file that is not a regular one.
std::string file_kind(unsigned mode);
// Opcodes of the spec's records (0x01 .. 0x0F); others are skipped by length.
inline bool known_op(uint8_t op) { return op >= kHeader && op <= kDataEnd; }
// This many zero-length records of unknown opcodes in a row are zeros (a hole, overwritten
// data), not records: the reader stops there instead of stepping 9 bytes at a time.
constexpr int kMaxEmptyRun = 16;
void compress(Compression c, int level, const std::string& in, std::string& out);

// Reads fields from a record's content; throws Error("<what>: truncated ...") past its end.
class Cursor {
 public:
  Cursor(std::string_view s, const char* what) : s_(s), what_(what) {}
  size_t left() const { return s_.size() - at_; }
  size_t pos() const { return at_; }
  uint8_t u8() { return uint8_t(take(1)[0]); }
  uint16_t u16() { return uint16_t(le(take(2), 2)); }
  uint32_t u32() { return uint32_t(le(take(4), 4)); }
  uint64_t u64() { return le(take(8), 8); }
  std::string_view bytes(uint64_t n) { return take(n); }
  std::string str() { return std::string(take(u32())); }
  std::string_view rest() { return take(left()); }
  StringMap map() {
    Cursor body(take(u32()), what_);
    StringMap m;
    while (body.left()) {
      std::string k = body.str();
      m[k] = body.str();
    }
    return m;
  }

 private:
  std::string_view take(uint64_t n) {
    if (n > left())
      throw Error(std::string(what_) + ": a field needs " + std::to_string(n) + " bytes, only " + std::to_string(left()) +
                  " left in the record");
    std::string_view v = s_.substr(at_, size_t(n));
    at_ += size_t(n);
    return v;
  }
  static uint64_t le(std::string_view b, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = v << 8 | uint8_t(b[size_t(i)]);
    return v;
  }
  std::string_view s_;
  const char* what_;
  size_t at_ = 0;
};

}  // namespace mca::mcap::detail
