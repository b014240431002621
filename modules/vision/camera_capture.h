// The capture side of vision.Camera: a capture thread that opens the camera (a V4L2 device or
// a GStreamer pipeline, through cv::VideoCapture), reads frames, converts them into the
// FrameMailbox and reopens it with a bounded backoff after a failure, end of stream or stall;
// and a watchdog thread that notices a capture thread stuck in a blocking call of the backend
// (cv::VideoCapture::open and read can block for ever on a stalled pipeline) and abandons it
// for a fresh one. Everything the threads touch lives in one CaptureState, shared by the
// module and the threads: an abandoned thread that returns late finds its state alive and
// just ends, so the module's stop() waits only a bounded time and its destruction is safe.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "vision/camera.h"

namespace mca::vision {

struct CaptureConfig {
  std::string label;   // "camera 'vision.left'" for messages
  std::string source;  // a device path / index or a pipeline
  bool gstreamer = false;
  int width = 0, height = 0;  // requested of a V4L2 device (0: the driver's choice)
  double fps = 0;
  std::string fourcc;         // requested pixel format ("MJPG", "YUYV"; "": the driver's)
  bool rgb = false;           // the board is rgb8
  int rows = 0, cols = 0, type = 0;  // the board
  int open_timeout_ms = 5000, read_timeout_ms = 2000;
  int backoff_ms = 100, max_backoff_ms = 2000, stop_timeout_ms = 500;
};

// A device control (exposure, gain): what the loop asks, what the backend did with it.
struct CaptureControl {
  std::atomic<double> wanted{-1};      // < 0: leave as the camera has it
  std::atomic<uint64_t> request{0};    // bumped by the loop with each new `wanted`
  std::atomic<int> supported{0};       // 0 unknown (not opened yet), 1 yes, -1 no
  std::atomic<int> applied{0};         // 1 applied, 0 nothing asked, -1 refused by the backend
};

struct CaptureState {
  CaptureConfig cfg;
  FrameMailbox mailbox;
  CaptureControl exposure, gain;
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> generation{1};  // the live capture thread's; others are abandoned
  std::atomic<int> connected{0};
  // phase of the live capture thread and when it entered it (for the watchdog)
  enum Phase { kIdle, kOpening, kReading };
  std::atomic<int> phase{kIdle};
  std::atomic<int64_t> phase_since_ns{0};
  std::atomic<uint64_t> next_seq{0}, frames{0}, open_failures{0}, read_failures{0}, convert_failures{0}, stalls{0},
      connects{0};
  std::atomic<int> threads{0};  // capture threads not yet ended (live + abandoned)
  std::atomic<int> granted_width{0}, granted_height{0};
  std::atomic<double> granted_fps{0};
  std::atomic<int> delivered{-1};  // Delivered of the last frame
  std::mutex m;                    // for the threads' waits only; never taken by the loop
  std::mutex write_m;              // the capture threads' side of the mailbox (one writer at a time)
  std::condition_variable cv;
  int said = -1;                   // the last state said on stderr (under m)

  bool live(uint64_t gen) const { return !stop.load() && generation.load() == gen; }
  void set_phase(uint64_t gen, Phase p);
  // Says `text` on stderr when `state` differs from the last one said.
  void say(int state, const std::string& text);
};

// Starts the watchdog, which starts the first capture thread.
std::thread start_capture(const std::shared_ptr<CaptureState>& s);
// Stops both; returns within about stop_timeout_ms even when a capture thread is stuck in the
// backend (it is then left to end on its own). `watchdog` is joined.
void stop_capture(const std::shared_ptr<CaptureState>& s, std::thread& watchdog);

}  // namespace mca::vision
