// vision.Camera: frames of a V4L2 camera or a GStreamer pipeline ending in appsink (OpenCV
// videoio) onto an image board of the configured size and format (gray8, bgr8 or rgb8;
// YUYV, JPEG, BGRA or another size converted). The capture runs on threads of its own
// (camera_capture.h); sense() takes the newest complete frame from a preallocated mailbox,
// copies it into the board stamped with its capture time, and publishes its sequence number,
// capture time and age, the frames dropped between cycles, late frames and capture errors.
// `valid` is 0 whenever the camera is not delivering (not open, ended, failed, stalled, or
// its newest frame older than max_age_ms); the capture reconnects with a bounded backoff and
// says each change of state once on stderr. stop() never hangs on a stuck backend.
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include <cstdlib>
#include <ostream>

#include "mca/registry.h"
#include "vision/camera_capture.h"
#include "vision/image_board.h"

namespace mca::vision {
namespace {

// A device control that the backend may not have: a runtime value is refused, with the
// reason, once the open camera has shown that its backend does not support it.
class ControlParameter : public Parameter<double> {
 public:
  ControlParameter(Module* m, std::string name, const std::shared_ptr<CaptureState>* state, CaptureControl CaptureState::*which,
                   ParamInfo info)
      : Parameter<double>(m, std::move(name), -1.0, std::move(info)), state_(state), which_(which) {}
  Result<ParamValue> parse(const std::string& text) const override {
    Result<ParamValue> r = Parameter<double>::parse(text);
    if (!r || r->d < 0 || !*state_) return r;
    const CaptureState& s = **state_;
    if ((s.*which_).supported.load() >= 0) return r;
    return Status::error(
        "the camera's backend has no " + name() + " control (OpenCV's " +
        (s.cfg.gstreamer ? std::string("GStreamer backend sets no device properties; set it on the pipeline's source element, "
                                       "e.g. v4l2src extra-controls=\"c,exposure_absolute=100\"")
                         : std::string("V4L2 backend was refused by the driver; see v4l2-ctl --list-ctrls")) +
        ")");
  }

 private:
  const std::shared_ptr<CaptureState>* state_;
  CaptureControl CaptureState::*which_;
};

bool ends_in_appsink(const std::string& pipeline) {
  const size_t bang = pipeline.rfind('!');
  std::string last = pipeline.substr(bang == std::string::npos ? 0 : bang + 1);
  last.erase(0, last.find_first_not_of(" \t\n"));
  return last.rfind("appsink", 0) == 0;
}

}  // namespace

class Camera : public Module {
 public:
  enum class Kind { kAuto, kV4l2, kGstreamer };

  BlackboardWriter<cv::Mat> image{this, "image", "the newest camera frame, stamped with its capture time"};
  Parameter<std::string> source{this, "source", "", ParamInfo().describe(
      "a V4L2 device ('/dev/video0', 'v4l2:/dev/video0', '0') or a GStreamer pipeline ending in appsink")};
  EnumParameter<Kind> kind{this, "kind", Kind::kAuto, {{"auto", Kind::kAuto}, {"v4l2", Kind::kV4l2}, {"gstreamer", Kind::kGstreamer}},
                           ParamInfo().describe("auto: a pipeline if `source` names appsink, else a device")};
  Parameter<int> width{this, "width", 0, ParamInfo().range(0, 16384).unit("px").describe("asked of a V4L2 device; 0: the board's")};
  Parameter<int> height{this, "height", 0, ParamInfo().range(0, 16384).unit("px").describe("asked of a V4L2 device; 0: the board's")};
  Parameter<double> fps{this, "fps", 30, ParamInfo().range(0, 1000).unit("Hz").describe("asked of a V4L2 device; 0: the driver's")};
  Parameter<std::string> fourcc{this, "fourcc", "", ParamInfo().describe("pixel format asked of a V4L2 device (MJPG, YUYV, GREY); '': the driver's")};
  ControlParameter exposure{this, "exposure", &state_, &CaptureState::exposure,
                            ParamInfo().min(-1).runtime().describe("CAP_PROP_EXPOSURE (backend units); -1: leave as the camera has it")};
  ControlParameter gain{this, "gain", &state_, &CaptureState::gain,
                        ParamInfo().min(-1).runtime().describe("CAP_PROP_GAIN (backend units); -1: leave as the camera has it")};
  Parameter<double> max_age_ms{this, "max_age_ms", 100, ParamInfo().range(1, 600000).unit("ms").runtime().describe(
      "a newest frame older than this is not valid; a frame this old when taken counts as late")};
  Parameter<int> open_timeout_ms{this, "open_timeout_ms", 5000, ParamInfo().range(10, 600000).unit("ms").describe("an open that takes longer is abandoned")};
  Parameter<int> read_timeout_ms{this, "read_timeout_ms", 2000, ParamInfo().range(10, 600000).unit("ms").describe("no frame for this long: stalled, reconnect")};
  Parameter<int> backoff_ms{this, "backoff_ms", 100, ParamInfo().range(1, 60000).unit("ms").describe("first reconnect delay (doubles)")};
  Parameter<int> max_backoff_ms{this, "max_backoff_ms", 2000, ParamInfo().range(1, 600000).unit("ms")};
  Parameter<int> stop_timeout_ms{this, "stop_timeout_ms", 500, ParamInfo().range(0, 60000).unit("ms").describe(
      "how long stop() waits for a capture thread stuck in the backend before leaving it to end on its own")};

  SoElement valid{this, "valid", "", 0, "1 while frames arrive and the newest is at most max_age_ms old"};
  SoElement connected{this, "connected", "", 0, "1 while the camera is open and delivering"};
  SoElement seq{this, "seq", "", 0, "sequence number of the frame on the board (1, 2, ...; gaps: dropped frames)"};
  SoElement capture_time{this, "capture_time", "s", 0, "capture time of the frame on the board, on the loop's clock"};
  SoElement age_ms{this, "age_ms", "ms", -1, "age of the newest frame; -1 before the first"};
  SoElement frames{this, "frames", "", 0, "frames put on the board"};
  SoElement dropped{this, "dropped", "", 0, "frames captured but replaced by newer ones between two cycles"};
  SoElement late{this, "late", "", 0, "frames older than max_age_ms when taken"};
  SoElement errors{this, "errors", "", 0, "capture errors: failed opens, reads (end of stream, errors) and conversions"};
  SoElement stalls{this, "stalls", "", 0, "times no frame came for read_timeout_ms (or an open hung)"};
  SoElement reconnects{this, "reconnects", "", 0, "connections made after the first"};
  SoElement granted_width{this, "granted_width", "px", 0, "what the camera delivers"};
  SoElement granted_height{this, "granted_height", "px", 0};
  SoElement granted_fps{this, "granted_fps", "Hz", 0};
  SoElement exposure_applied{this, "exposure_applied", "", 0, "1 applied, 0 not asked, -1 refused by the backend"};
  SoElement gain_applied{this, "gain_applied", "", 0, "1 applied, 0 not asked, -1 refused by the backend"};

  ~Camera() override { halt(); }

  void configure() override;
  void start() override {
    last_seq_ = 0, have_frame_ = false, have_offset_ = false, taken_ = 0, dropped_ = 0, late_ = 0;
    watchdog_ = start_capture(state_);
  }
  void stop() override { halt(); }
  bool needs_real_time_io() const override { return true; }
  void health(std::ostream& os) const override;
  void sense() override;

 private:
  void halt() {
    if (state_ && watchdog_.joinable()) stop_capture(state_, watchdog_);
  }
  void pass_control(const ControlParameter& p, CaptureControl& c, uint64_t& seen) {
    if (p.version() == seen) return;
    seen = p.version();
    c.wanted = p();
    ++c.request;
  }

  std::shared_ptr<CaptureState> state_;
  std::thread watchdog_;
  uint64_t last_seq_ = 0, seen_exposure_ = 0, seen_gain_ = 0;
  int64_t last_capture_ns_ = 0, sim_offset_ = 0;
  bool have_frame_ = false, have_offset_ = false;
  std::atomic<uint64_t> taken_{0}, dropped_{0}, late_{0}, invalid_spells_{0};  // the loop writes, health() reads
};

void Camera::configure() {
  halt();
  const std::string src = source();
  if (src.empty()) throw ConfigError("parameter 'source' is empty; give a V4L2 device (/dev/video0) or a GStreamer pipeline ending in appsink");
  Kind k = kind();
  if (k == Kind::kAuto) k = src.find("appsink") != std::string::npos ? Kind::kGstreamer : Kind::kV4l2;
  int rows = 0, cols = 0, type = 0;
  image.for_each_buffer([&](cv::Mat& m) { rows = m.rows, cols = m.cols, type = m.type(); });
  if (type != CV_8UC1 && type != CV_8UC3)
    throw ConfigError("vision.Camera writes gray8, bgr8 or rgb8 image boards; board '" + image.board()->name() + "' has another format");
  auto s = std::make_shared<CaptureState>();
  CaptureConfig& c = s->cfg;
  c.label = "camera '" + path() + "'";
  c.gstreamer = k == Kind::kGstreamer;
  c.source = !c.gstreamer && src.rfind("v4l2:", 0) == 0 ? src.substr(5) : src;
  if (c.gstreamer && !ends_in_appsink(src))
    throw ConfigError("the GStreamer pipeline '" + src + "' does not end in appsink (e.g. '... ! videoconvert ! appsink')");
  if (c.gstreamer && !cv::videoio_registry::hasBackend(cv::CAP_GSTREAMER))
    throw ConfigError("this OpenCV has no GStreamer backend (cv::getBuildInformation() lists the Video I/O backends)");
  if (!c.gstreamer && !cv::videoio_registry::hasBackend(cv::CAP_V4L2))
    throw ConfigError("this OpenCV has no V4L2 backend");
  const std::string fcc = fourcc();
  if (!fcc.empty() && fcc.size() != 4) throw ConfigError("fourcc '" + fcc + "' is not four characters (e.g. MJPG, YUYV, GREY)");
  c.width = width() ? width() : cols;
  c.height = height() ? height() : rows;
  c.fps = fps();
  c.fourcc = fcc;
  c.rgb = image_board_is_rgb(*image.board());
  c.rows = rows, c.cols = cols, c.type = type;
  c.open_timeout_ms = open_timeout_ms(), c.read_timeout_ms = read_timeout_ms();
  c.backoff_ms = backoff_ms(), c.max_backoff_ms = std::max(backoff_ms(), max_backoff_ms());
  c.stop_timeout_ms = stop_timeout_ms();
  s->mailbox.allocate(rows, cols, type);
  s->exposure.wanted = exposure();
  s->gain.wanted = gain();
  seen_exposure_ = exposure.version(), seen_gain_ = gain.version();
  state_ = s;
  // OpenCV's GStreamer backend warns about every property it cannot query; the module says
  // what matters itself (OPENCV_LOG_LEVEL still decides when it is set)
  if (!std::getenv("OPENCV_LOG_LEVEL")) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
}

void Camera::sense() {
  CaptureState& s = *state_;
  pass_control(exposure, s.exposure, seen_exposure_);
  pass_control(gain, s.gain, seen_gain_);
  const int64_t t = monotonic_now().count();
  if (const FrameMailbox::Slot* f = s.mailbox.take()) {
    f->image.copyTo(image.begin_write());  // same size and type: no allocation
    const int64_t age = t - f->capture_ns;
    // the capture time on the loop's clock: the steady clock's, or under the simulated clock
    // shifted once so that the first frame's lands on the cycle that takes it (the stamps keep
    // their real spacing, so two cameras' stamps stay comparable)
    if (simulated_clock() && !have_offset_) sim_offset_ = f->capture_ns + age - now().count(), have_offset_ = true;
    const int64_t stamp = f->capture_ns - (simulated_clock() ? sim_offset_ : 0);
    image.commit(TimePoint(stamp));
    if (last_seq_ && f->seq > last_seq_ + 1) dropped_.store(dropped_.load() + (f->seq - last_seq_ - 1));
    if (age > int64_t(max_age_ms() * 1e6)) late_.store(late_.load() + 1);
    taken_.store(taken_.load() + 1);
    last_seq_ = f->seq;
    last_capture_ns_ = f->capture_ns;
    have_frame_ = true;
    seq.set(double(f->seq));
    capture_time.set(double(stamp) * 1e-9);
  }
  const double age = have_frame_ ? double(t - last_capture_ns_) * 1e-6 : -1;
  const bool on = s.connected.load() != 0;
  const bool ok = on && have_frame_ && age <= max_age_ms();
  if (!ok && valid() != 0) invalid_spells_.store(invalid_spells_.load() + 1);
  valid.set(ok);
  connected.set(on);
  age_ms.set(age);
  frames.set(double(taken_.load()));
  dropped.set(double(dropped_.load()));
  late.set(double(late_.load()));
  errors.set(double(s.open_failures.load() + s.read_failures.load() + s.convert_failures.load()));
  stalls.set(double(s.stalls.load()));
  const uint64_t connects = s.connects.load();
  reconnects.set(connects > 1 ? double(connects - 1) : 0.0);
  granted_width.set(s.granted_width.load());
  granted_height.set(s.granted_height.load());
  granted_fps.set(s.granted_fps.load());
  exposure_applied.set(s.exposure.applied.load());
  gain_applied.set(s.gain.applied.load());
}

void Camera::health(std::ostream& os) const {
  if (!state_) return;
  const CaptureState& s = *state_;
  const uint64_t connects = s.connects.load();
  os << "frames " << taken_.load() << " (captured " << s.frames.load() << "), dropped " << dropped_.load() << ", late "
     << late_.load() << ", errors " << s.open_failures.load() + s.read_failures.load() + s.convert_failures.load() << " (open "
     << s.open_failures.load() << ", read " << s.read_failures.load() << ", convert " << s.convert_failures.load()
     << "), stalls " << s.stalls.load() << ", reconnects " << (connects > 1 ? connects - 1 : 0) << ", invalid spells "
     << invalid_spells_.load();
}

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::Camera, "vision.Camera",
                    "frames of a V4L2 camera or a GStreamer pipeline onto an image board, captured on a thread of its own")
