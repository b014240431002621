// The WSG 50 codec (see wsg50_protocol.h).
#include "gripper/wsg50_protocol.h"

#include <algorithm>

#include "common/weiss_framing.h"

namespace mca::gripper::wsg {
namespace {

constexpr const char* kStatusNames[] = {
    "E_SUCCESS", "E_NOT_AVAILABLE", "E_NO_SENSOR", "E_NOT_INITIALIZED", "E_ALREADY_RUNNING",
    "E_FEATURE_NOT_SUPPORTED", "E_INCONSISTENT_DATA", "E_TIMEOUT", "E_READ_ERROR", "E_WRITE_ERROR",
    "E_INSUFFICIENT_RESOURCES", "E_CHECKSUM_ERROR", "E_NO_PARAM_EXPECTED", "E_NOT_ENOUGH_PARAMS",
    "E_CMD_UNKNOWN", "E_CMD_FORMAT_ERROR", "E_ACCESS_DENIED", "E_ALREADY_OPEN", "E_CMD_FAILED",
    "E_CMD_ABORTED", "E_INVALID_HANDLE", "E_NOT_FOUND", "E_NOT_OPEN", "E_IO_ERROR", "E_INVALID_PARAMETER",
    "E_INDEX_OUT_OF_BOUNDS", "E_CMD_PENDING", "E_OVERRUN", "E_RANGE_ERROR", "E_AXIS_BLOCKED", "E_FILE_EXISTS",
};

}  // namespace

uint16_t crc16(const uint8_t* data, size_t n, uint16_t crc) { return device::crc16(data, n, crc); }

const char* status_name(uint16_t s) { return s < sizeof kStatusNames / sizeof *kStatusNames ? kStatusNames[s] : "E_UNKNOWN"; }

const char* command_name(uint8_t id) {
  switch (id) {
    case kHoming: return "homing";
    case kPrePosition: return "pre-position";
    case kStop: return "stop";
    case kFastStop: return "fast stop";
    case kAckFastStop: return "acknowledge fast stop";
    case kGrasp: return "grasp";
    case kRelease: return "release";
    case kSetAcceleration: return "set acceleration";
    case kGetAcceleration: return "get acceleration";
    case kSetForceLimit: return "set force limit";
    case kGetForceLimit: return "get force limit";
    case kSetSoftLimits: return "set soft limits";
    case kGetSoftLimits: return "get soft limits";
    case kClearSoftLimits: return "clear soft limits";
    case kSystemState: return "system state";
    case kGraspingState: return "grasping state";
    case kGraspingStats: return "grasping statistics";
    case kOpeningWidth: return "opening width";
    case kSpeed: return "speed";
    case kForce: return "force";
    case kTemperature: return "temperature";
    case kSystemInfo: return "system info";
    default: return "unknown";
  }
}

bool known_command(uint8_t id) { return command_name(id)[0] != 'u'; }

const char* grasp_state_name(int s) {
  static constexpr const char* kNames[] = {"idle", "grasping", "no part found", "part lost", "holding", "releasing", "positioning", "error"};
  return s >= 0 && s < 8 ? kNames[s] : "unknown";
}

size_t encode(uint8_t id, const uint8_t* payload, size_t n, uint8_t* out, size_t cap) {
  const size_t total = kHeaderBytes + n + kCrcBytes;
  if (n > kMaxPayload || total > cap) return 0;
  out[0] = out[1] = out[2] = 0xAA;
  out[3] = id;
  put_u16(out + 4, uint16_t(n));
  if (n) std::memcpy(out + kHeaderBytes, payload, n);
  put_u16(out + kHeaderBytes + n, crc16(out, kHeaderBytes + n));
  return total;
}

Parse parse(const uint8_t* buf, size_t n, Packet& out, size_t& consumed) {
  consumed = 0;
  for (size_t i = 0; i < 3 && i < n; ++i)
    if (buf[i] != 0xAA) return Parse::kNoPreamble;
  if (n < kHeaderBytes) return Parse::kNeedMore;
  const size_t len = get_u16(buf + 4);
  if (len > kMaxPayload) return Parse::kOversize;
  const size_t total = kHeaderBytes + len + kCrcBytes;
  if (n < total) return Parse::kNeedMore;
  if (crc16(buf, total) != 0) return Parse::kBadCrc;  // the CRC over data and CRC is 0
  consumed = total;
  out.id = buf[3];
  out.payload = buf + kHeaderBytes;
  out.length = uint16_t(len);
  return known_command(buf[3]) ? Parse::kPacket : Parse::kUnknownId;
}

void Decoder::reset() { begin_ = end_ = 0; }

void Decoder::compact() { device::compact_buffer(buf_.data(), begin_, end_); }

void Decoder::push(const uint8_t* data, size_t n) {
  if (end_ + n > buf_.size()) compact();
  if (end_ + n > buf_.size()) {  // cannot happen with reads of at most one packet's size: drop the oldest
    size_t drop = std::min(end_, end_ + n - buf_.size());
    begin_ = drop;
    stats_.overflows += drop;
    compact();
    if (n > buf_.size()) {
      stats_.overflows += n - buf_.size();
      data += n - buf_.size();
      n = buf_.size();
    }
  }
  std::memcpy(buf_.data() + end_, data, n);
  end_ += n;
}

bool Decoder::next(Packet& out) {
  while (begin_ < end_) {
    size_t used = 0;
    switch (parse(buf_.data() + begin_, end_ - begin_, out, used)) {
      case Parse::kPacket:
        begin_ += used;
        ++stats_.packets;
        return true;
      case Parse::kNeedMore:
        return false;
      case Parse::kUnknownId:
        begin_ += used;
        ++stats_.unknown_ids;
        if (deliver_unknown_) return true;
        break;
      case Parse::kBadCrc:
        ++stats_.crc_errors;
        begin_ += 1;  // resynchronise on the next preamble
        break;
      case Parse::kOversize:
        ++stats_.oversize;
        begin_ += 1;
        break;
      case Parse::kNoPreamble:
        ++stats_.skipped_bytes;
        begin_ += 1;
        break;
    }
  }
  begin_ = end_ = 0;
  return false;
}

}  // namespace mca::gripper::wsg
