// The I/O thread of gripper.Wsg50 (see wsg50_link.h).
#include "gripper/wsg50_link.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "mca/thread.h"
#include "mca/say.h"

namespace mca::gripper {

using namespace wsg;

namespace {
int64_t now_ns() { return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
constexpr int64_t kMs = 1000000;
constexpr uint8_t kValueIds[] = {kSystemState, kGraspingState, kOpeningWidth, kSpeed, kForce};
}  // namespace

const char* to_string(LinkFault f) {
  switch (f) {
    case LinkFault::kNone: return "none";
    case LinkFault::kConnectFailed: return "cannot connect";
    case LinkFault::kDisconnected: return "disconnected";
    case LinkFault::kTimeout: return "no reply (timeout)";
    case LinkFault::kBadCrc: return "bad CRC";
    case LinkFault::kStale: return "state stale";
    case LinkFault::kDeviceError: return "device error reply";
    case LinkFault::kFastStop: return "fast stop";
  }
  return "?";
}

Wsg50Link::Wsg50Link() : cmd_box_(4), state_box_(sizeof(LinkState) / sizeof(double)) {
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}
Wsg50Link::~Wsg50Link() {
  stop();
  if (wake_fd_ >= 0) close(wake_fd_);
}

void Wsg50Link::start(const LinkConfig& c) {
  cfg_ = c;
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  const std::string port = std::to_string(c.port);
  if (getaddrinfo(c.host.c_str(), port.c_str(), &hints, &res) != 0 || !res)
    throw std::runtime_error(c.name + ": cannot resolve the gripper's host '" + c.host + "'");
  std::memcpy(addr_.data(), res->ai_addr, std::min(addr_.size(), size_t(res->ai_addrlen)));
  freeaddrinfo(res);
  stop_ = false;
  io_ = start_named_thread("mca:wsg50", [this] { io_main(); });
}

void Wsg50Link::stop() {
  stop_ = true;
  if (wake_fd_ >= 0) {
    uint64_t one = 1;
    (void)!write(wake_fd_, &one, sizeof one);
  }
  if (io_.joinable()) io_.join();
}

void Wsg50Link::post_command(double opening, double speed, double force_limit, double command) {
  double* b = cmd_box_.write_buffer();
  b[0] = opening, b[1] = speed, b[2] = force_limit, b[3] = command;
  cmd_box_.publish();
  uint64_t one = 1;
  (void)!write(wake_fd_, &one, sizeof one);  // non-blocking eventfd
}

bool Wsg50Link::take_state(LinkState& out) {
  const double* s = state_box_.take();
  if (!s) return false;
  std::memcpy(&out, s, sizeof out);
  return true;
}

void Wsg50Link::say(const std::string& what) { say_line(cfg_.name + ": " + what); }

void Wsg50Link::publish_state() {
  std::memcpy(state_box_.write_buffer(), &st_, sizeof st_);
  state_box_.publish();
}

// A non-blocking connect, waited for in short slices so that stop() stays prompt.
int Wsg50Link::open_socket() {
  int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  int r = connect(fd, reinterpret_cast<const sockaddr*>(addr_.data()), sizeof(sockaddr_in));
  if (r != 0 && errno != EINPROGRESS) return close(fd), -1;
  for (int waited = 0; r != 0 && !stop_ && waited < cfg_.timeout_ms; waited += 20) {
    pollfd p{fd, POLLOUT, 0};
    if (poll(&p, 1, 20) == 0) continue;
    int err = 0;
    socklen_t len = sizeof err;
    getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) return close(fd), -1;
    r = 0;
  }
  if (r != 0) return close(fd), -1;
  int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

void Wsg50Link::io_main() {
  int backoff = cfg_.backoff_ms;
  bool ever = false;
  while (!stop_) {
    fd_ = open_socket();
    if (fd_ < 0) {
      enter_safe(LinkFault::kConnectFailed);
    } else {
      if (ever) ++n_.reconnects;
      ever = true;
      n_.connected = 1;
      say("connected to " + cfg_.host + ":" + std::to_string(cfg_.port));
      const int64_t t0 = now_ns();
      const LinkFault why = session(fd_);
      n_.connected = 0;
      close(fd_);
      fd_ = -1;
      if (stop_) break;
      enter_safe(why);
      if (now_ns() - t0 > 1000 * kMs) backoff = cfg_.backoff_ms;  // it worked for a while: retry soon
    }
    for (int waited = 0; waited < backoff && !stop_; waited += 10) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    backoff = std::min(backoff * 2, cfg_.max_backoff_ms);
  }
}

// One connection: subscribe to the automatic updates, home once, then serve until a fault.
LinkFault Wsg50Link::session(int fd) {
  dec_.reset();
  awaiting_.fill(0);
  crc_seen_ = dec_.stats().crc_errors;
  homing_ = stopping_ = false;
  follow_valid_ = false;
  sent_force_ = -1;
  fresh_since_ = 0;
  st_.stamp_ns = 0;
  pending_safe_ = n_.safe.load() != 0;
  const uint8_t sub[3] = {kAutoUpdate, uint8_t(cfg_.update_period_ms), uint8_t(cfg_.update_period_ms >> 8)};
  for (uint8_t id : kValueIds)
    if (!send(id, sub, 3)) return LinkFault::kDisconnected;
  if (cfg_.home_on_connect && !homed_once_) {
    const uint8_t dir = 0;
    if (!send(kHoming, &dir, 1)) return LinkFault::kDisconnected;
    homing_ = true;
  }
  int64_t last_rx = now_ns();
  while (!stop_) {
    pollfd p[2] = {{fd, POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    if (poll(p, 2, 5) < 0 && errno != EINTR) return LinkFault::kDisconnected;
    const int64_t now = now_ns();
    if (p[1].revents & POLLIN) {
      uint64_t v;
      (void)!read(wake_fd_, &v, sizeof v);
    }
    if (p[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      uint8_t buf[2048];
      ssize_t r = read(fd, buf, sizeof buf);
      if (r <= 0) return LinkFault::kDisconnected;
      dec_.push(buf, size_t(r));
      Packet pk;
      bool changed = false;
      while (dec_.next(pk)) changed |= handle(pk, now);
      last_rx = now;
      if (changed) publish_state();
    }
    if (dec_.stats().crc_errors != crc_seen_) {
      n_.crc_errors += dec_.stats().crc_errors - crc_seen_;
      crc_seen_ = dec_.stats().crc_errors;
      enter_safe(LinkFault::kBadCrc);
    }
    if (now - last_rx > cfg_.timeout_ms * kMs) return ++n_.timeouts, LinkFault::kTimeout;
    for (int64_t t : awaiting_)
      if (t && now - t > cfg_.timeout_ms * kMs) return ++n_.timeouts, LinkFault::kTimeout;
    const bool fresh = st_.stamp_ns > 0 && now - int64_t(st_.stamp_ns) <= int64_t(cfg_.max_state_age_ms * kMs);
    if (!fresh) fresh_since_ = 0;
    if (!fresh && st_.stamp_ns > 0) enter_safe(LinkFault::kStale);
    if (fresh && !fresh_since_) fresh_since_ = now;
    if (!process_commands(now)) return LinkFault::kDisconnected;
  }
  return LinkFault::kNone;
}

bool Wsg50Link::send(uint8_t id, const uint8_t* payload, size_t n) {
  const size_t len = encode(id, payload, n, tx_.data(), tx_.size());
  size_t off = 0;
  while (off < len) {
    ssize_t w = ::send(fd_, tx_.data() + off, len - off, MSG_NOSIGNAL);
    if (w < 0 && errno == EAGAIN) {
      pollfd p{fd_, POLLOUT, 0};
      if (poll(&p, 1, cfg_.timeout_ms) <= 0) return false;
      continue;
    }
    if (w <= 0) return false;
    off += size_t(w);
  }
  awaiting_[id] = now_ns();
  ++n_.commands;
  return true;
}

bool Wsg50Link::send_motion(uint8_t id, double width, double speed) {
  uint8_t pl[9] = {};
  size_t at = 0;
  if (id == kPrePosition) pl[at++] = 0;  // absolute, no stop on block
  put_f32(pl + at, float(width));
  put_f32(pl + at + 4, float(speed));
  return send(id, pl, at + 8);
}

// A packet from the device; true when the state the loop sees changed.
bool Wsg50Link::handle(const Packet& p, int64_t now) {
  ++n_.replies;
  const uint16_t s = p.status();
  auto answered = [&] {
    n_.round_trip_ms = double(now - awaiting_[p.id]) / kMs;
    awaiting_[p.id] = 0;
    ++n_.answered;
  };
  const bool motion = p.id == kHoming || p.id == kPrePosition || p.id == kGrasp || p.id == kRelease;
  if (p.id >= kSystemState && p.id <= kTemperature && p.id != kGraspingStats) {
    if (awaiting_[p.id]) answered();
    on_value(p, now);
    return true;
  }
  if (!motion) {
    if (awaiting_[p.id]) answered();
    if (p.id == kStop) stopping_ = false;
    if (s != E_SUCCESS) device_error(s, p.id);
    return false;
  }
  // Motions answer E_CMD_PENDING at once and their result when they end; the result of an
  // earlier motion of the same id may come first.
  const bool result = s == E_SUCCESS || s == E_CMD_ABORTED || s == E_AXIS_BLOCKED;
  if (awaiting_[p.id] && !result) {
    answered();
    if (s == E_ALREADY_RUNNING) {  // stop the motion under way; "follow" sends its target again
      follow_valid_ = false;
      stopping_ = send(kStop, nullptr, 0);
    } else if (s != E_CMD_PENDING) {
      if (p.id == kHoming) homing_ = false;
      device_error(s, p.id);
    }
    return false;
  }
  if (s == E_CMD_PENDING) return false;
  if (p.id == kHoming) homing_ = false, homed_ = homed_once_ = s == E_SUCCESS || homed_;
  if (!result && !(p.id == kGrasp && s == E_CMD_FAILED)) device_error(s, p.id);  // a failed grasp: no part (grasp_state)
  return false;
}

void Wsg50Link::on_value(const Packet& p, int64_t now) {
  if (p.status() != E_SUCCESS) return device_error(p.status(), p.id);
  const uint8_t* v = p.payload + 2;
  const size_t n = p.length - 2u;
  switch (p.id) {
    case kSystemState:
      if (n < 4) return;
      st_.system_state = get_u32(v);
      homed_ = get_u32(v) & kReferenced;
      if ((get_u32(v) & kFastStopped) && !n_.fast_stop) ++n_.fast_stops, n_.fast_stop = 1, say("fast stop (acknowledge with command 5)");
      else if (!(get_u32(v) & kFastStopped) && n_.fast_stop) n_.fast_stop = 0, say("fast stop acknowledged");
      if (n_.fast_stop) enter_safe(LinkFault::kFastStop);
      break;
    case kGraspingState:
      if (n >= 1) st_.grasp_state = v[0];
      break;
    case kOpeningWidth:
      if (n < 4) return;
      st_.opening = get_f32(v);
      st_.stamp_ns = double(now);
      st_.updates = double(++n_.updates);
      break;
    case kSpeed:
      if (n >= 4) st_.speed = get_f32(v);
      break;
    case kForce:
      if (n >= 4) st_.force = get_f32(v);
      break;
  }
}

void Wsg50Link::device_error(uint16_t status, uint8_t id) {
  ++n_.error_replies;
  n_.last_error = status;
  st_.last_error = status;
  if (said_error_ != status) say(std::string("the gripper answered ") + status_name(status) + " to " + command_name(id));
  said_error_ = status;
  publish_state();
  enter_safe(LinkFault::kDeviceError);
}

void Wsg50Link::enter_safe(LinkFault why) {
  fresh_since_ = 0;
  n_.fault = int(why);
  if (n_.safe && said_fault_ == why) return;
  const bool entering = !n_.safe;
  said_fault_ = why;
  n_.safe = 1;
  static constexpr const char* kActions[] = {"stop", "keep the grip", "open"};
  if (entering) {
    ++n_.safe_entries;
    say(std::string("safe state (") + kActions[int(cfg_.safe_action)] + "): " + to_string(why));
    pending_safe_ = true;
    if (fd_ >= 0) apply_safe_action();
  } else {
    say(std::string("still in the safe state: ") + to_string(why));
  }
}

// The configured safe action, once per entry; false when the link broke.
bool Wsg50Link::apply_safe_action() {
  if (!pending_safe_ || fd_ < 0) return true;
  pending_safe_ = false;
  follow_valid_ = false;
  switch (cfg_.safe_action) {
    case SafeAction::kStop: return send(kStop, nullptr, 0);
    case SafeAction::kKeep: return true;
    case SafeAction::kOpen:
      if (n_.fast_stop || !homed_) return true;  // a fast-stopped or unreferenced gripper does not move
      return send_motion(kRelease, cfg_.open_width, cfg_.safe_speed);
  }
  return true;
}

// The loop's newest command, as protocol commands; false when the link broke.
bool Wsg50Link::process_commands(int64_t now) {
  if (const double* c = cmd_box_.take()) std::memcpy(cmd_, c, sizeof cmd_), have_cmd_ = true;
  if (!apply_safe_action()) return false;
  if (n_.safe && fresh_since_ && !n_.fast_stop && now - fresh_since_ >= cfg_.recover_ms * kMs) {
    n_.safe = 0;
    n_.fault = 0;
    said_fault_ = LinkFault::kNone;
    follow_valid_ = false;
    last_mode_ = int(cmd_[3]);  // a command given while safe is not replayed
    say("state fresh again: left the safe state");
  }
  if (!have_cmd_) return true;
  const double opening = cmd_[0], speed = cmd_[1] > 0 ? cmd_[1] : cfg_.safe_speed, force = cmd_[2];
  const int mode = int(std::lround(cmd_[3]));
  if (force > 0 && force != sent_force_ && !awaiting_[kSetForceLimit]) {
    uint8_t pl[4];
    put_f32(pl, float(force));
    if (!send(kSetForceLimit, pl, 4)) return false;
    sent_force_ = force;
  }
  if (mode != last_mode_) {
    last_mode_ = mode;
    follow_valid_ = false;
    switch (CommandCode(mode)) {
      case CommandCode::kAckFastStop: return send(kAckFastStop, reinterpret_cast<const uint8_t*>("ack"), 3);
      case CommandCode::kStop: return send(kStop, nullptr, 0);
      case CommandCode::kFollow: break;
      default:
        if (n_.safe || homing_) return true;  // no new motion while safe
        if (mode == int(CommandCode::kGrasp)) return send_motion(kGrasp, opening, speed);
        if (mode == int(CommandCode::kRelease)) return send_motion(kRelease, opening, speed);
        if (mode == int(CommandCode::kHome)) return homing_ = true, send(kHoming, reinterpret_cast<const uint8_t*>("\0"), 1);
        return true;
    }
  }
  if (mode != int(CommandCode::kFollow) || n_.safe || homing_ || !homed_ || stopping_ || awaiting_[kPrePosition]) return true;
  if (follow_valid_ && std::abs(opening - follow_target_) <= cfg_.deadband) return true;
  if (!follow_valid_ && std::abs(opening - st_.opening) <= cfg_.deadband) return follow_valid_ = true, follow_target_ = opening, true;
  follow_target_ = opening;
  follow_valid_ = true;
  return send_motion(kPrePosition, opening, speed);
}

}  // namespace mca::gripper
