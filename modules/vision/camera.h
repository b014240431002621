// The parts of vision.Camera (camera.cpp) that are not the module itself, each testable
// alone: the conversion of what a backend delivers into the board's format, the mapping of
// backend frame stamps onto the steady clock, and the newest-frame mailbox between the
// capture thread and the loop.
#pragma once
#include <opencv2/core.hpp>

#include <atomic>
#include <cstdint>
#include <string>

#include "mca/status.h"

namespace mca::vision {

// What a backend delivered, as far as the bytes tell: 1 channel is grey (or, in one row
// starting FF D8, a JPEG), 2 channels YUYV (YUY2), 3 BGR, 4 BGRA.
enum class Delivered { kGray, kJpeg, kYuyv, kBgr, kBgra, kUnknown };
Delivered classify_frame(const cv::Mat& in);
const char* to_string(Delivered d);

// Converts `in` into `out`, which keeps its size and type (a board's gray8 / bgr8 / rgb8
// buffer: CV_8UC1 or CV_8UC3; `rgb` for rgb8); a frame of another size is resized. `scratch`
// holds intermediate results (it grows once, then conversions of the same input reuse it).
// An error says why the frame could not be converted.
Status convert_frame(const cv::Mat& in, cv::Mat& out, bool rgb, cv::Mat& scratch, cv::Mat& scratch2);

// Capture times on the steady clock from backend stamps (ms on the backend's own time line,
// e.g. a GStreamer buffer's PTS or a V4L2 buffer's timestamp): a frame was captured at
// stamp + offset, with the offset the smallest arrival - stamp seen since reset(), so the
// spacing of the stamps is kept and the anchor is the frame that arrived with the least delay.
// Without usable stamps (0, negative or not increasing) the arrival time is the capture time.
class CaptureClock {
 public:
  void reset() { have_offset_ = false, last_stamp_ms_ = -1; }
  int64_t capture_ns(double stamp_ms, int64_t arrival_ns);
  bool uses_backend_stamps() const { return have_offset_; }

 private:
  bool have_offset_ = false;
  int64_t offset_ns_ = 0;
  double last_stamp_ms_ = -1;
};

// Hands the newest complete frame from one writer thread to one reader without either
// waiting: three preallocated slots (the writer's, the reader's and one in between that they
// swap atomically). A frame published before the reader took the previous one replaces it;
// such frames are counted as overwritten.
class FrameMailbox {
 public:
  struct Slot {
    cv::Mat image;
    uint64_t seq = 0;
    int64_t capture_ns = 0;
    int64_t arrival_ns = 0;
  };
  void allocate(int rows, int cols, int type);  // before either side runs
  Slot& write_slot() { return slots_[back_]; }  // writer: fill, then publish()
  void publish();
  const Slot* take();  // reader: the newest frame if one arrived since the last take, else null
  uint64_t overwritten() const { return overwritten_.load(std::memory_order_relaxed); }
  uint64_t published() const { return published_.load(std::memory_order_relaxed); }

 private:
  static constexpr unsigned kFresh = 4;
  Slot slots_[3];
  unsigned back_ = 0, front_ = 1;
  std::atomic<unsigned> middle_{2};
  std::atomic<uint64_t> overwritten_{0}, published_{0};
};

}  // namespace mca::vision
