// `mca calibrate --capture LEFT RIGHT` (calibrate_capture.h): two vision capture threads, a
// pairing of their newest frames by capture time, and the tests a pair passes to be kept.
#include "calibrate_capture.h"

#include <pthread.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio/registry.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "mca/part.h"
#include "mca/time.h"
#include "stereo_options.h"
#include "vision/camera_capture.h"

namespace po = boost::program_options;

namespace mca::tool {
namespace {

// SIGINT, SIGTERM and SIGHUP are blocked in every thread while it lives (mca blocks them from
// the start already, as every part does), so they wait to be taken by interrupted().
class InterruptGuard {
 public:
  InterruptGuard() : set_(Part::stop_signals()) { pthread_sigmask(SIG_BLOCK, &set_, &old_); }
  ~InterruptGuard() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  // Whether a stop signal arrived (taken; it stays true).
  bool interrupted() {
    timespec zero{0, 0};
    if (!got_ && sigtimedwait(&set_, nullptr, &zero) > 0) got_ = true;
    return got_;
  }

 private:
  sigset_t set_, old_;
  bool got_ = false;
};

// The clock of the frames' capture times.
int64_t now_ns() { return monotonic_now().count(); }

bool ends_in_appsink(const std::string& pipeline) {
  const size_t bang = pipeline.rfind('!');
  std::string last = pipeline.substr(bang == std::string::npos ? 0 : bang + 1);
  last.erase(0, last.find_first_not_of(" \t\n"));
  return last.rfind("appsink", 0) == 0;
}

// One camera: its capture threads (those of vision.Camera) and its newest frame not yet paired.
struct Stream {
  std::shared_ptr<vision::CaptureState> state = std::make_shared<vision::CaptureState>();
  std::thread watchdog;
  cv::Mat image;
  int64_t capture_ns = 0;
  bool have = false;
  uint64_t frames = 0;

  Stream(const std::string& side, const std::string& source, cv::Size size, double fps) {
    vision::CaptureConfig& c = state->cfg;
    c.label = side + " camera";
    c.gstreamer = source.find("appsink") != std::string::npos;
    c.source = !c.gstreamer && source.rfind("v4l2:", 0) == 0 ? source.substr(5) : source;
    if (c.gstreamer && !ends_in_appsink(source))
      throw std::runtime_error("the " + side + " pipeline '" + source + "' does not end in appsink (e.g. '... ! videoconvert ! appsink')");
    if (!cv::videoio_registry::hasBackend(c.gstreamer ? cv::CAP_GSTREAMER : cv::CAP_V4L2))
      throw std::runtime_error(std::string("this OpenCV has no ") + (c.gstreamer ? "GStreamer" : "V4L2") + " backend");
    c.width = size.width, c.height = size.height, c.fps = fps;
    c.rows = size.height, c.cols = size.width, c.type = CV_8UC1;
    state->mailbox.allocate(c.rows, c.cols, c.type);
  }
  void start() { watchdog = vision::start_capture(state); }
  void stop() {
    if (watchdog.joinable()) vision::stop_capture(state, watchdog);
  }
  ~Stream() { stop(); }
  void take() {
    if (const vision::FrameMailbox::Slot* f = state->mailbox.take()) {
      f->image.copyTo(image);
      capture_ns = f->capture_ns;
      have = true;
      ++frames;
    }
  }
};

enum Reject { kNoCorners, kOneImage, kTooSimilar, kBlurred, kUnpaired, kRejectKinds };
const char* const kRejectNames[kRejectKinds] = {"no corners", "corners in one image only", "too similar to a kept view", "blurred",
                                                "unpaired (capture times too far apart)"};

// Mean distance of corresponding corners; a board seen turned by 180 degrees lists its
// corners the other way round, so the smaller of both orders.
double corner_move(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  double fwd = 0, rev = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    fwd += cv::norm(a[i] - b[i]);
    rev += cv::norm(a[i] - b[b.size() - 1 - i]);
  }
  return std::min(fwd, rev) / double(std::max<size_t>(a.size(), 1));
}

// The views kept so far, how much of each image their boards cover, and the rejects.
class Collector {
 public:
  Collector(const CaptureOptions& o, cv::Size size, cv::Size board, double square, std::string board_text, BoardViews& v)
      : o_(o), board_(board), corners3_(board_corners(board, square)), board_text_(std::move(board_text)), v_(v) {
    v_.size = size;
    for (auto& m : cover_) m = cv::Mat1b::zeros((size.height + kCell - 1) / kCell, (size.width + kCell - 1) / kCell);
  }
  void consider(const cv::Mat& left, const cv::Mat& right, double skew_ms);  // skew: right minus left capture time
  void reject(Reject r, const std::string& detail = "");
  int kept() const { return int(v_.left.size()); }
  int rejected(Reject r) const { return rejects_[r]; }
  double coverage(int side) const { return 100.0 * cv::countNonZero(cover_[side]) / double(cover_[side].total()); }
  std::string summary() const;

 private:
  static constexpr int kCell = 8;  // px per cell of the coverage masks
  void cover(int side, const std::vector<cv::Point2f>& c);
  const CaptureOptions& o_;
  cv::Size board_;
  std::vector<cv::Point3f> corners3_;
  std::string board_text_;
  BoardViews& v_;
  cv::Mat1b cover_[2];
  int rejects_[kRejectKinds] = {};
};

void Collector::reject(Reject r, const std::string& detail) {
  ++v_.rejected;
  if (rejects_[r]++ == 0)  // the first of each kind with what to do about it; the others are counted
    std::cerr << "  first reject: " << kRejectNames[r] << (detail.empty() ? "" : " (" + detail + ")") << "\n";
}

void Collector::consider(const cv::Mat& left, const cv::Mat& right, double skew_ms) {
  std::vector<cv::Point2f> c[2];
  const bool found[2] = {find_corners(left, board_, c[0], true), find_corners(right, board_, c[1], true)};
  if (!found[0] && !found[1])
    return reject(kNoCorners, "no " + board_text_ + " chessboard in either image; --board counts inner corners");
  if (!found[0] || !found[1])
    return reject(kOneImage, std::string("only the ") + (found[0] ? "left" : "right") + " image shows the whole board");
  for (int s = 0; s < 2; ++s) {
    const double blur = cv::estimateChessboardSharpness(s ? right : left, board_, c[s])[0];
    if (blur > o_.max_blur_px) {
      std::ostringstream d;
      d << (s ? "right" : "left") << " edges " << blur << " px wide, --max-blur " << o_.max_blur_px;
      return reject(kBlurred, d.str());
    }
  }
  for (size_t k = 0; k < v_.left.size(); ++k) {
    const double move = std::max(corner_move(c[0], v_.left[k]), corner_move(c[1], v_.right[k]));
    if (move < o_.min_move_px) {
      std::ostringstream d;
      d << "corners moved " << move << " px from view " << k + 1 << ", --min-move " << o_.min_move_px << "; move or tilt the board";
      return reject(kTooSimilar, d.str());
    }
  }
  v_.left.push_back(c[0]);
  v_.right.push_back(c[1]);
  v_.object.push_back(corners3_);
  cover(0, c[0]);
  cover(1, c[1]);
  char buf[160];
  std::snprintf(buf, sizeof buf, "view %d/%d kept (skew %.1f ms); covered: left %.0f %%, right %.0f %% of the image\n", kept(),
                o_.views, skew_ms, coverage(0), coverage(1));
  std::cerr << buf;
}

// Fills the board's outline (its four outer corners) into the side's coverage mask.
void Collector::cover(int side, const std::vector<cv::Point2f>& c) {
  const int w = board_.width, h = board_.height;
  const cv::Point2f outer[4] = {c[0], c[size_t(w - 1)], c[size_t(w * h - 1)], c[size_t(w * (h - 1))]};
  std::vector<cv::Point> poly;
  for (const auto& p : outer) poly.emplace_back(int(p.x / kCell), int(p.y / kCell));
  cv::fillConvexPoly(cover_[side], poly, 255);
}

std::string Collector::summary() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d/%d views kept; covered: left %.0f %%, right %.0f %%", kept(), o_.views, coverage(0), coverage(1));
  std::string s = buf;
  std::string r;
  for (int k = 0; k < kRejectKinds; ++k)
    if (rejects_[k]) r += (r.empty() ? "" : ", ") + std::string(kRejectNames[k]) + " " + std::to_string(rejects_[k]);
  return s + "; rejected: " + (r.empty() ? "none" : r);
}

}  // namespace

namespace {

// Half a frame period of the slower camera, from what the cameras granted (30 fps if neither says).
double default_skew_ms(const Stream& l, const Stream& r) {
  double fps = 0;
  for (const Stream* s : {&l, &r}) {
    const double f = s->state->cfg.fps > 0 ? s->state->cfg.fps : s->state->granted_fps.load();
    if (f > 0 && f < 1000 && (fps == 0 || f < fps)) fps = f;
  }
  return 500.0 / (fps > 0 ? fps : 30.0);
}

// Why nothing (or too little) came of the time spent, for the timeout's message.
std::string timeout_hint(const Stream& l, const Stream& r, const Collector& c, const std::string& board_text) {
  for (const Stream* s : {&l, &r})
    if (s->frames == 0) return "no frame from the " + s->state->cfg.label + " (its messages above say why)";
  if (c.kept() == 0 && c.rejected(kNoCorners) > 0 && c.rejected(kOneImage) == 0)
    return "no " + board_text + " chessboard was seen; hold it in view of both cameras (--board counts inner corners)";
  if (c.rejected(kUnpaired) > 0 && c.rejected(kNoCorners) + c.rejected(kOneImage) + c.rejected(kTooSimilar) == 0)
    return "the cameras' frames are never close enough in time; raise --max-skew";
  return "show the board in more places and poses, or raise --timeout";
}

}  // namespace

void add_capture_options(po::options_description& opts, CaptureOptions& o) {
  opts.add_options()("capture", po::value(&o.sources)->multitoken(),
                     "LEFT RIGHT: collect the views from two live cameras (V4L2 devices such as /dev/video0, or GStreamer "
                     "pipelines ending in appsink) instead of image files")(
      "size", po::value(&o.size_text), "with --capture: the image size, WxH (default 640x480: that of the part's image boards; "
                                       "other frames are resized, as vision.Camera does)")(
      "fps", po::value(&o.fps), "with --capture: frame rate asked of a V4L2 device (default: the driver's)")(
      "views", po::value(&o.views), "with --capture: views to collect (default 20, at least 3)")(
      "timeout", po::value(&o.timeout_s), "with --capture: give up after this many seconds (default 120; exit code 3)")(
      "max-skew", po::value(&o.max_skew_ms),
      "with --capture: largest difference of the capture times of a pair, ms (default half a frame period)")(
      "min-move", po::value(&o.min_move_px),
      "with --capture: a view whose corners moved less than this (px, mean) from a kept view is too similar (default 10)")(
      "max-blur", po::value(&o.max_blur_px), "with --capture: a board whose edges are wider than this (px) is blurred (default 5)");
}

bool check_capture_options(const char* cmd, CaptureOptions& o, cv::Size& size) {
  if (o.sources.size() != 2) {
    std::cerr << cmd << ": --capture takes two sources, LEFT RIGHT (got " << o.sources.size() << ")\n";
    return false;
  }
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(o.size_text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 16 || h < 16 || w > 16384 || h > 16384) {
    std::cerr << cmd << ": --size must look like 640x480 (16 to 16384 a side), got '" << o.size_text << "'\n";
    return false;
  }
  size = cv::Size(w, h);
  if (o.views < 3 || o.views > 1000) {
    std::cerr << cmd << ": --views must be 3 to 1000, got " << o.views << "\n";
    return false;
  }
  return check_option(cmd, "fps", o.fps, 0, 1000) && check_option(cmd, "timeout", o.timeout_s, 0.1, 86400) &&
         check_option(cmd, "max-skew", o.max_skew_ms, -1, 1e5) && check_option(cmd, "min-move", o.min_move_px, 0, 1e5) &&
         check_option(cmd, "max-blur", o.max_blur_px, 0.1, 1e5);
}

int capture_views(const CaptureOptions& o, cv::Size size, cv::Size board, double square, const std::string& board_text,
                  BoardViews& views) {
  InterruptGuard guard;
  // OpenCV's GStreamer backend warns about every property it cannot query; the capture says
  // what matters itself (OPENCV_LOG_LEVEL still decides when it is set)
  if (!std::getenv("OPENCV_LOG_LEVEL")) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  Stream left("left", o.sources[0], size, o.fps), right("right", o.sources[1], size, o.fps);
  Collector col(o, size, board, square, board_text, views);
  std::cerr << "collecting " << o.views << " views of a " << board_text << " chessboard from both cameras at " << size.width << "x"
            << size.height << " (timeout " << o.timeout_s << " s; Ctrl-C stops)\n";
  left.start();
  right.start();
  const int64_t start = now_ns(), deadline = start + int64_t(o.timeout_s * 1e9);
  int64_t last_status = start;
  std::string said;
  double skew_ms = o.max_skew_ms;
  auto status = [&](bool force) {
    const std::string s = col.summary();
    if (s != said && (force || now_ns() - last_status > 2000000000)) std::cerr << "  " << s << "\n", said = s, last_status = now_ns();
  };
  while (col.kept() < o.views) {
    const double elapsed = double(now_ns() - start) * 1e-9;
    if (guard.interrupted() || now_ns() > deadline) {
      left.stop(), right.stop();
      status(true);
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s after %.1f s with %d of %d views (frames: left %llu, right %llu); nothing written",
                    guard.interrupted() ? "interrupted" : "timed out", elapsed, col.kept(), o.views,
                    (unsigned long long)left.frames, (unsigned long long)right.frames);
      std::cerr << "mca calibrate: " << buf << "\n";
      if (guard.interrupted()) return kExitInterrupted;
      std::cerr << "  " << timeout_hint(left, right, col, board_text) << "\n";
      return kExitTimedOut;
    }
    left.take();
    right.take();
    status(false);
    if (!left.have || !right.have) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the capture threads have no signal to wait for
      continue;
    }
    if (skew_ms < 0) {
      skew_ms = default_skew_ms(left, right);
      std::cerr << "  pairing frames whose capture times differ by at most " << skew_ms << " ms\n";
    }
    const int64_t dt = right.capture_ns - left.capture_ns;
    if (double(std::abs(dt)) > skew_ms * 1e6) {
      col.reject(kUnpaired, "the " + std::string(dt > 0 ? "left" : "right") + " frame is " + std::to_string(std::abs(dt) / 1000000) +
                                " ms older; --max-skew " + std::to_string(int(skew_ms)) + " ms");
      (dt > 0 ? left : right).have = false;  // the older one waits no longer
      continue;
    }
    col.consider(left.image, right.image, double(dt) * 1e-6);
    left.have = right.have = false;
  }
  left.stop(), right.stop();
  status(true);
  std::cerr << "collected " << col.kept() << " views in " << double(now_ns() - start) * 1e-9 << " s\n";
  return 0;
}

}  // namespace mca::tool
