// vision.StereoPair: the pairing rule between two cameras. It reads the image boards of a left
// and a right vision.Camera (each version stamped with its capture time), keeps the last
// `history` frames of each side, and publishes a left and a right frame only as a pair whose
// capture times differ by at most max_skew_ms (default half a frame period at `fps`), the
// newest such pair that is newer than the last one on both sides. Frames that were passed over
// or fell out of the history without a partner are counted as unpaired. The modules after it
// (features, planner, matcher) read its two output boards, so they see only pairs: both
// boards get one version per pair, with the same sequence number.
#include <opencv2/core.hpp>

#include <atomic>
#include <cmath>
#include <ostream>
#include <vector>

#include "mca/registry.h"

namespace mca::vision {

class StereoPair : public Module {
 public:
  BlackboardReader<cv::Mat> left_in{this, "left_in", "the left camera's board"};
  BlackboardReader<cv::Mat> right_in{this, "right_in", "the right camera's board"};
  BlackboardWriter<cv::Mat> left{this, "left", "the left frame of the newest pair"};
  BlackboardWriter<cv::Mat> right{this, "right", "the right frame of the newest pair"};

  Parameter<double> fps{this, "fps", 30, ParamInfo().range(0.01, 1000).unit("Hz").describe("the cameras' frame rate (for the default max_skew_ms)")};
  Parameter<double> max_skew_ms{this, "max_skew_ms", -1, ParamInfo().min(-1).unit("ms").runtime().describe(
      "largest difference of the capture times of a pair; -1: half a frame period at `fps`")};
  Parameter<int> history{this, "history", 4, ParamInfo().range(1, 32).describe("frames of each side kept while waiting for a partner")};
  Parameter<double> max_age_ms{this, "max_age_ms", 200, ParamInfo().range(1, 600000).unit("ms").runtime().describe(
      "valid = 0 when the newest pair is older than this")};

  SoElement valid{this, "valid", "", 0, "1 while the newest pair is at most max_age_ms old"};
  SoElement paired{this, "paired", "", 0, "1 in a cycle that published a new pair"};
  SoElement pairs{this, "pairs", "", 0, "pairs published"};
  SoElement unpaired_left{this, "unpaired_left", "", 0, "left frames that found no partner"};
  SoElement unpaired_right{this, "unpaired_right", "", 0, "right frames that found no partner"};
  SoElement skew_ms{this, "skew_ms", "ms", 0, "right minus left capture time of the newest pair"};
  SoElement capture_time{this, "capture_time", "s", 0, "the newest pair's left capture time"};
  SoElement left_version{this, "left_version", "", 0, "the input board version of the newest pair's left frame"};
  SoElement right_version{this, "right_version", "", 0, "the input board version of the newest pair's right frame"};

  void configure() override {
    int type = -1;
    cv::Size size;
    auto check = [&](Blackboard<cv::Mat>* b, const char* port) {
      b->for_each_buffer([&](cv::Mat& m) {
        if (type < 0) type = m.type(), size = m.size();
        if (m.type() != type || m.size() != size)
          throw ConfigError(std::string("the boards of a stereo pair must have one size and format; '") + b->name() + "' (" + port +
                            ") differs from '" + left_in.board()->name() + "' (left_in)");
      });
    };
    check(left_in.typed(), "left_in");
    check(right_in.typed(), "right_in");
    check(left.typed(), "left");
    check(right.typed(), "right");
    for (Side* s : {&l_, &r_}) {
      s->ring.assign(size_t(history()), Frame());
      for (Frame& f : s->ring) f.image.create(size, type);
    }
  }

  void start() override {
    for (Side* s : {&l_, &r_}) {
      for (Frame& f : s->ring) f.filled = false;
      s->next = 0, s->version = 0, s->unpaired = 0, s->last_paired = INT64_MIN;
    }
    pairs_ = 0, have_pair_ = false;
  }

  void sense() override {
    const bool fresh = ingest(left_in, l_) | ingest(right_in, r_);
    paired.set(0);
    if (fresh) pair();
    unpaired_left.set(double(l_.unpaired.load()));
    unpaired_right.set(double(r_.unpaired.load()));
    pairs.set(double(pairs_.load()));
    valid.set(have_pair_ && double(now().count() - pair_stamp_) * 1e-6 <= max_age_ms());
  }

  void health(std::ostream& os) const override {
    os << "pairs " << pairs_.load() << ", unpaired left " << l_.unpaired.load() << ", unpaired right " << r_.unpaired.load();
  }

 private:
  struct Frame {
    cv::Mat image;
    int64_t stamp = 0;
    uint64_t version = 0;
    bool filled = false, settled = false;  // settled: paired or counted as unpaired
  };
  struct Side {
    std::vector<Frame> ring;
    size_t next = 0;
    uint64_t version = 0;
    std::atomic<uint64_t> unpaired{0};  // the loop writes, health() may read while it runs
    int64_t last_paired = INT64_MIN;  // capture time of the side's frame in the newest pair
  };

  // Copies a new version of the input board into the ring; true if there was one.
  static bool ingest(const BlackboardReader<cv::Mat>& in, Side& s) {
    if (in.latest_sequence() == s.version) return false;
    auto r = in.read();
    if (!r || r.sequence() == s.version) return false;
    Frame& f = s.ring[s.next];
    if (f.filled && !f.settled) s.unpaired.store(s.unpaired.load() + 1);  // falls out of the history without a partner
    r->copyTo(f.image);
    f.stamp = r.timestamp().count();
    f.version = r.sequence();
    f.filled = true, f.settled = false;
    s.version = r.sequence();
    s.next = (s.next + 1) % s.ring.size();
    return true;
  }

  int64_t skew_limit_ns() const {
    const double ms = max_skew_ms() >= 0 ? max_skew_ms() : 500.0 / fps();
    return int64_t(ms * 1e6);
  }

  // The newest pair within the skew limit that is newer than the last one on both sides.
  void pair() {
    const int64_t limit = skew_limit_ns();
    const Frame *best_l = nullptr, *best_r = nullptr;
    for (const Frame& a : l_.ring) {
      if (!a.filled || a.stamp <= l_.last_paired) continue;
      for (const Frame& b : r_.ring) {
        if (!b.filled || b.stamp <= r_.last_paired || std::llabs(a.stamp - b.stamp) > limit) continue;
        if (!best_l || better(a, b, *best_l, *best_r)) best_l = &a, best_r = &b;
      }
    }
    if (!best_l) return;
    publish(*best_l, *best_r);
    settle(l_, best_l->stamp);
    settle(r_, best_r->stamp);
  }
  static bool better(const Frame& a, const Frame& b, const Frame& l, const Frame& r) {
    const int64_t t = std::min(a.stamp, b.stamp), u = std::min(l.stamp, r.stamp);
    return t != u ? t > u : std::llabs(a.stamp - b.stamp) < std::llabs(l.stamp - r.stamp);
  }
  // The frame at `paired` is used; those before it that were never paired will never be.
  static void settle(Side& s, int64_t paired) {
    for (Frame& f : s.ring) {
      if (!f.filled || f.settled || f.stamp > paired) continue;
      f.settled = true;
      if (f.stamp < paired) s.unpaired.store(s.unpaired.load() + 1);
    }
    s.last_paired = paired;
  }

  void publish(const Frame& a, const Frame& b) {
    a.image.copyTo(left.begin_write());
    b.image.copyTo(right.begin_write());
    left.commit(TimePoint(a.stamp));
    right.commit(TimePoint(b.stamp));
    pairs_.store(pairs_.load() + 1);
    have_pair_ = true;
    pair_stamp_ = a.stamp;
    paired.set(1);
    skew_ms.set(double(b.stamp - a.stamp) * 1e-6);
    capture_time.set(double(a.stamp) * 1e-9);
    left_version.set(double(a.version));
    right_version.set(double(b.version));
  }

  Side l_, r_;
  std::atomic<uint64_t> pairs_{0};
  bool have_pair_ = false;
  int64_t pair_stamp_ = 0;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::StereoPair, "vision.StereoPair",
                    "pairs the frames of two cameras whose capture times differ by at most max_skew_ms")
