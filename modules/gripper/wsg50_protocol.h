// The binary command set of the Weiss Robotics WSG 50 gripper (TCP, also its serial and UDP
// links), as docs/wsg50-protocol.md records it from public drivers:
//   packet   AA AA AA | id u8 | length u16 LE | payload | CRC-16 LE
//   CRC-16   over the whole packet before the CRC, preamble included: table of polynomial
//            0x1021 (MSB-first), reflected update crc = T[(crc ^ byte) & 0xFF] ^ (crc >> 8),
//            initial 0xFFFF, no final xor; AA AA AA alone gives 0x50F5, and the CRC over a
//            whole packet including its CRC bytes is 0
//   replies  echo the command id; the payload starts with a status code u16 (E_SUCCESS,
//            ...); motion commands answer E_CMD_PENDING at once and again with the result
//            when the motion ends; values are float32 LE (mm, mm/s, mm/s^2, N)
// The codec works on caller buffers: nothing here allocates after construction, so the
// driver's I/O path and the simulator share it.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mca::gripper::wsg {

enum Command : uint8_t {
  kHoming = 0x20,
  kPrePosition = 0x21,
  kStop = 0x22,
  kFastStop = 0x23,
  kAckFastStop = 0x24,
  kGrasp = 0x25,
  kRelease = 0x26,
  kSetAcceleration = 0x30,
  kGetAcceleration = 0x31,
  kSetForceLimit = 0x32,
  kGetForceLimit = 0x33,
  kSetSoftLimits = 0x34,
  kGetSoftLimits = 0x35,
  kClearSoftLimits = 0x36,
  kSystemState = 0x40,
  kGraspingState = 0x41,
  kGraspingStats = 0x42,
  kOpeningWidth = 0x43,
  kSpeed = 0x44,
  kForce = 0x45,
  kTemperature = 0x46,
  kSystemInfo = 0x50,
};
bool known_command(uint8_t id);
const char* command_name(uint8_t id);  // "homing", ...; "unknown" otherwise

// Status codes, in the order of the public headers (E_SUCCESS = 0 ... E_FILE_EXISTS = 30).
enum Status : uint16_t {
  E_SUCCESS = 0, E_NOT_AVAILABLE, E_NO_SENSOR, E_NOT_INITIALIZED, E_ALREADY_RUNNING,
  E_FEATURE_NOT_SUPPORTED, E_INCONSISTENT_DATA, E_TIMEOUT, E_READ_ERROR, E_WRITE_ERROR,
  E_INSUFFICIENT_RESOURCES, E_CHECKSUM_ERROR, E_NO_PARAM_EXPECTED, E_NOT_ENOUGH_PARAMS,
  E_CMD_UNKNOWN, E_CMD_FORMAT_ERROR, E_ACCESS_DENIED, E_ALREADY_OPEN, E_CMD_FAILED,
  E_CMD_ABORTED, E_INVALID_HANDLE, E_NOT_FOUND, E_NOT_OPEN, E_IO_ERROR, E_INVALID_PARAMETER,
  E_INDEX_OUT_OF_BOUNDS, E_CMD_PENDING, E_OVERRUN, E_RANGE_ERROR, E_AXIS_BLOCKED, E_FILE_EXISTS,
};
const char* status_name(uint16_t status);  // "E_CMD_PENDING"; "E_UNKNOWN" beyond the list

// System state flags (command 0x40, u32).
enum SystemFlag : uint32_t {
  kReferenced = 1u << 0, kMoving = 1u << 1, kBlockedMinus = 1u << 2, kBlockedPlus = 1u << 3,
  kSoftLimitMinus = 1u << 4, kSoftLimitPlus = 1u << 5, kAxisStopped = 1u << 6, kTargetReached = 1u << 7,
  kOverdrive = 1u << 8, kFastStopped = 1u << 12, kTempWarning = 1u << 13, kTempError = 1u << 14,
  kPowerError = 1u << 15, kCurrentError = 1u << 16, kFingerFault = 1u << 17, kCommandError = 1u << 18,
  kScriptRunning = 1u << 19, kScriptError = 1u << 20,
};

// Grasping states (command 0x41, u8).
enum GraspState : uint8_t {
  kIdle = 0, kGrasping = 1, kNoPartFound = 2, kPartLost = 3, kHolding = 4, kReleasing = 5, kPositioning = 6, kGraspError = 7,
};
const char* grasp_state_name(int s);

// Flags byte of the value commands 0x40..0x46: automatic periodic updates (bit 0) of the
// value every `period` ms (u16 after the flags), only on a change (bit 1).
constexpr uint8_t kAutoUpdate = 0x01, kOnChangeOnly = 0x02;
// Pre-position flags: relative motion (bit 0), stop on block (bit 1).
constexpr uint8_t kRelative = 0x01, kStopOnBlock = 0x02;

constexpr size_t kHeaderBytes = 6, kCrcBytes = 2;
constexpr size_t kMaxPayload = 512;  // larger lengths are refused as corrupt
constexpr size_t kMaxPacket = kHeaderBytes + kMaxPayload + kCrcBytes;

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

// Writes a whole packet to out (capacity cap); returns its size, 0 if it does not fit or the
// payload is longer than kMaxPayload.
size_t encode(uint8_t id, const uint8_t* payload, size_t n, uint8_t* out, size_t cap);

struct Packet {
  uint8_t id = 0;
  const uint8_t* payload = nullptr;  // valid until the next call on the decoder
  uint16_t length = 0;
  bool has_status() const { return length >= 2; }
  uint16_t status() const { return has_status() ? uint16_t(payload[0] | payload[1] << 8) : uint16_t(E_CMD_FORMAT_ERROR); }
};

// What the bytes at the start of a buffer are.
enum class Parse { kPacket, kNeedMore, kNoPreamble, kOversize, kBadCrc, kUnknownId };
// Looks at buf[0..n): kPacket with `consumed` = its size (the packet's id is known and its
// CRC right); kUnknownId also with `consumed` (a well-formed packet of an id this codec does
// not know); kNeedMore for a true prefix of a packet; the other results mean: not a packet here.
Parse parse(const uint8_t* buf, size_t n, Packet& out, size_t& consumed);

struct DecoderStats {
  uint64_t packets = 0;
  uint64_t skipped_bytes = 0;  // garbage before a preamble
  uint64_t crc_errors = 0;
  uint64_t oversize = 0;       // impossible lengths
  uint64_t unknown_ids = 0;    // well-formed packets of unknown commands (dropped)
  uint64_t overflows = 0;      // bytes dropped because the buffer was full
};

// Streaming decoder over a fixed buffer: push bytes, take whole packets. After a bad CRC or
// an impossible length it resynchronises on the next preamble.
class Decoder {
 public:
  void push(const uint8_t* data, size_t n);
  bool next(Packet& out);
  void reset();
  // A device answers unknown commands (E_CMD_UNKNOWN): it wants them; a host drops them.
  void deliver_unknown(bool on) { deliver_unknown_ = on; }
  const DecoderStats& stats() const { return stats_; }
  size_t buffered() const { return end_ - begin_; }

 private:
  void compact();
  std::array<uint8_t, 4 * kMaxPacket> buf_{};
  size_t begin_ = 0, end_ = 0;
  bool deliver_unknown_ = false;
  DecoderStats stats_;
};

// Little-endian fields.
inline void put_u16(uint8_t* p, uint16_t v) { p[0] = uint8_t(v), p[1] = uint8_t(v >> 8); }
inline void put_u32(uint8_t* p, uint32_t v) { for (int i = 0; i < 4; ++i) p[i] = uint8_t(v >> (8 * i)); }
inline void put_f32(uint8_t* p, float f) { uint32_t v; std::memcpy(&v, &f, 4); put_u32(p, v); }
inline uint16_t get_u16(const uint8_t* p) { return uint16_t(p[0] | p[1] << 8); }
inline uint32_t get_u32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
inline float get_f32(const uint8_t* p) { uint32_t v = get_u32(p); float f; std::memcpy(&f, &v, 4); return f; }

}  // namespace mca::gripper::wsg
