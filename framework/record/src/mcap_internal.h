// Little-endian encoding and bounds-checked decoding of MCAP fields, and the field layout of
// each record that the writer and the reader share (internal).
#pragma once
#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <tuple>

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
  // Reads `fields` in order, each as its type is written in MCAP: uint16_t/32/64 little-endian,
  // std::string and StringMap with their u32 length, a channel id -> u64 map with its u32 length,
  // std::string_view the rest of the record (so only as the last field).
  template <class... T>
  void read(T&... fields) {
    (get(fields), ...);
  }

 private:
  void get(uint16_t& v) { v = u16(); }
  void get(uint32_t& v) { v = u32(); }
  void get(uint64_t& v) { v = u64(); }
  void get(std::string& v) { v = str(); }
  void get(std::string_view& v) { v = rest(); }
  void get(StringMap& v) { v = map(); }
  void get(std::map<uint16_t, uint64_t>& v) {
    Cursor body(take(u32()), what_);
    while (body.left()) {
      const uint16_t ch = body.u16();
      v[ch] = body.u64();
    }
  }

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

// Each record's fields in the spec's order: the one layout the writer (record_content) and
// the reader (parse_record) share. A field's type says how it is written (Cursor::read).
inline constexpr auto kSchemaFields = std::make_tuple(&Schema::id, &Schema::name, &Schema::encoding, &Schema::data);
inline constexpr auto kChannelFields = std::make_tuple(&Channel::id, &Channel::schema_id, &Channel::topic,
                                                       &Channel::message_encoding, &Channel::metadata);
inline constexpr auto kMessageFields = std::make_tuple(&Message::channel_id, &Message::sequence, &Message::log_time,
                                                       &Message::publish_time, &Message::data);
inline constexpr auto kMetadataFields = std::make_tuple(&Metadata::name, &Metadata::values);
inline constexpr auto kChunkIndexFields = std::make_tuple(
    &ChunkIndex::start_time, &ChunkIndex::end_time, &ChunkIndex::offset, &ChunkIndex::length,
    &ChunkIndex::message_index_offsets, &ChunkIndex::message_index_length, &ChunkIndex::compression,
    &ChunkIndex::compressed_size, &ChunkIndex::uncompressed_size);
inline constexpr auto kStatisticsFields = std::make_tuple(
    &Statistics::message_count, &Statistics::schema_count, &Statistics::channel_count, &Statistics::attachment_count,
    &Statistics::metadata_count, &Statistics::chunk_count, &Statistics::start_time, &Statistics::end_time,
    &Statistics::channel_message_counts);

// A record R whose content starts with `fields` (what follows them is left for later
// versions of the spec); `what` names the record in errors ("Schema record").
template <class R, class Fields>
R parse_record(std::string_view content, const char* what, const Fields& fields) {
  Cursor c(content, what);
  R r;
  std::apply([&](auto... f) { c.read((r.*f)...); }, fields);
  return r;
}

// A field as the spec writes it (the inverse of Cursor::read).
inline void put(std::string& o, uint16_t v) { put_u16(o, v); }
inline void put(std::string& o, uint32_t v) { put_u32(o, v); }
inline void put(std::string& o, uint64_t v) { put_u64(o, v); }
inline void put(std::string& o, const std::string& v) { put_str(o, v); }
inline void put(std::string& o, const StringMap& v) { put_map(o, v); }
inline void put(std::string& o, const std::map<uint16_t, uint64_t>& v) {
  put_u32(o, uint32_t(v.size() * (2 + 8)));
  for (const auto& kv : v) {
    put_u16(o, kv.first);
    put_u64(o, kv.second);
  }
}
// The content of record `r`: its `fields`, in order.
template <class R, class Fields>
std::string record_content(const R& r, const Fields& fields) {
  std::string c;
  std::apply([&](auto... f) { (put(c, r.*f), ...); }, fields);
  return c;
}

}  // namespace mca::mcap::detail
