// Frame conversion, capture clock and frame mailbox of vision.Camera (camera.h).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/camera.h"

namespace mca::vision {

Delivered classify_frame(const cv::Mat& in) {
  if (in.empty() || in.depth() != CV_8U) return Delivered::kUnknown;
  switch (in.channels()) {
    case 1:
      if (in.rows == 1 && in.cols > 2 && in.ptr(0)[0] == 0xFF && in.ptr(0)[1] == 0xD8) return Delivered::kJpeg;
      return Delivered::kGray;
    case 2: return Delivered::kYuyv;
    case 3: return Delivered::kBgr;
    case 4: return Delivered::kBgra;
    default: return Delivered::kUnknown;
  }
}

const char* to_string(Delivered d) {
  switch (d) {
    case Delivered::kGray: return "gray8";
    case Delivered::kJpeg: return "jpeg";
    case Delivered::kYuyv: return "yuyv";
    case Delivered::kBgr: return "bgr8";
    case Delivered::kBgra: return "bgra8";
    case Delivered::kUnknown: break;
  }
  return "unknown";
}

namespace {
// The colour conversion from a decoded frame of `channels` (1, 2 = YUYV, 3 = BGR, 4 = BGRA)
// to `out_channels` (1 or 3, RGB order if `rgb`); -1 when none is needed.
int conversion_code(int channels, int out_channels, bool rgb) {
  if (out_channels == 1) {
    if (channels == 2) return cv::COLOR_YUV2GRAY_YUYV;
    if (channels == 3) return cv::COLOR_BGR2GRAY;
    if (channels == 4) return cv::COLOR_BGRA2GRAY;
    return -1;
  }
  if (channels == 1) return rgb ? cv::COLOR_GRAY2RGB : cv::COLOR_GRAY2BGR;
  if (channels == 2) return rgb ? cv::COLOR_YUV2RGB_YUYV : cv::COLOR_YUV2BGR_YUYV;
  if (channels == 3) return rgb ? cv::COLOR_BGR2RGB : -1;
  return rgb ? cv::COLOR_BGRA2RGB : cv::COLOR_BGRA2BGR;
}
}  // namespace

Status convert_frame(const cv::Mat& in, cv::Mat& out, bool rgb, cv::Mat& scratch, cv::Mat& scratch2) {
  const Delivered kind = classify_frame(in);
  if (kind == Delivered::kUnknown)
    return Status::error("a frame of type " + cv::typeToString(in.type()) + " (expected 8-bit grey, YUYV, BGR, BGRA or JPEG)");
  if (out.depth() != CV_8U || (out.channels() != 1 && out.channels() != 3))
    return Status::error("the board's format is not gray8, bgr8 or rgb8");
  cv::Mat src = in;
  if (kind == Delivered::kJpeg) {
    scratch2 = cv::imdecode(in, out.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (scratch2.empty()) return Status::error("a JPEG frame that does not decode");
    src = scratch2;
  }
  const int code = conversion_code(src.channels(), out.channels(), rgb);
  const bool same_size = src.rows == out.rows && src.cols == out.cols;
  if (code < 0 && same_size) {
    src.copyTo(out);
    return {};
  }
  cv::Mat converted = src;
  if (code >= 0) {
    cv::cvtColor(src, same_size ? out : scratch, code);
    if (same_size) return {};
    converted = scratch;
  }
  cv::resize(converted, out, out.size(), 0, 0, cv::INTER_AREA);
  return {};
}

int64_t CaptureClock::capture_ns(double stamp_ms, int64_t arrival_ns) {
  if (!(stamp_ms > 0) || stamp_ms <= last_stamp_ms_) {  // no stamp, or one that went back
    if (stamp_ms > 0) last_stamp_ms_ = stamp_ms;
    return arrival_ns;
  }
  last_stamp_ms_ = stamp_ms;
  const int64_t stamp_ns = int64_t(stamp_ms * 1e6);
  const int64_t offset = arrival_ns - stamp_ns;
  if (!have_offset_ || offset < offset_ns_) offset_ns_ = offset;
  have_offset_ = true;
  return stamp_ns + offset_ns_;
}

void FrameMailbox::allocate(int rows, int cols, int type) {
  for (Slot& s : slots_) {
    s.image.create(rows, cols, type);
    s.image = 0;
    s.seq = 0;
  }
  back_ = 0, front_ = 1;
  middle_.store(2);
}

void FrameMailbox::publish() {
  const unsigned old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
  if (old & kFresh) overwritten_.fetch_add(1, std::memory_order_relaxed);
  back_ = old & ~kFresh;
  published_.fetch_add(1, std::memory_order_relaxed);
}

const FrameMailbox::Slot* FrameMailbox::take() {
  if (!(middle_.load(std::memory_order_acquire) & kFresh)) return nullptr;
  front_ = middle_.exchange(front_, std::memory_order_acq_rel) & ~kFresh;
  return &slots_[front_];
}

}  // namespace mca::vision
