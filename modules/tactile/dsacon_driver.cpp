// tactile.Dsacon32: the driver of a DSACON32 tactile controller (protocol: dsacon_protocol.h)
// over TCP ("tcp:HOST:PORT") or a serial device path (a tty or pty). An I/O thread of the
// module connects, queries the controller, sensor and matrix configuration, starts the
// acquisition and decodes the pushed frames; sense() only takes the newest complete frame
// from a lock-free mailbox, so the hand loop never waits for the wire. Every fault - bad
// CRC, garbage, impossible length, a controller that stops answering or disconnects - is
// counted on SO; silence and disconnects lead to a reconnect with exponential backoff.
// The cells leave in the pad layout of sim.Gripper: finger 0 (matrices 0 | 1 side by side,
// 7 rows x 8 columns), then finger 1 (matrices 2 | 3).
// Stale data is never shown as contact: when the newest frame is older than `max_frame_age`
// or the link is down, SO `valid` is 0 and the cells are zeroed (downstream features then
// see no contact; grasp.Controller, fed `valid`, treats it as sensor loss and keeps its grip).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <ostream>
#include <string>
#include <thread>

#include "common/write_all.h"
#include "mca/edge.h"
#include "mca/registry.h"
#include "mca/thread.h"
#include "tactile/dsacon_protocol.h"
#include "tactile/patch.h"

namespace mca::tactile {

class Dsacon32Driver : public Module {
 public:
  static constexpr int kMatrices = 4, kCellsX = 4, kCellsY = 7, kCells = 112;
  enum Error { kOk = 0, kConnectFailed = 1, kNoReply = 2, kLayoutMismatch = 3, kControllerError = 4 };

  SoBlock cells{this, "cells", pad_cells(2, kCellsY, 2 * kCellsX)};  // finger 0 (7 x 8), then finger 1
  SoElement connected{this, "connected", "", 0, "1 while frames arrive"};
  SoElement frames{this, "frames", "", 0, "frames decoded"};
  SoElement crc_errors{this, "crc_errors", "", 0, "packets with a bad CRC (also truncated ones)"};
  SoElement skipped_bytes{this, "skipped_bytes", "", 0, "garbage skipped while resynchronising"};
  SoElement bad_lengths{this, "bad_lengths", "", 0, "impossible packet lengths"};
  SoElement bad_frames{this, "bad_frames", "", 0, "frames whose size did not match the sensor"};
  SoElement timeouts{this, "timeouts", "", 0, "the controller fell silent"};
  SoElement reconnects{this, "reconnects", "", 0, "connections made after the first"};
  SoElement frame_age_ms{this, "frame_age_ms", "ms", 0, "age of the newest frame"};
  SoElement last_error{this, "last_error", "", 0, "0 ok, 1 connect, 2 no reply, 3 layout, 4 controller error"};
  SoElement valid{this, "valid", "", 0, "1 while connected and the newest frame is at most max_frame_age old; 0: cells zeroed"};

  Parameter<std::string> address{this, "address", "tcp:127.0.0.1:5000", ParamInfo().describe("'tcp:HOST:PORT' or a serial device path")};
  Parameter<int> rate{this, "rate", 200, ParamInfo().range(0, 1000).unit("Hz").describe("frame rate asked of the controller")};
  Parameter<bool> rle{this, "rle", true, ParamInfo().describe("ask for run-length encoded frames")};
  Parameter<int> timeout_ms{this, "timeout_ms", 500, ParamInfo().range(10, 60000).unit("ms").describe("silence after which the link is reset")};
  Parameter<int> backoff_ms{this, "backoff_ms", 50, ParamInfo().range(1, 60000).unit("ms").describe("first reconnect delay (doubles)")};
  Parameter<int> max_backoff_ms{this, "max_backoff_ms", 2000, ParamInfo().range(1, 600000).unit("ms")};
  Parameter<double> max_frame_age{this, "max_frame_age", 100, ParamInfo().range(1, 60000).unit("ms").describe("older data is invalid: valid = 0, cells zeroed").runtime()};

  Dsacon32Driver() : mailbox_(kCells + 1) {}
  ~Dsacon32Driver() override { halt(); }

  void start() override {
    stop_ = false;
    io_ = start_named_thread("mca:dsacon", [this] { io_main(); });
  }
  void stop() override { halt(); }
  bool needs_real_time_io() const override { return true; }
  void health(std::ostream& os) const override {
    os << "frames " << frames_.load() << ", crc errors " << crc_.load() << ", bad lengths " << bad_len_.load()
       << ", bad frames " << bad_frames_.load() << ", skipped bytes " << skipped_.load() << ", timeouts "
       << timeouts_.load() << ", reconnects " << reconnects_.load() << ", invalid spells " << invalid_spells_.load()
       << (last_error_.load() ? ", last error " + std::to_string(last_error_.load()) : "");
  }

  void sense() override {
    if (const double* in = mailbox_.take()) {
      cells.assign(in);
      last_frame_ = now();
      have_frame_ = true;
    }
    connected.set(connected_.load());
    frames.set(double(frames_.load()));
    crc_errors.set(double(crc_.load()));
    skipped_bytes.set(double(skipped_.load()));
    bad_lengths.set(double(bad_len_.load()));
    bad_frames.set(double(bad_frames_.load()));
    timeouts.set(double(timeouts_.load()));
    reconnects.set(double(reconnects_.load()));
    last_error.set(double(last_error_.load()));
    const double age = have_frame_ ? to_seconds(now() - last_frame_) * 1000.0 : -1.0;
    frame_age_ms.set(age);
    const bool ok = connected_.load() && have_frame_ && age <= max_frame_age();
    if (!ok) cells.assign(kZeros);  // never stale data as contact
    if (!ok && valid() != 0) invalid_spells_.store(invalid_spells_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    valid.set(ok);
  }

 private:
  void halt() {
    stop_ = true;
    if (io_.joinable()) io_.join();
  }

  int open_link() {
    const std::string a = address();
    if (a.rfind("tcp:", 0) == 0) {
      size_t c = a.rfind(':');
      std::string host = a.substr(4, c - 4), port = a.substr(c + 1);
      addrinfo hints{}, *res = nullptr;
      hints.ai_family = AF_INET;
      hints.ai_socktype = SOCK_STREAM;
      if (getaddrinfo(host.c_str(), port.c_str(), &hints, &res) != 0 || !res) return -1;
      int fd = socket(AF_INET, SOCK_STREAM, 0);
      int ok = fd >= 0 ? connect(fd, res->ai_addr, res->ai_addrlen) : -1;
      freeaddrinfo(res);
      if (ok != 0) {
        if (fd >= 0) close(fd);
        return -1;
      }
      int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      return fd;
    }
    int fd = ::open(a.c_str(), O_RDWR | O_NOCTTY);
    if (fd < 0) return -1;
    termios t;
    if (tcgetattr(fd, &t) == 0) {
      cfmakeraw(&t);
      cfsetspeed(&t, B115200);
      tcsetattr(fd, TCSANOW, &t);
    }
    return fd;
  }

  bool send(int fd, uint8_t id, const std::vector<uint8_t>& body) {
    tx_.clear();
    dsa::encode_packet(id, body.data(), body.size(), tx_);
    return device::write_all(fd, tx_.data(), tx_.size());
  }

  // Reads until a packet `id` arrives (skipping pushed frames); false on timeout or EOF.
  bool await(int fd, uint8_t id, std::vector<uint8_t>& reply) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms());
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      uint8_t pid;
      const uint8_t* pl;
      size_t len;
      while (dec_.next(pid, pl, len)) {
        if (pid == id) {
          reply.assign(pl, pl + len);
          return true;
        }
        if (pid == dsa::kFrame) handle_frame(pl, len);  // unsolicited: keep the data, go on waiting
      }
      if (!pump(fd, 20)) return false;
    }
    return false;
  }

  // Reads what is there (waiting up to ms); false on EOF / error.
  bool pump(int fd, int ms) {
    pollfd p{fd, POLLIN, 0};
    int r = poll(&p, 1, ms);
    if (r < 0) return false;
    if (r == 0) return true;
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL) && !(p.revents & POLLIN)) return false;
    uint8_t buf[2048];
    ssize_t n = read(fd, buf, sizeof buf);
    if (n <= 0) return false;
    dec_.push(buf, size_t(n));
    publish_stats();
    return true;
  }

  void publish_stats() {
    const dsa::DecoderStats& s = dec_.stats();
    crc_ = base_.crc_errors + s.crc_errors;
    skipped_ = base_.skipped_bytes + s.skipped_bytes;
    bad_len_ = base_.bad_lengths + s.bad_lengths;
  }

  void handle_frame(const uint8_t* pl, size_t len) {
    uint16_t raw[kCells];
    uint32_t ts;
    bool is_rle;
    if (!dsa::decode_frame(pl, len, raw, kCells, ts, is_rle)) {
      ++bad_frames_;
      return;
    }
    // matrices -> pads: matrix 2f is columns 0..3 of finger f, 2f + 1 columns 4..7
    double* out = mailbox_.write_buffer();
    size_t k = 0;
    for (int f = 0; f < 2; ++f)
      for (int half = 0; half < 2; ++half)
        for (int r = 0; r < kCellsY; ++r)
          for (int x = 0; x < kCellsX; ++x) out[f * 56 + r * 8 + half * kCellsX + x] = raw[k++];
    out[kCells] = ts;
    connected_ = 1;  // before the frame is visible: the loop never sees a frame of a "down" link
    last_rx_ = std::chrono::steady_clock::now();
    mailbox_.publish();
    ++frames_;
  }

  bool handshake(int fd) {
    std::vector<uint8_t> r;
    if (!send(fd, dsa::kQueryController, {}) || !await(fd, dsa::kQueryController, r) || r.size() < 2) return fail(kNoReply);
    if (dsa::get_u16(r.data()) != 0) return fail(kControllerError);
    if (!send(fd, dsa::kQuerySensor, {}) || !await(fd, dsa::kQuerySensor, r) || r.size() < 4) return fail(kNoReply);
    if (dsa::get_u16(r.data()) != 0) return fail(kControllerError);
    if (dsa::get_u16(r.data() + 2) != kMatrices) return fail(kLayoutMismatch);
    for (uint8_t m = 0; m < kMatrices; ++m) {
      if (!send(fd, dsa::kQueryMatrix, {m}) || !await(fd, dsa::kQueryMatrix, r) || r.size() < 14) return fail(kNoReply);
      if (dsa::get_u16(r.data()) != 0) return fail(kControllerError);
      if (dsa::get_u16(r.data() + 10) != kCellsX || dsa::get_u16(r.data() + 12) != kCellsY) return fail(kLayoutMismatch);
    }
    std::vector<uint8_t> acq = {uint8_t(dsa::kStartFlag | (rle() ? dsa::kRleFlag : 0))};
    dsa::put_u16(acq, uint16_t(rate()));
    if (!send(fd, dsa::kAcquisition, acq) || !await(fd, dsa::kAcquisition, r) || r.size() < 2) return fail(kNoReply);
    if (dsa::get_u16(r.data()) != 0) return fail(kControllerError);
    last_error_ = kOk;
    return true;
  }
  bool fail(Error e) {
    last_error_ = e;
    return false;
  }

  void io_main() {
    int backoff = backoff_ms();
    bool first = true;
    while (!stop_) {
      int fd = open_link();
      if (fd < 0) {
        last_error_ = kConnectFailed;
      } else {
        if (!first) ++reconnects_;
        first = false;
        base_.crc_errors += dec_.stats().crc_errors;
        base_.skipped_bytes += dec_.stats().skipped_bytes;
        base_.bad_lengths += dec_.stats().bad_lengths;
        dec_ = dsa::Decoder();
        if (handshake(fd)) {
          backoff = backoff_ms();
          last_rx_ = std::chrono::steady_clock::now();
          while (!stop_) {
            if (!pump(fd, 20)) break;  // disconnected
            uint8_t id;
            const uint8_t* pl;
            size_t len;
            while (dec_.next(id, pl, len))
              if (id == dsa::kFrame) handle_frame(pl, len);
            publish_stats();
            if (std::chrono::steady_clock::now() - last_rx_ > std::chrono::milliseconds(timeout_ms())) {
              ++timeouts_;
              break;
            }
          }
          if (stop_) send(fd, dsa::kAcquisition, {0, 0, 0});  // stop the acquisition
        }
        connected_ = 0;
        close(fd);
      }
      // back off before the next attempt, in small steps so that stop() is prompt
      for (int waited = 0; waited < backoff && !stop_; waited += 10) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      backoff = std::min(backoff * 2, max_backoff_ms());
    }
  }

  static constexpr double kZeros[kCells] = {};
  std::atomic<uint64_t> invalid_spells_{0};  // times valid went from 1 to 0 (loop thread writes)
  Mailbox mailbox_;
  std::thread io_;
  std::atomic<bool> stop_{false};
  std::atomic<int> connected_{0}, last_error_{0};
  std::atomic<uint64_t> frames_{0}, crc_{0}, skipped_{0}, bad_len_{0}, bad_frames_{0}, timeouts_{0}, reconnects_{0};
  dsa::Decoder dec_;
  dsa::DecoderStats base_;
  std::vector<uint8_t> tx_;
  std::chrono::steady_clock::time_point last_rx_;
  TimePoint last_frame_{0};
  bool have_frame_ = false;
};

}  // namespace mca::tactile

MCA_REGISTER_MODULE(mca::tactile::Dsacon32Driver, "tactile.Dsacon32",
                    "driver of a DSACON32 tactile controller over TCP or a serial device")
