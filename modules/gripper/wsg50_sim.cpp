// The WSG 50 simulator (see wsg50_sim.h).
#include "gripper/wsg50_sim.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <vector>

#include "common/loopback_tcp.h"
#include "gripper/wsg50_protocol.h"
#include "mca/thread.h"

namespace mca::gripper {

using Clock = std::chrono::steady_clock;
using namespace wsg;

const char* to_string(Wsg50Fault f) {
  switch (f) {
    case Wsg50Fault::kNone: return "none";
    case Wsg50Fault::kDrop: return "drop";
    case Wsg50Fault::kDelay: return "delay";
    case Wsg50Fault::kBadCrc: return "crc";
    case Wsg50Fault::kErrorReply: return "error";
    case Wsg50Fault::kFastStop: return "fast_stop";
  }
  return "?";
}

bool parse_fault(const std::string& s, Wsg50Fault& f) {
  for (Wsg50Fault k : {Wsg50Fault::kNone, Wsg50Fault::kDrop, Wsg50Fault::kDelay, Wsg50Fault::kBadCrc, Wsg50Fault::kErrorReply, Wsg50Fault::kFastStop})
    if (s == to_string(k)) return f = k, true;
  return false;
}

struct Wsg50Simulator::Session {
  int fd;
  Decoder dec;
  struct Out {
    Clock::time_point due;
    std::vector<uint8_t> bytes;
  };
  std::deque<Out> out;
  int period_ms[7] = {};  // automatic updates of 0x40..0x46 (0: off)
  bool on_change[7] = {};
  Clock::time_point last_update[7];
  uint8_t last_value[7][8] = {};
  bool drop = false;
};

Wsg50Simulator::Wsg50Simulator(Wsg50SimConfig c) : cfg_(c), width_(c.max_width), force_limit_(c.force_limit) {}
Wsg50Simulator::~Wsg50Simulator() { stop(); }

void Wsg50Simulator::start() {
  const device::LoopbackListener l = device::listen_loopback(cfg_.port, 4, "wsg50_sim: ");
  listen_fd_ = l.fd;
  port_ = l.port;
  stop_ = false;
  thread_ = start_named_thread("mca:wsg50-sim", [this] { run(); });
}

void Wsg50Simulator::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
  listen_fd_ = -1;
}

std::string Wsg50Simulator::address() const { return "tcp:127.0.0.1:" + std::to_string(port_); }

void Wsg50Simulator::set_part(double w) {
  std::lock_guard<std::mutex> l(m_);
  cfg_.part_width = w;
}

void Wsg50Simulator::set_fault(Wsg50Fault f, int n) {
  std::lock_guard<std::mutex> l(m_);
  fault_ = f;
  fault_n_ = std::max(1, n);
  sent_ = 0;
}

Wsg50Simulator::Snapshot Wsg50Simulator::snapshot() const {
  std::lock_guard<std::mutex> l(m_);
  return {width_, speed_, cfg_.part_width > 0 && width_ < cfg_.part_width ? cfg_.part_stiffness * (cfg_.part_width - width_) : 0.0,
          force_limit_, grasp_state_, homed_, fast_stop_, connections_, commands_, crc_in_, faults_};
}

void Wsg50Simulator::run() {
  while (!stop_) {
    const int fd = device::accept_client(listen_fd_, 20);
    if (fd < 0) continue;
    {
      std::lock_guard<std::mutex> l(m_);
      ++connections_;
    }
    serve(fd);
    close(fd);
  }
}

void Wsg50Simulator::serve(int fd) {
  Session s{fd, {}, {}, {}, {}, {}, {}, false};
  s.dec.deliver_unknown(true);
  auto last = Clock::now();
  while (!stop_ && !s.drop) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, cfg_.tick_ms) < 0) break;
    if ((p.revents & POLLIN) && !receive(s)) break;
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL) && !(p.revents & POLLIN)) break;
    const auto now = Clock::now();
    {
      std::lock_guard<std::mutex> l(m_);
      if (fault_ == Wsg50Fault::kDrop) fault_ = Wsg50Fault::kNone, ++faults_, s.drop = true;
      if (fault_ == Wsg50Fault::kFastStop) fault_ = Wsg50Fault::kNone, ++faults_, fast_stop_ = true, finish(s, E_CMD_ABORTED);
      step(s, std::chrono::duration<double>(now - last).count());
      for (int i = 0; i < 7; ++i) {
        if (!s.period_ms[i] || now - s.last_update[i] < std::chrono::milliseconds(s.period_ms[i])) continue;
        uint8_t v[8] = {};
        const size_t n = value_payload(uint8_t(kSystemState + i), v);
        if (s.on_change[i] && std::memcmp(v, s.last_value[i], sizeof v) == 0) continue;
        std::memcpy(s.last_value[i], v, sizeof v);
        s.last_update[i] = now;
        reply(s, uint8_t(kSystemState + i), E_SUCCESS, v, n);
      }
    }
    last = now;
    if (!flush(s)) break;
  }
}

bool Wsg50Simulator::receive(Session& s) {
  uint8_t buf[1024];
  ssize_t n = read(s.fd, buf, sizeof buf);
  if (n <= 0) return false;
  s.dec.push(buf, size_t(n));
  Packet pk;
  std::lock_guard<std::mutex> l(m_);
  const uint64_t crc_before = s.dec.stats().crc_errors;
  while (s.dec.next(pk)) handle(s, pk.id, pk.payload, pk.length);
  crc_in_ += s.dec.stats().crc_errors - crc_before;
  return true;
}

// Writes what is due; false when the connection broke.
bool Wsg50Simulator::flush(Session& s) {
  const auto now = Clock::now();
  while (!s.out.empty() && s.out.front().due <= now) {
    const auto& b = s.out.front().bytes;
    size_t off = 0;
    while (off < b.size()) {
      ssize_t w = send(s.fd, b.data() + off, b.size() - off, MSG_NOSIGNAL);
      if (w <= 0) return false;
      off += size_t(w);
    }
    s.out.pop_front();
  }
  return true;
}

void Wsg50Simulator::reply(Session& s, uint8_t id, uint16_t status, const uint8_t* extra, size_t n) {
  uint8_t pl[kMaxPayload];
  put_u16(pl, status);
  if (n) std::memcpy(pl + 2, extra, n);
  Session::Out o{Clock::now(), std::vector<uint8_t>(kHeaderBytes + 2 + n + kCrcBytes)};
  encode(id, pl, 2 + n, o.bytes.data(), o.bytes.size());
  if (fault_ == Wsg50Fault::kDelay) o.due += std::chrono::milliseconds(cfg_.delay_ms), ++faults_;
  if (fault_ == Wsg50Fault::kBadCrc && ++sent_ % fault_n_ == 0) o.bytes.back() ^= 0x5A, ++faults_;
  s.out.push_back(std::move(o));
}

void Wsg50Simulator::handle(Session& s, uint8_t id, const uint8_t* pl, size_t len) {
  ++commands_;
  if (motion(s, id, pl, len)) return;
  if (id >= kSystemState && id <= kTemperature) return value(s, id, pl, len);
  auto need = [&](size_t n) {
    if (len == n) return true;
    reply(s, id, E_CMD_FORMAT_ERROR);
    return false;
  };
  uint8_t v[16] = {};
  switch (id) {
    case kStop:
      if (need(0)) finish(s, E_CMD_ABORTED), reply(s, id, E_SUCCESS);
      break;
    case kFastStop:
      if (need(0)) fast_stop_ = true, finish(s, E_CMD_ABORTED), reply(s, id, E_SUCCESS);
      break;
    case kAckFastStop:
      if (len != 3 || std::memcmp(pl, "ack", 3) != 0) reply(s, id, E_CMD_FORMAT_ERROR);
      else fast_stop_ = false, reply(s, id, E_SUCCESS);
      break;
    case kSetAcceleration:
    case kSetForceLimit:
      if (!need(4)) break;
      if (get_f32(pl) <= 0 || (id == kSetForceLimit && get_f32(pl) > 80)) reply(s, id, E_RANGE_ERROR);
      else (id == kSetForceLimit ? force_limit_ : accel_) = get_f32(pl), reply(s, id, E_SUCCESS);
      break;
    case kGetAcceleration:
    case kGetForceLimit:
      put_f32(v, float(id == kGetForceLimit ? force_limit_ : accel_));
      reply(s, id, E_SUCCESS, v, 4);
      break;
    case kSetSoftLimits:
      if (need(8)) soft_min_ = get_f32(pl), soft_max_ = get_f32(pl + 4), soft_limits_ = true, reply(s, id, E_SUCCESS);
      break;
    case kGetSoftLimits:
      put_f32(v, float(soft_limits_ ? soft_min_ : 0)), put_f32(v + 4, float(soft_limits_ ? soft_max_ : cfg_.max_width));
      reply(s, id, E_SUCCESS, v, 8);
      break;
    case kClearSoftLimits:
      soft_limits_ = false, reply(s, id, E_SUCCESS);
      break;
    case kSystemInfo:  // type, hardware revision, firmware version, serial number
      v[0] = 1, v[1] = 1, put_u16(v + 2, 0x0400), put_u32(v + 4, 12345);
      reply(s, id, E_SUCCESS, v, 8);
      break;
    default:
      reply(s, id, E_CMD_UNKNOWN);
  }
}

// The value commands 0x40..0x46: the value now, and automatic updates as the flags ask.
void Wsg50Simulator::value(Session& s, uint8_t id, const uint8_t* pl, size_t len) {
  const int i = id - kSystemState;
  if (id == kGraspingStats) {  // flags: bit 0 resets the counters
    uint8_t v[8];
    put_u32(v, grasps_), put_u16(v + 4, uint16_t(no_part_)), put_u16(v + 6, uint16_t(lost_));
    if (len >= 1 && (pl[0] & 1)) grasps_ = no_part_ = lost_ = 0;
    return reply(s, id, E_SUCCESS, v, 8);
  }
  if (id == kTemperature && len == 0) {  // asked without the update flags (as one public driver does)
    uint8_t v[8];
    const size_t n = value_payload(id, v);
    return reply(s, id, E_SUCCESS, v, n);
  }
  if (len != 3) return reply(s, id, E_CMD_FORMAT_ERROR);
  s.period_ms[i] = (pl[0] & kAutoUpdate) ? std::max<int>(1, get_u16(pl + 1)) : 0;
  s.on_change[i] = pl[0] & kOnChangeOnly;
  s.last_update[i] = Clock::now();
  uint8_t v[8] = {};
  const size_t n = value_payload(id, v);
  std::memcpy(s.last_value[i], v, sizeof v);
  reply(s, id, E_SUCCESS, v, n);
}

size_t Wsg50Simulator::value_payload(uint8_t id, uint8_t* out) const {
  const double force = cfg_.part_width > 0 && width_ < cfg_.part_width ? cfg_.part_stiffness * (cfg_.part_width - width_) : 0.0;
  switch (id) {
    case kSystemState: {
      auto bit = [](bool on, uint32_t flag) { return on ? flag : 0u; };
      const uint32_t f = bit(homed_, kReferenced) | bit(mode_ != Mode::kIdle, kMoving) | bit(mode_ == Mode::kIdle, kAxisStopped) |
                         bit(fast_stop_, kFastStopped) | bit(blocked_, kBlockedMinus) | bit(mode_ == Mode::kIdle && !blocked_ && homed_, kTargetReached);
      put_u32(out, f);
      return 4;
    }
    case kGraspingState: out[0] = uint8_t(grasp_state_); return 1;
    case kOpeningWidth: put_f32(out, float(width_)); return 4;
    case kSpeed: put_f32(out, float(speed_)); return 4;
    case kForce: put_f32(out, float(force)); return 4;
    case kTemperature: put_u32(out, 312); return 4;  // a 32-bit value; its unit is not verified (here 0.1 degrees C)
    default: return 0;
  }
}

// Homing, pre-position, grasp, release: E_CMD_PENDING now, the result when the motion ends.
bool Wsg50Simulator::motion(Session& s, uint8_t id, const uint8_t* pl, size_t len) {
  const size_t want = id == kHoming ? 1 : id == kPrePosition ? 9 : id == kGrasp || id == kRelease ? 8 : 0;
  if (!want) return false;
  if (len != want) return reply(s, id, E_CMD_FORMAT_ERROR), true;
  if (fault_ == Wsg50Fault::kErrorReply) {
    if (--fault_n_ <= 0) fault_ = Wsg50Fault::kNone;
    ++faults_;
    return reply(s, id, cfg_.error_code), true;
  }
  if (fast_stop_) return reply(s, id, E_ACCESS_DENIED), true;
  if (id != kHoming && !homed_) return reply(s, id, E_NOT_INITIALIZED), true;
  const size_t at = id == kPrePosition ? 1 : 0;
  double w = id == kHoming ? (pl[0] == 2 ? 0.0 : cfg_.max_width) : get_f32(pl + at);
  double v = id == kHoming ? 0.5 * cfg_.max_speed : get_f32(pl + at + 4);
  if (id == kPrePosition && (pl[0] & kRelative)) w += width_;
  if (!(w >= 0 && w <= cfg_.max_width) || !(v > 0)) return reply(s, id, E_RANGE_ERROR), true;
  finish(s, E_CMD_ABORTED);  // a new motion ends the one under way
  target_ = w;
  cmd_speed_ = std::min(v, cfg_.max_speed);
  mode_ = id == kHoming ? Mode::kHome : id == kPrePosition ? Mode::kMove : id == kGrasp ? Mode::kGrasp : Mode::kRelease;
  grasp_state_ = mode_ == Mode::kGrasp ? kGrasping : mode_ == Mode::kRelease ? kReleasing : kPositioning;
  blocked_ = false;
  pending_id_ = id;
  reply(s, id, E_CMD_PENDING);
  return true;
}

void Wsg50Simulator::finish(Session& s, uint16_t status) {
  if (pending_id_) reply(s, pending_id_, status);
  if (mode_ != Mode::kIdle && grasp_state_ != kHolding) grasp_state_ = kIdle;
  pending_id_ = 0;
  mode_ = Mode::kIdle;
  speed_ = 0;
}

void Wsg50Simulator::step(Session& s, double dt) {
  const double part = cfg_.part_width, k = cfg_.part_stiffness;
  const double floor = part > 0 ? part - force_limit_ / k : 0.0;  // where the force reaches the limit
  if (grasp_state_ == kHolding && (part <= 0 || width_ > part)) grasp_state_ = kPartLost, ++lost_;
  if (mode_ == Mode::kIdle || fast_stop_) {
    if (fast_stop_ && mode_ != Mode::kIdle) finish(s, E_CMD_ABORTED);
    speed_ = 0;
    return;
  }
  double goal = mode_ == Mode::kGrasp ? 0.0 : target_;
  const bool limited = part > 0 && width_ >= floor - 1e-9 && goal < floor;
  if (limited) goal = floor;
  const double d = goal - width_, m = cmd_speed_ * dt;
  const double before = width_;
  width_ += std::clamp(d, -m, m);
  speed_ = dt > 0 ? std::abs(width_ - before) / dt : 0;
  if (std::abs(goal - width_) > 1e-9) return;
  if (mode_ == Mode::kGrasp) {
    if (limited) grasp_state_ = kHolding, ++grasps_, finish(s, E_SUCCESS);
    else ++no_part_, grasp_state_ = kNoPartFound, mode_ = Mode::kIdle, speed_ = 0, reply(s, pending_id_, E_CMD_FAILED), pending_id_ = 0;
    return;
  }
  blocked_ = limited;
  if (mode_ == Mode::kHome) homed_ = true;
  grasp_state_ = kIdle;
  finish(s, limited ? E_AXIS_BLOCKED : E_SUCCESS);
}

}  // namespace mca::gripper
