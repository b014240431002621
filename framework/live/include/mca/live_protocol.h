// Facts of the Foxglove WebSocket protocol shared by the live server and its client: the
// subprotocols, binary opcodes and the little-endian integers of binary frames.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>

namespace mca::live {

inline constexpr const char* kSdkSubprotocol = "foxglove.sdk.v1";
inline constexpr const char* kWebSocketSubprotocol = "foxglove.websocket.v1";
inline constexpr size_t kMaxFrameBytes = size_t(1) << 20;  // client frames beyond: closed (1009)

// Binary opcodes, server to client.
inline constexpr uint8_t kMessageData = 0x01;  // u32 subscription id, u64 timestamp ns, payload
inline constexpr uint8_t kTime = 0x02;         // u64 timestamp ns
inline constexpr size_t kMessageDataHeaderBytes = 13;
inline constexpr size_t kTimeBytes = 9;
// Binary opcodes, client to server.
inline constexpr uint8_t kClientMessageData = 0x01;  // u32 client channel id, payload
inline constexpr size_t kClientMessageDataHeaderBytes = 5;

// The "level" of a status message.
enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

inline void put_u32(unsigned char* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline void put_u64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(v >> (8 * i));
}
inline uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(p[i]) << (8 * i);
  return v;
}
inline uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}

}  // namespace mca::live
