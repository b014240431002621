// vision.Overlay: PNGs like the paper's Fig. 5 - both images side by side with the object
// contour, grasp regions, the centre of mass, grasp points, their epipolar lines in the
// right image and the matched right points. The loop thread only draws into preallocated
// canvases; a writer thread of the module encodes and writes the files, so the loop never
// waits for the disk (a frame is skipped, and counted, while the writer is busy). Under
// the simulated clock the files are written synchronously, every selected frame.
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "mca/config.h"
#include "mca/output_files.h"
#include "mca/registry.h"
#include "vision/opencv_threads.h"
#include "mca/thread.h"
#include "vision/boards.h"

namespace fs = std::filesystem;

namespace mca::vision {

class Overlay : public Module {
 public:
  BlackboardReader<cv::Mat> left_image{this, "left_image"};
  BlackboardReader<cv::Mat> right_image{this, "right_image"};
  BlackboardReader<ObjectFeatures> left_features{this, "left_features"};
  BlackboardReader<ObjectFeatures> right_features{this, "right_features"};
  BlackboardReader<GraspList> grasps{this, "grasps"};
  BlackboardReader<StereoMatches> matches{this, "matches", "", false};
  Parameter<std::string> output_dir{this, "output_dir", "out/overlays", ParamInfo().describe("folder for the PNGs (created)")};
  Parameter<int> every_n{this, "every_n", 30, ParamInfo().min(0).describe("write every n-th matched frame; 0 = only the last").runtime()};
  Parameter<int> keep_files{this, "keep_files", 100,
                            ParamInfo().min(1).describe("the newest this many overlay_*.png stay in output_dir; older ones are removed")};
  Parameter<std::string> calibration{this, "calibration", "", ParamInfo().file().describe("for the epipolar lines; empty = none")};

  SoElement written{this, "written", "", 0, "PNG files written"};
  SoElement skipped{this, "skipped", "", 0, "frames skipped while writing"};
  SoElement write_failures{this, "write_failures", "", 0, "PNG files that could not be written (read-only or full folder)"};

  void configure() override {
    vision::run_opencv_on_calling_thread();
    dir_ = output_dir();
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec || !fs::is_directory(dir_)) throw ConfigError("cannot create the overlay folder '" + dir_ + "': " + ec.message());
    files_ = std::make_unique<OutputFiles>(dir_, "overlay_", size_t(keep_files()));
    if (!calibration().empty()) {
      rig_ = load_calibration(calibration(), calibration.base_dir());
      has_rig_ = true;
    }
  }
  void start() override {
    stop_ = false;
    writer_ = start_named_thread("mca:overlay", [this] { write_loop(); });
  }
  void sense() override {
    write_failures.set(double(failures_.load(std::memory_order_relaxed)));
    auto m = matches.read();
    auto g = grasps.read();
    uint64_t frame = m ? m->frame : (g ? g->frame : 0);
    if (!frame || frame == last_frame_) return;
    last_frame_ = frame;
    ++seen_;
    const int n = every_n();
    if (n == 0 || (seen_ - 1) % uint64_t(n) != 0) return;  // 0: only the last frame, at stop()
    if (simulated_clock()) {  // virtual time: write now, so that no frame depends on the disk's speed
      draw(canvas_[0], frame);
      if (write(canvas_[0], frame)) written.set(written() + 1);
      write_failures.set(double(failures_.load(std::memory_order_relaxed)));
      return;
    }
    if (pending_.load(std::memory_order_acquire) >= 0) {  // the writer is still busy
      skipped.set(skipped() + 1);
      return;
    }
    draw(canvas_[next_], frame);
    numbers_[next_] = frame;
    pending_.store(next_, std::memory_order_release);
    wake_.notify_one();
    next_ ^= 1;
    written.set(written() + 1);
  }
  void stop() override {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    wake_.notify_one();
    if (writer_.joinable()) writer_.join();
    // the last frame is always written, so that a short run leaves a picture
    if (last_frame_) {
      cv::Mat last;
      draw(last, last_frame_);
      if (!last.empty()) save(last, (fs::path(dir_) / "overlay_last.png").string());
    }
    write_failures.set(double(failures_.load(std::memory_order_relaxed)));
    if (files_) std::fprintf(stderr, "%s: %s\n", this->path().c_str(), files_->summary().c_str());
  }

 private:
  void write_loop() {
    for (;;) {
      int k = pending_.load(std::memory_order_acquire);
      if (k < 0) {
        std::unique_lock<std::mutex> l(m_);
        if (stop_) return;
        wake_.wait_for(l, std::chrono::milliseconds(50));
        continue;
      }
      write(canvas_[k], numbers_[k]);
      pending_.store(-1, std::memory_order_release);
    }
  }

  bool write(const cv::Mat& canvas, uint64_t frame) {
    if (canvas.empty()) return false;
    char name[64];
    std::snprintf(name, sizeof name, "overlay_%06llu.png", (unsigned long long)frame);
    return save(canvas, (fs::path(dir_) / name).string());
  }
  // Writes one PNG; a failure (read-only or full folder, a directory in the way) is counted
  // in write_failures and said once on stderr with the path.
  bool save(const cv::Mat& canvas, const std::string& path) {
    bool ok = false;
    std::string why;
    try {
      ok = cv::imwrite(path, canvas);
    } catch (const cv::Exception& e) {
      why = e.what();
    }
    if (ok) {
      if (files_) files_->wrote(path);
      return true;
    }
    failures_.fetch_add(1, std::memory_order_relaxed);
    if (!warned_.exchange(true))
      std::fprintf(stderr, "%s: cannot write the overlay '%s'%s%s (further failures are counted in write_failures)\n",
                   this->path().c_str(), path.c_str(), why.empty() ? "" : ": ", why.c_str());
    return false;
  }

  void draw(cv::Mat& canvas, uint64_t frame) {
    auto li = left_image.read();
    auto ri = right_image.read();
    if (!li || !ri) return;
    const int W = li->cols, H = li->rows;
    canvas.create(H, 2 * W, CV_8UC3);
    cv::Mat L = canvas(cv::Rect(0, 0, W, H)), R = canvas(cv::Rect(W, 0, W, H));
    if (li->channels() == 1) cv::cvtColor(*li, L, cv::COLOR_GRAY2BGR);
    else li->copyTo(L);
    if (ri->channels() == 1) cv::cvtColor(*ri, R, cv::COLOR_GRAY2BGR);
    else ri->copyTo(R);
    const int sh = 4;  // sub-pixel drawing: 4 fractional bits
    auto P = [&](cv::Point2d p) { return cv::Point(int(std::lround(p.x * (1 << sh))), int(std::lround(p.y * (1 << sh)))); };
    auto features = [&](cv::Mat& img, const ObjectFeatures& f) {
      if (!f.found) return;
      for (size_t i = 0; i < f.polygon.size(); ++i)
        cv::line(img, P(f.polygon[i]), P(f.polygon[(i + 1) % f.polygon.size()]), cv::Scalar(0, 200, 255), 1, cv::LINE_AA, sh);
      for (const auto& g : f.regions) {
        cv::line(img, P(g.p0), P(g.p1), cv::Scalar(0, 255, 0), 2, cv::LINE_AA, sh);
        cv::line(img, P(g.mid), P(g.mid + 8.0 * g.normal), cv::Scalar(0, 160, 0), 1, cv::LINE_AA, sh);
      }
      cv::drawMarker(img, cv::Point(int(f.com.x), int(f.com.y)), cv::Scalar(255, 0, 255), cv::MARKER_CROSS, 12, 2);
      cv::rectangle(img, f.bbox, cv::Scalar(255, 128, 0), 1);
    };
    if (auto lf = left_features.read()) features(L, *lf);
    if (auto rf = right_features.read()) features(R, *rf);
    auto g = grasps.read();
    if (g && !g->grasps.empty()) {
      const GraspCandidate& b = g->grasps.front();
      for (int i = 0; i < b.k; ++i) {
        cv::circle(L, P(b.points[i]), 5 << sh, cv::Scalar(0, 0, 255), 2, cv::LINE_AA, sh);
        if (b.k == 2 && i == 1) cv::line(L, P(b.points[0]), P(b.points[1]), cv::Scalar(0, 0, 255), 1, cv::LINE_AA, sh);
        if (b.k == 3) cv::line(L, P(b.points[i]), P(b.focus), cv::Scalar(0, 0, 255), 1, cv::LINE_AA, sh);
        if (has_rig_) {  // L_r = F G_l (eq. 11), in undistorted coordinates
          cv::Vec3d l = rig_.line_in_right(rig_.undistort_left(b.points[i]));
          cv::Point2d a(0, -l[2] / l[1]), c(W - 1, -(l[0] * (W - 1) + l[2]) / l[1]);
          if (std::abs(l[1]) > 1e-9 && std::abs(a.y) < 1e6 && std::abs(c.y) < 1e6) {  // finite and drawable
            cv::line(R, P(a), P(c), cv::Scalar(255, 255, 0), 1, cv::LINE_AA, sh);
          }
        }
      }
    }
    if (auto m = matches.read())
      for (const auto& p : m->points)
        cv::circle(R, P(p.right), 5 << sh, p.accepted ? cv::Scalar(0, 0, 255) : cv::Scalar(128, 128, 128), 2, cv::LINE_AA, sh);
    char text[64];
    std::snprintf(text, sizeof text, "frame %llu", (unsigned long long)frame);
    cv::putText(canvas, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }

  std::string dir_;
  std::unique_ptr<OutputFiles> files_;  // the newest keep_files overlays
  StereoRig rig_;
  bool has_rig_ = false;
  cv::Mat canvas_[2];
  uint64_t numbers_[2] = {0, 0};
  int next_ = 0;
  std::atomic<int> pending_{-1};
  std::thread writer_;
  std::mutex m_;
  std::condition_variable wake_;
  bool stop_ = false;
  uint64_t last_frame_ = 0, seen_ = 0;
  std::atomic<uint64_t> failures_{0};
  std::atomic<bool> warned_{false};
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::Overlay, "vision.Overlay",
                    "PNG overlays like the paper's Fig. 5: contour, regions, grasp points, epipolar lines")
