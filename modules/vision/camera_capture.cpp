// The capture and watchdog threads of vision.Camera (camera_capture.h).
#include "vision/camera_capture.h"

#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstdio>

#include "mca/thread.h"
#include "mca/time.h"
#include "mca/say.h"

namespace mca::vision {
namespace {

enum Said { kSaidConnected, kSaidOpenFailed, kSaidLost, kSaidStalled, kSaidStuck, kSaidWaiting };
constexpr int kMaxAbandoned = 4;  // stuck capture threads before the watchdog stops replacing them

int64_t now_ns() { return monotonic_now().count(); }

std::string fourcc_text(double v) {
  const int c = int(v);
  if (c <= 0) return "?";
  std::string s;
  for (int i = 0; i < 4; ++i) s += char((c >> (8 * i)) & 0xFF);
  return s;
}

// Tries one control on an open capture: whether the backend has it (setting its own value back
// must succeed) and, if asked for, the wanted value.
void probe_control(cv::VideoCapture& cap, int prop, CaptureControl& c) {
  const double current = cap.get(prop);
  c.supported = cap.set(prop, current) ? 1 : -1;
  const double want = c.wanted.load();
  if (want >= 0) c.applied = c.supported > 0 && cap.set(prop, want) ? 1 : -1;
}

bool open_capture(CaptureState& s, cv::VideoCapture& cap) {
  const CaptureConfig& c = s.cfg;
  if (c.gstreamer) return cap.open(c.source, cv::CAP_GSTREAMER);
  const bool index = !c.source.empty() && c.source.size() <= 4 && c.source.find_first_not_of("0123456789") == std::string::npos;
  const bool ok = index ? cap.open(std::stoi(c.source), cv::CAP_V4L2) : cap.open(c.source, cv::CAP_V4L2);
  if (!ok) return false;
  if (c.fourcc.size() == 4) cap.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(c.fourcc[0], c.fourcc[1], c.fourcc[2], c.fourcc[3]));
  if (c.width > 0) cap.set(cv::CAP_PROP_FRAME_WIDTH, c.width);
  if (c.height > 0) cap.set(cv::CAP_PROP_FRAME_HEIGHT, c.height);
  if (c.fps > 0) cap.set(cv::CAP_PROP_FPS, c.fps);
  return true;
}

void report_connected(CaptureState& s, cv::VideoCapture& cap) {
  const CaptureConfig& c = s.cfg;
  s.granted_width = int(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  s.granted_height = int(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  s.granted_fps = cap.get(cv::CAP_PROP_FPS);
  probe_control(cap, cv::CAP_PROP_EXPOSURE, s.exposure);
  probe_control(cap, cv::CAP_PROP_GAIN, s.gain);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%dx%d at %.3g fps", s.granted_width.load(), s.granted_height.load(), s.granted_fps.load());
  std::string text = c.label + ": connected to " + (c.gstreamer ? "the pipeline" : c.source) + ", " + buf;
  if (!c.gstreamer) {
    text += " " + fourcc_text(cap.get(cv::CAP_PROP_FOURCC));
    std::snprintf(buf, sizeof buf, " (asked %dx%d at %.3g fps %s)", c.width, c.height, c.fps, c.fourcc.empty() ? "any" : c.fourcc.c_str());
    text += buf;
  }
  std::snprintf(buf, sizeof buf, "; board %dx%d", c.cols, c.rows);
  text += buf;
  for (const auto& [name, ctl] : {std::pair<const char*, CaptureControl*>{"exposure", &s.exposure}, {"gain", &s.gain}})
    if (ctl->applied.load() < 0) text += std::string("; ") + name + " refused: the backend has no such control";
  s.say(kSaidConnected, text);
}

// A new exposure or gain value asked for by the loop, applied between two reads.
void apply_control(cv::VideoCapture& cap, int prop, CaptureControl& c, uint64_t& seen) {
  const uint64_t r = c.request.load();
  if (r == seen) return;
  seen = r;
  const double want = c.wanted.load();
  if (want < 0) return;
  c.applied = c.supported > 0 && cap.set(prop, want) ? 1 : -1;
}

// Backs off after a failure; false when the thread should end.
bool back_off(CaptureState& s, uint64_t gen, int& backoff) {
  std::unique_lock<std::mutex> lk(s.m);
  s.cv.wait_for(lk, std::chrono::milliseconds(backoff), [&] { return !s.live(gen); });
  backoff = std::min(backoff * 2, s.cfg.max_backoff_ms);
  return s.live(gen);
}

// Reads frames until the stream fails or this thread is no longer the live one.
void read_frames(CaptureState& s, uint64_t gen, cv::VideoCapture& cap) {
  CaptureClock clock;
  cv::Mat raw, scratch, scratch2;
  uint64_t seen_exposure = s.exposure.request.load(), seen_gain = s.gain.request.load();
  while (s.live(gen)) {
    apply_control(cap, cv::CAP_PROP_EXPOSURE, s.exposure, seen_exposure);
    apply_control(cap, cv::CAP_PROP_GAIN, s.gain, seen_gain);
    s.set_phase(gen, CaptureState::kReading);
    const bool got = cap.read(raw);
    const int64_t arrival = now_ns();
    if (!s.live(gen)) return;
    if (!got || raw.empty()) {
      ++s.read_failures;
      s.say(kSaidLost, s.cfg.label + ": the stream ended or failed (end of stream, error or unplugged); reconnecting");
      return;
    }
    s.delivered = int(classify_frame(raw));
    std::lock_guard<std::mutex> writer(s.write_m);  // an abandoned thread that returns late never writes
    if (!s.live(gen)) return;
    FrameMailbox::Slot& slot = s.mailbox.write_slot();
    Status converted;
    try {
      converted = convert_frame(raw, slot.image, s.cfg.rgb, scratch, scratch2);
    } catch (const cv::Exception& e) {  // e.g. YUYV of an odd width
      converted = Status::error(std::string("a ") + to_string(classify_frame(raw)) + " frame: " + e.what());
    }
    if (!converted) {
      ++s.convert_failures;
      s.say(kSaidLost, s.cfg.label + ": cannot convert " + converted.message());
      continue;
    }
    slot.arrival_ns = arrival;
    slot.capture_ns = clock.capture_ns(cap.get(cv::CAP_PROP_POS_MSEC), arrival);
    slot.seq = ++s.next_seq;
    s.connected = 1;  // before the frame is visible
    s.mailbox.publish();
    ++s.frames;
  }
}

void capture_session(CaptureState& s, uint64_t gen) {
  int backoff = s.cfg.backoff_ms;
  while (s.live(gen)) {
    s.set_phase(gen, CaptureState::kOpening);
    cv::VideoCapture cap;
    const bool ok = open_capture(s, cap);
    if (!s.live(gen)) break;
    if (!ok || !cap.isOpened()) {
      ++s.open_failures;
      s.set_phase(gen, CaptureState::kIdle);
      s.say(kSaidOpenFailed, s.cfg.label + ": cannot open " + (s.cfg.gstreamer ? "the pipeline '" : "'") + s.cfg.source +
                                 "'; retrying with a backoff of up to " + std::to_string(s.cfg.max_backoff_ms) + " ms");
      if (!back_off(s, gen, backoff)) break;
      continue;
    }
    ++s.connects;
    report_connected(s, cap);
    backoff = s.cfg.backoff_ms;
    read_frames(s, gen, cap);
    if (s.generation.load() == gen) s.connected = 0;
    s.set_phase(gen, CaptureState::kIdle);
    cap.release();
    if (!back_off(s, gen, backoff)) break;
  }
}

void capture_main(std::shared_ptr<CaptureState> sp, uint64_t gen) {
  CaptureState& s = *sp;
  for (;;) {
    try {
      capture_session(s, gen);
      break;
    } catch (const std::exception& e) {  // a backend that throws: counted, said, and tried again
      ++s.read_failures;
      s.connected = 0;
      s.say(kSaidLost, s.cfg.label + ": the backend failed: " + e.what() + "; reconnecting");
      int backoff = s.cfg.max_backoff_ms;
      if (!back_off(s, gen, backoff)) break;
    }
  }
  if (s.generation.load() == gen) s.connected = 0;
  std::lock_guard<std::mutex> lk(s.m);
  --s.threads;
  s.cv.notify_all();
}

void spawn(const std::shared_ptr<CaptureState>& s, uint64_t gen) {
  ++s->threads;
  s->phase = CaptureState::kIdle;
  s->phase_since_ns = now_ns();
  start_named_thread("mca:camera", [s, gen] { capture_main(s, gen); }).detach();  // it ends by itself; the state outlives it
}

// Whether the live capture thread has been stuck in open() or read() for too long.
bool stuck(const CaptureState& s) {
  const int p = s.phase.load();
  const int64_t limit = int64_t(p == CaptureState::kOpening ? s.cfg.open_timeout_ms : s.cfg.read_timeout_ms) * 1000000;
  return p != CaptureState::kIdle && now_ns() - s.phase_since_ns.load() > limit;
}

void watchdog_main(std::shared_ptr<CaptureState> sp) {
  CaptureState& s = *sp;
  uint64_t gen = s.generation.load();
  spawn(sp, gen);
  std::unique_lock<std::mutex> lk(s.m);
  while (!s.stop) {
    s.cv.wait_for(lk, std::chrono::milliseconds(20));
    if (s.stop || !stuck(s)) continue;
    ++s.stalls;
    s.connected = 0;
    s.generation = ++gen;  // the stuck thread is abandoned: it ends when the backend lets it go
    lk.unlock();
    s.say(kSaidStalled, s.cfg.label + ": no frame for " + std::to_string(s.cfg.read_timeout_ms) +
                            " ms (the camera or pipeline stalled); reconnecting");
    lk.lock();
    if (s.threads >= kMaxAbandoned + 1) {
      lk.unlock();
      s.say(kSaidWaiting, s.cfg.label + ": " + std::to_string(kMaxAbandoned) +
                              " capture threads are stuck in the backend; waiting for one to end before reconnecting");
      lk.lock();
      s.cv.wait(lk, [&] { return s.stop || s.threads < kMaxAbandoned + 1; });
      if (s.stop) break;
    }
    spawn(sp, gen);
  }
}

}  // namespace

void CaptureState::set_phase(uint64_t gen, Phase p) {
  if (generation.load() != gen) return;
  phase_since_ns = now_ns();
  phase = p;
}

void CaptureState::say(int state, const std::string& text) {
  std::lock_guard<std::mutex> lk(m);
  if (state == said) return;
  said = state;
  say_line(text);
}

std::thread start_capture(const std::shared_ptr<CaptureState>& s) {
  s->stop = false;
  return start_named_thread("mca:cam-watch", [s] { watchdog_main(s); });
}

void stop_capture(const std::shared_ptr<CaptureState>& s, std::thread& watchdog) {
  {
    std::lock_guard<std::mutex> lk(s->m);
    s->stop = true;
    s->cv.notify_all();
  }
  if (watchdog.joinable()) watchdog.join();
  std::unique_lock<std::mutex> lk(s->m);
  const bool ended = s->cv.wait_for(lk, std::chrono::milliseconds(s->cfg.stop_timeout_ms), [&] { return s->threads == 0; });
  s->connected = 0;
  lk.unlock();
  if (!ended)
    s->say(kSaidStuck, s->cfg.label + ": stopped; a capture thread is still blocked in the backend and ends on its own");
}

}  // namespace mca::vision
