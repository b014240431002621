// A camera at its wire for the camera benchmarks: raw gray8 frames at a fixed rate on a
// loopback TCP port (as tools/robot_sim serves its cameras), opened by vision.Camera or a
// bare cv::VideoCapture through the same GStreamer pipeline (pipeline()). Every frame
// carries the steady-clock time it was handed to the socket and its number in its first 16
// pixels (two little-endian int64), so a reader tells each frame's latency from its pixels.
// One client at a time; a newer one replaces it.
#pragma once
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mca/thread.h"
#include "mca/time.h"

namespace mca::bench {

class FrameStream {
 public:
  FrameStream(int width, int height, int fps) : w_(width), h_(height), fps_(fps), frame_(size_t(width) * height, 128) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd_, 4) != 0)
      throw std::runtime_error(std::string("frame stream: cannot listen on 127.0.0.1: ") + std::strerror(errno));
    socklen_t n = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n);
    port_ = ntohs(a.sin_port);
    fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
    for (size_t i = 16; i < frame_.size(); ++i) frame_[i] = uint8_t(i * 7);  // some texture
    thread_ = mca::start_named_thread("bench:frames", [this] { run(); });
  }
  ~FrameStream() {
    stop_ = true;
    thread_.join();
    if (client_ >= 0) close(client_);
    close(fd_);
  }
  int port() const { return port_; }
  uint64_t sent() const { return sent_.load(); }  // frames sent whole to a client
  std::string pipeline() const {
    return "tcpclientsrc host=127.0.0.1 port=" + std::to_string(port_) + " ! rawvideoparse width=" + std::to_string(w_) +
           " height=" + std::to_string(h_) + " format=gray8 framerate=" + std::to_string(fps_) +
           "/1 ! videoconvert ! appsink max-buffers=1 drop=true sync=false";
  }
  // The send time (steady clock, ns) and number of a frame, from its first pixels.
  static int64_t stamp_of(const uint8_t* px) {
    int64_t t;
    std::memcpy(&t, px, sizeof t);
    return t;
  }
  static int64_t number_of(const uint8_t* px) {
    int64_t k;
    std::memcpy(&k, px + 8, sizeof k);
    return k;
  }

 private:
  void run() {
    const int64_t period = 1000000000LL / fps_;
    int64_t next = monotonic_now().count();
    for (int64_t k = 1; !stop_.load(); ++k) {
      for (int c; (c = accept(fd_, nullptr, nullptr)) >= 0;) {
        if (client_ >= 0) close(client_);
        client_ = c;
        timeval tv{1, 0};
        setsockopt(client_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
      }
      if (client_ >= 0) send_frame(k);
      next += period;
      const int64_t now = monotonic_now().count();
      if (next < now) next = now;  // fell behind: no burst
      timespec ts{time_t(next / 1000000000LL), long(next % 1000000000LL)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
    }
  }
  void send_frame(int64_t k) {
    const int64_t t = monotonic_now().count();
    std::memcpy(frame_.data(), &t, 8);
    std::memcpy(frame_.data() + 8, &k, 8);
    const uint8_t* p = frame_.data();
    for (size_t left = frame_.size(); left > 0;) {
      const ssize_t n = ::send(client_, p, left, MSG_NOSIGNAL);
      if (n <= 0) {
        close(client_), client_ = -1;
        return;
      }
      p += n, left -= size_t(n);
    }
    ++sent_;
  }

  int w_, h_, fps_;
  std::vector<uint8_t> frame_;
  int fd_ = -1, client_ = -1, port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> sent_{0};
  std::thread thread_;
};

}  // namespace mca::bench
