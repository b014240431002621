#include "tactile/dsacon_sim.h"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "common/loopback_tcp.h"
#include "common/write_all.h"
#include "mca/thread.h"
#include "tactile/dsacon_protocol.h"

namespace mca::tactile {

const char* to_string(Fault f) {
  switch (f) {
    case Fault::kNone: return "none";
    case Fault::kCrc: return "crc";
    case Fault::kTruncate: return "truncate";
    case Fault::kGarbage: return "garbage";
    case Fault::kLength: return "length";
    case Fault::kSilence: return "silence";
    case Fault::kDisconnect: return "disconnect";
  }
  return "?";
}

bool parse_fault(const std::string& s, Fault& f) {
  for (Fault x : {Fault::kNone, Fault::kCrc, Fault::kTruncate, Fault::kGarbage, Fault::kLength, Fault::kSilence, Fault::kDisconnect})
    if (s == to_string(x)) {
      f = x;
      return true;
    }
  return false;
}

Dsacon32Simulator::Dsacon32Simulator(SimulatorConfig c) : cfg_(c) {}
Dsacon32Simulator::~Dsacon32Simulator() { stop(); }

void Dsacon32Simulator::set_contact(double force, double cu, double cv) {
  std::lock_guard<std::mutex> l(m_);
  cfg_.force_n = force;
  cfg_.cu_mm = cu;
  cfg_.cv_mm = cv;
  cfg_.own_finger1 = false;
}

void Dsacon32Simulator::set_contacts(double force, const double cu[2], const double cv[2]) {
  std::lock_guard<std::mutex> l(m_);
  cfg_.force_n = force;
  cfg_.cu_mm = cu[0], cfg_.cv_mm = cv[0];
  cfg_.cu1_mm = cu[1], cfg_.cv1_mm = cv[1];
  cfg_.own_finger1 = true;
}

void Dsacon32Simulator::set_fault(Fault f, int every) {
  std::lock_guard<std::mutex> l(m_);
  cfg_.fault = f;
  cfg_.fault_every = std::max(1, every);
}

std::string Dsacon32Simulator::address() const {
  return cfg_.use_pty ? pty_name_ : "tcp:127.0.0.1:" + std::to_string(port_);
}

void Dsacon32Simulator::cells(uint16_t* out) const {
  SimulatorConfig c;
  {
    std::lock_guard<std::mutex> l(m_);
    c = cfg_;
  }
  double pads[2][kCellsY * 2 * kCellsX];
  render_patch(pads[0], kCellsY, 2 * kCellsX, c.cu_mm, c.cv_mm, c.force_n, c.model);
  if (c.own_finger1) render_patch(pads[1], kCellsY, 2 * kCellsX, c.cu1_mm, c.cv1_mm, c.force_n, c.model);
  // matrix 2f: pad columns 0..3 of finger f, matrix 2f + 1: columns 4..7; each row-major
  size_t k = 0;
  for (int f = 0; f < 2; ++f)
    for (int half = 0; half < 2; ++half)
      for (int r = 0; r < kCellsY; ++r)
        for (int x = 0; x < kCellsX; ++x)
          out[k++] = uint16_t(std::clamp(std::round(pads[f == 1 && c.own_finger1][r * 2 * kCellsX + half * kCellsX + x]), 0.0, 4095.0));
}

void Dsacon32Simulator::start() {
  if (cfg_.use_pty) {
    int slave = -1;
    char name[256];
    if (openpty(&pty_master_, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error(std::string("openpty: ") + std::strerror(errno));
    termios t;
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    close(slave);  // the driver opens it by name
    pty_name_ = name;
  } else {
    const device::LoopbackListener l = device::listen_loopback(cfg_.port, 1);
    listen_fd_ = l.fd;
    port_ = l.port;
  }
  stop_ = false;
  thread_ = start_named_thread("mca:dsacon-sim", [this] { run(); });
}

void Dsacon32Simulator::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
  if (pty_master_ >= 0) close(pty_master_);
  listen_fd_ = pty_master_ = -1;
}

void Dsacon32Simulator::run() {
  while (!stop_) {
    if (cfg_.use_pty) {
      serve(pty_master_);
      continue;
    }
    const int fd = device::accept_client(listen_fd_, 50);
    if (fd < 0) continue;
    ++connections_;
    serve(fd);
    close(fd);
  }
}

// The state of one connection: the host's commands as decoded so far, what it asked to be
// streamed, and when the next frame is due.
struct Dsacon32Simulator::Session {
  using clock = std::chrono::steady_clock;
  Session(int fd_, const SimulatorConfig& c)
      : fd(fd_), streaming(c.stream_on_connect), rate(c.stream_on_connect ? c.stream_rate : 0) {}
  // Writes all of `b`; false when the connection is gone.
  bool send_all(const std::vector<uint8_t>& b) const { return device::write_all(fd, b.data(), b.size()); }
  bool reply(uint8_t id, const std::vector<uint8_t>& body) {
    out.clear();
    dsa::encode_packet(id, body.data(), body.size(), out);
    return send_all(out);
  }

  const int fd;
  dsa::Decoder dec;
  std::vector<uint8_t> out, payload;
  bool streaming, rle = false;
  double rate;  // frames/s; -1: one frame asked for
  clock::time_point next_frame = clock::now();
  clock::time_point silent_until = clock::now();
  const clock::time_point t0 = clock::now();
  uint64_t sent_here = 0;  // frames of this connection (fault_every counts these)
};

// One connection: answer commands, stream frames, inject faults. Returns on disconnect.
void Dsacon32Simulator::serve(int fd) {
  Session s(fd, cfg_);
  while (!stop_) {
    const Step step = receive(s);
    if (step == Step::kClosed) return;
    if (step == Step::kRetry) continue;
    if (!stream_frame(s)) return;
  }
}

// Waits up to 2 ms for bytes from the host and answers each complete command.
Dsacon32Simulator::Step Dsacon32Simulator::receive(Session& s) {
  pollfd p{s.fd, POLLIN, 0};
  if (poll(&p, 1, 2) <= 0) return Step::kContinue;
  uint8_t buf[512];
  ssize_t n = read(s.fd, buf, sizeof buf);
  if (n <= 0) {
    if (cfg_.use_pty) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      return Step::kRetry;
    }
    return Step::kClosed;  // the client left
  }
  s.dec.push(buf, size_t(n));
  uint8_t id;
  const uint8_t* pl;
  size_t len;
  while (s.dec.next(id, pl, len)) {
    std::vector<uint8_t> body;
    answer(s, id, pl, len, body);
    if (!s.reply(id, body)) return Step::kClosed;
  }
  return Step::kContinue;
}

// The reply body to command `id`: an error code (0 success), then the command's data.
void Dsacon32Simulator::answer(Session& s, uint8_t id, const uint8_t* pl, size_t len, std::vector<uint8_t>& body) {
  dsa::put_u16(body, 0);  // error code: success
  switch (id) {
    case dsa::kQueryController:
      dsa::put_u16(body, 0x0102);  // firmware version
      body.push_back(1);           // serial interface
      break;
    case dsa::kQuerySensor:
      dsa::put_u16(body, kMatrices);
      break;
    case dsa::kQueryMatrix: {
      if (len < 1 || pl[0] >= kMatrices) {
        body.clear();
        dsa::put_u16(body, 1);  // error: no such matrix
        break;
      }
      dsa::put_f32(body, float(cfg_.model.pitch_mm));
      dsa::put_f32(body, float(cfg_.model.pitch_mm));
      dsa::put_u16(body, kCellsX);
      dsa::put_u16(body, kCellsY);
      body.push_back(pl[0]);
      break;
    }
    case dsa::kAcquisition:
      acquisition(s, pl, len);
      break;
    default:
      body.clear();
      dsa::put_u16(body, 2);  // unknown command
  }
}

// Starts or stops streaming as the host asks: flags (start, RLE), then u16 frames/s (0: one frame).
void Dsacon32Simulator::acquisition(Session& s, const uint8_t* pl, size_t len) {
  using clock = Session::clock;
  if (len < 3) return;
  const uint8_t flags = pl[0];
  s.rle = flags & dsa::kRleFlag;
  s.rate = dsa::get_u16(pl + 1);
  s.streaming = (flags & dsa::kStartFlag) != 0;
  s.next_frame = clock::now();
  if (s.streaming && s.rate == 0) {  // a single frame
    s.streaming = false;
    s.next_frame = clock::now() - std::chrono::seconds(1);
    s.rate = -1;
  }
}

// Sends the next frame when one is due (with a fault injected when one is due); false when
// the connection is gone or a disconnect was injected.
bool Dsacon32Simulator::stream_frame(Session& s) {
  const auto now = Session::clock::now();
  if (!((s.streaming || s.rate < 0) && now >= s.next_frame && now >= s.silent_until)) return true;
  uint16_t cells[kCells];
  this->cells(cells);
  uint32_t ts = uint32_t(std::chrono::duration_cast<std::chrono::milliseconds>(now - s.t0).count());
  dsa::encode_frame(ts, cells, kCells, s.rle, s.payload);
  s.out.clear();
  dsa::encode_packet(dsa::kFrame, s.payload.data(), s.payload.size(), s.out);
  if (!inject_fault(s, now)) return false;
  if (!s.send_all(s.out)) return false;
  ++frames_;
  if (s.rate > 0) s.next_frame += std::chrono::microseconds(int64_t(1e6 / s.rate));
  else s.rate = 0;
  return true;
}

// Every fault_every-th frame of the connection: corrupts the packet in s.out, or falls
// silent for silence_ms, or (TCP) returns false to drop the connection.
bool Dsacon32Simulator::inject_fault(Session& s, std::chrono::steady_clock::time_point now) {
  Fault fault;
  int every;
  {
    std::lock_guard<std::mutex> l(m_);
    fault = cfg_.fault;
    every = cfg_.fault_every;
  }
  ++s.sent_here;
  if (fault == Fault::kNone || s.sent_here % uint64_t(every) != 0) return true;
  ++faults_;
  std::vector<uint8_t>& out = s.out;
  switch (fault) {
    case Fault::kCrc: out[out.size() - 1] ^= 0x5A; break;
    case Fault::kTruncate: out.resize(out.size() / 2); break;
    case Fault::kGarbage: {
      std::vector<uint8_t> g = {0x13, 0xAA, 0x37, 0xAA, 0xAA, 0x00, 0xFF, 0x42, 0xAA};
      out.insert(out.begin(), g.begin(), g.end());
      break;
    }
    case Fault::kLength: {
      std::vector<uint8_t> bad = {0xAA, 0xAA, 0xAA, 0x00, 0xFF, 0xFF, 0x01, 0x02};
      out.insert(out.begin(), bad.begin(), bad.end());
      break;
    }
    case Fault::kSilence:
      s.silent_until = now + std::chrono::milliseconds(cfg_.silence_ms);
      break;
    case Fault::kDisconnect:
      if (!cfg_.use_pty) return false;
      break;
    case Fault::kNone: break;
  }
  return true;
}

}  // namespace mca::tactile
