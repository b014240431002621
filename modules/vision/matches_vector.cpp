// The stereo matches record (blackboard type `stereo_matches`, vision/boards.h) as a flat
// vector of doubles, so that it crosses a remote edge: vision.MatchesOut copies blackboard
// `matches` into its SO block m0..m<N-1>, once per new version; published with
// `type: mcakit_msgs/msg/StereoMatches` it reaches ROS with named fields (framework/dds).
// Layout (kMatchesDoubles values): frame, time (ns, the version's timestamp), points,
// max_deviation_px, K (9, row-major), F (9, row-major), then per point (kMaxPoints): accepted,
// status (MatchStatus), left u v, right u v, d_l, d_r, cost, score, X x y z.
#include <algorithm>

#include "mca/registry.h"
#include "vision/boards.h"

namespace mca::vision {

namespace {
constexpr size_t kMaxPoints = 3;
constexpr size_t kPointDoubles = 13;
constexpr size_t kMatchesDoubles = 22 + kMaxPoints * kPointDoubles;
}  // namespace

class MatchesOut : public Module {
 public:
  BlackboardReader<StereoMatches> matches{this, "matches", "the stereo matches to send"};
  SoBlock values{this, "m", kMatchesDoubles, "", 0.0, "the stereo matches record, flat (layout: modules/vision/matches_vector.cpp)"};
  void sense() override {
    auto m = matches.read();
    if (!m || m.sequence() == last_) return;
    last_ = m.sequence();
    size_t i = 0;
    auto put = [&](double v) { values.set(i++, v); };
    const size_t n = std::min(m->points.size(), kMaxPoints);
    put(double(m->frame));
    put(double(m.timestamp().count()));
    put(double(n));
    put(m->max_deviation_px);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) put(m->K(r, c));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) put(m->F(r, c));
    for (size_t k = 0; k < kMaxPoints; ++k) {
      if (k >= n) {
        for (size_t j = 0; j < kPointDoubles; ++j) put(0.0);
        continue;
      }
      const PointMatch& p = m->points[k];
      put(p.accepted ? 1.0 : 0.0);
      put(double(int(p.status)));
      put(p.left.x), put(p.left.y), put(p.right.x), put(p.right.y);
      put(p.d_l), put(p.d_r), put(p.cost), put(p.score);
      put(p.X.x), put(p.X.y), put(p.X.z);
    }
  }

 private:
  uint64_t last_ = 0;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::MatchesOut, "vision.MatchesOut",
                    "the stereo matches record as a flat vector (to send it over a remote edge, as mcakit_msgs/msg/StereoMatches)")
