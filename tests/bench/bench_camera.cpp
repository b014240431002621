// Capture-to-board latency of vision.Camera against its floor from the same run: a bare
// cv::VideoCapture loop that reads the same GStreamer pipeline (tcpclientsrc ! rawvideoparse
// ! videoconvert ! appsink, as config/grasp_robot.yaml opens robot_sim's cameras) and copies
// each frame into a preallocated image. The frames come from a loopback stream
// (frame_stream.h) that writes the time each frame was sent into its pixels; a frame's
// latency is the time it is on the board (read by a module after the camera, in the same
// cycle) or, for the floor, copied after read(), minus that send time. Rounds alternate their
// order (paired_ratio.h). The module's latency includes its loop's wait for the next cycle
// (at most one period; --period-ms, 1 ms by default) and the mailbox between the capture
// thread and the loop.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "frame_stream.h"
#include "mca/config.h"
#include "mca/part.h"
#include "mca/registry.h"
#include "mca/stats.h"
#include "paired_ratio.h"

using namespace mca;

namespace {

constexpr int kWidth = 640, kHeight = 480, kFps = 30, kSkip = 5;  // the first frames of a connection are not counted

// Reads the camera's board in the cycle that put a frame there and records its latency.
class StampProbe : public Module {
 public:
  BlackboardReader<cv::Mat> image{this, "image", "the camera's board"};
  SoElement frames{this, "frames", "", 0, "frames seen"};
  LatencyHistogram latency;
  void sense() override {
    const uint64_t s = image.latest_sequence();
    if (s == seen_) return;
    seen_ = s;
    auto r = image.read();
    if (!r || r->empty()) return;
    const int64_t now = monotonic_now().count();
    if (++n_ > kSkip) latency.record(now - bench::FrameStream::stamp_of(r->ptr<uint8_t>()));
    frames.set(double(n_));
  }

 private:
  uint64_t seen_ = 0, n_ = 0;
};

}  // namespace

MCA_REGISTER_MODULE(StampProbe, "bench.StampProbe", "latency of the frames on an image board (bench_camera)");

namespace {

void bare_capture(const std::string& pipeline, double seconds, LatencyHistogram& h) {
  cv::VideoCapture cap(pipeline, cv::CAP_GSTREAMER);
  if (!cap.isOpened()) {
    std::fprintf(stderr, "bench_camera: the bare capture cannot open the pipeline\n");
    std::exit(1);
  }
  cv::Mat raw, board(kHeight, kWidth, CV_8UC1);
  const int64_t end = monotonic_now().count() + int64_t(seconds * 1e9);
  for (int n = 0; monotonic_now().count() < end;) {
    if (!cap.read(raw) || raw.empty()) {
      std::fprintf(stderr, "bench_camera: the bare capture's stream ended\n");
      std::exit(1);
    }
    raw.copyTo(board);
    const int64_t now = monotonic_now().count();
    if (++n > kSkip) h.record(now - bench::FrameStream::stamp_of(board.ptr<uint8_t>()));
  }
}

void camera_capture(const std::string& pipeline, int period_ms, double seconds, LatencyHistogram& h) {
  const std::string file = "/tmp/bench_camera_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(file) << "part: bench_camera\nloops:\n  vision: {period: " << period_ms
                      << "ms}\nblackboards:\n  cam: {type: image, width: " << kWidth << ", height: " << kHeight
                      << ", format: gray8}\ngroups:\n  vision:\n    loop: vision\n    modules:\n"
                      << "      cam: {type: vision.Camera, blackboards: {image: cam}, params: {kind: gstreamer, source: \"" << pipeline
                      << "\"}}\n      probe: {type: bench.StampProbe, blackboards: {image: cam}}\n";
  auto part = load_part(file);
  std::remove(file.c_str());
  part->start();
  part->run_for(std::chrono::duration_cast<Duration>(std::chrono::duration<double>(seconds)));
  part->stop();
  auto* probe = dynamic_cast<StampProbe*>(&part->get("vision.probe"));
  h.merge(probe->latency);
}

void row(const char* name, const LatencyHistogram& h) {
  std::printf("%-34s %8llu %10.2f %10.2f %10.2f\n", name, (unsigned long long)h.count(), h.quantile(0.5) / 1e6, h.quantile(0.99) / 1e6,
              double(h.max()) / 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7, period_ms = 1;
  double seconds = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) rounds = std::atoi(argv[++i]);
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) seconds = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--period-ms") == 0 && i + 1 < argc) period_ms = std::atoi(argv[++i]);
    else {
      std::printf("Usage: bench_camera [--rounds N (7)] [--seconds S per side and round (3)] [--period-ms P (1)]\n"
                  "Capture-to-board latency of vision.Camera (its loop at period P) against a bare cv::VideoCapture loop\n"
                  "on the same GStreamer pipeline: %dx%d gray8 at %d fps from a loopback TCP stream.\n",
                  kWidth, kHeight, kFps);
      return std::strcmp(argv[i], "--help") == 0 ? 0 : 2;
    }
  }
  if (rounds < 1 || seconds <= 0 || period_ms < 1) return std::fprintf(stderr, "bench_camera: bad arguments (see --help)\n"), 2;
  bench::FrameStream stream(kWidth, kHeight, kFps);
  std::printf("%dx%d gray8 at %d fps over loopback TCP, %s\nvision.Camera on a %d ms loop; %d rounds of %.1f s per side\n", kWidth,
              kHeight, kFps, stream.pipeline().c_str(), period_ms, rounds, seconds);
  LatencyHistogram bare, camera;
  bench::PairedLine p50("capture-to-board p50, vision.Camera / bare", "ms", std::nullopt);
  bench::PairedLine p99("capture-to-board p99, vision.Camera / bare", "ms", std::nullopt);
  bench::PairedLine d50("capture-to-board p50, vision.Camera - bare", "ms", std::nullopt, bench::PairedLine::Compare::kDifference);
  for (int r = 0; r < rounds; ++r) {
    std::fprintf(stderr, "round %d/%d\n", r + 1, rounds);
    LatencyHistogram b, c;
    if (r % 2 == 0) bare_capture(stream.pipeline(), seconds, b), camera_capture(stream.pipeline(), period_ms, seconds, c);
    else camera_capture(stream.pipeline(), period_ms, seconds, c), bare_capture(stream.pipeline(), seconds, b);
    if (b.count() == 0 || c.count() == 0) return std::fprintf(stderr, "bench_camera: round %d saw no frames\n", r + 1), 1;
    bare.merge(b), camera.merge(c);
    p50.add(c.quantile(0.5) / 1e6, b.quantile(0.5) / 1e6);
    p99.add(c.quantile(0.99) / 1e6, b.quantile(0.99) / 1e6);
    d50.add(c.quantile(0.5) / 1e6, b.quantile(0.5) / 1e6);
  }
  std::printf("%-34s %8s %10s %10s %10s\n", "all rounds", "frames", "p50 ms", "p99 ms", "max ms");
  row("bare cv::VideoCapture + copy", bare);
  row("vision.Camera, on the board", camera);
  bench::print_paired({p50, p99});
  bench::print_paired({d50}, "diff");
  return 0;
}
