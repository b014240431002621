// vision.PlanRecord: assembles the plan record (vision/grasp_plan.h) of one frame from the
// stereo matches, the grasp candidates and the left image's features, and publishes it as
// one blackboard version. The hand loop reads that version whole (issue: one plan record
// between the loops), so pixel points, 3-D points and the region contour V of eq. 14 always
// belong to the same frame.
#include "mca/registry.h"
#include "vision/boards.h"
#include "vision/grasp_plan.h"

namespace mca::vision {

// The grasp region's edge points in the left image: the traced boundary pixels along the
// region's polygon edge (within 1.5 px of it), moved half a pixel outwards onto the edge
// between object and background. Evenly thinned to at most kMaxRegionPoints; the region's
// end points at 1 px spacing when the contour has none (a features record without contour).
int region_points(const ObjectFeatures& f, int region, cv::Point2d* out) {
  if (region < 0 || region >= int(f.regions.size())) return 0;
  const GraspRegion& r = f.regions[size_t(region)];
  const cv::Point2d d = r.p1 - r.p0;
  const double len = std::hypot(d.x, d.y);
  if (!(len > 0)) return 0;
  const cv::Point2d t = d * (1.0 / len);
  auto on_region = [&](const cv::Point& c) {
    const cv::Point2d q = cv::Point2d(c) + 0.5 * r.normal - r.p0;
    const double a = q.dot(t), b = q.x * t.y - q.y * t.x;
    return a >= 0 && a <= len && std::abs(b) <= 1.5;
  };
  size_t n = 0;
  for (const cv::Point& c : f.contour) n += on_region(c);
  const int cap = GraspPlan::kMaxRegionPoints;
  int k = 0;
  if (n > 0) {
    const size_t stride = (n + size_t(cap) - 1) / size_t(cap);  // >= 1
    size_t i = 0;
    for (const cv::Point& c : f.contour)
      if (on_region(c) && i++ % stride == 0 && k < cap) out[k++] = cv::Point2d(c) + 0.5 * r.normal;
    return k;
  }
  const int steps = std::min(cap - 1, int(len));
  for (int s = 0; s <= steps; ++s) out[k++] = r.p0 + d * (steps ? double(s) / steps : 0.0);
  return k;
}

class PlanRecordModule : public Module {
 public:
  BlackboardReader<StereoMatches> matches{this, "matches", "correspondences of the best grasp"};
  BlackboardReader<GraspList> grasps{this, "grasps", "the planned grasps (for the regions)"};
  BlackboardReader<ObjectFeatures> left_features{this, "left_features", "features of the left image (for the region contours)"};
  BlackboardWriter<GraspPlan> plan{this, "plan", "the plan record of the newest matched frame"};

  SoElement frame{this, "frame", "", 0, "frame of the last published plan"};
  SoElement accepted{this, "accepted", "", 0, "fingers accepted in it"};
  SoElement published{this, "published", "", 0, "plans published"};
  SoElement inconsistent{this, "inconsistent", "", 0, "matches skipped: their grasps or features were of another frame"};

  void sense() override {
    auto m = matches.read();
    if (!m || m.sequence() == last_) return;
    auto g = grasps.read();
    auto f = left_features.read();
    // the three must describe the same frame; otherwise wait for the next matches
    if (!g || !f || g->frame != m->frame || f->frame != m->frame) {
      if (m->frame != skipped_) ++inconsistent_, skipped_ = m->frame;
      inconsistent.set(double(inconsistent_));
      return;
    }
    last_ = m.sequence();
    GraspPlan& p = plan.begin_write();
    p.frame = m->frame;
    p.time = m.timestamp();
    p.K = m->K;
    p.F = m->F;
    p.fingers = 0;
    p.accepted = 0;
    p.width = 0;
    const GraspCandidate* best = m->grasp_index >= 0 && m->grasp_index < int(g->grasps.size()) ? &g->grasps[size_t(m->grasp_index)] : nullptr;
    for (int i = 0; i < GraspPlan::kMaxFingers; ++i) {
      GraspPlan::Finger& out = p.finger[i];
      out = GraspPlan::Finger{};  // a trivially copyable record: no allocation
      if (!best || i >= int(m->points.size()) || i >= best->k) continue;
      const PointMatch& pm = m->points[size_t(i)];
      out.accepted = pm.accepted;
      out.left = pm.left;
      out.right = pm.right;
      out.X = pm.X;
      const int reg = best->regions[i];
      if (reg >= 0 && reg < int(f->regions.size())) out.normal = f->regions[size_t(reg)].normal;
      out.region_points = region_points(*f, reg, out.region);
      ++p.fingers;
      p.accepted += pm.accepted;
    }
    if (p.fingers >= 2) p.width = cv::norm(p.finger[0].X - p.finger[1].X);
    plan.commit(m.timestamp());
    frame.set(double(p.frame));
    accepted.set(double(p.accepted));
    published.set(published.get() + 1);
  }

 private:
  uint64_t last_ = 0, skipped_ = 0;
  uint64_t inconsistent_ = 0;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::PlanRecordModule, "vision.PlanRecord",
                    "the plan record of a frame (pixel and 3-D grasp points, region contours V, flags) as one blackboard version")
