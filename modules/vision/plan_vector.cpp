// The plan record (vision/grasp_plan.h) as a flat vector of doubles, so that it crosses a
// remote edge (a std_msgs/msg/Float64MultiArray topic) between a vision part and a hand part:
//  - vision.PlanOut: blackboard `plan` -> SO block p0..p<N-1>, once per new plan version
//  - vision.PlanIn:  SI block p0..p<N-1> -> blackboard `plan`, only while SI `alive` is 1 (the
//    subscription's <name>_alive) and the record is well-formed; a stale plan is not passed on.
// Layout (kPlanDoubles values): frame, time (ns), fingers, accepted, width, K (9, row-major),
// then per finger (kMaxFingers): accepted, left u v, right u v, X x y z, normal x y,
// region_points, region (kMaxRegionPoints u v pairs).
#include <cmath>

#include "mca/registry.h"
#include "vision/grasp_plan.h"

namespace mca::vision {

namespace {
constexpr size_t kFingerDoubles = 11 + 2 * size_t(GraspPlan::kMaxRegionPoints);
constexpr size_t kPlanDoubles = 14 + size_t(GraspPlan::kMaxFingers) * kFingerDoubles;

template <class Out>
void encode(const GraspPlan& p, Out&& out) {
  size_t i = 0;
  auto put = [&](double v) { out(i++, v); };
  put(double(p.frame));
  put(double(p.time.count()));
  put(p.fingers);
  put(p.accepted);
  put(p.width);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) put(p.K(r, c));
  for (const auto& f : p.finger) {
    put(f.accepted);
    put(f.left.x), put(f.left.y), put(f.right.x), put(f.right.y);
    put(f.X.x), put(f.X.y), put(f.X.z);
    put(f.normal.x), put(f.normal.y);
    put(f.region_points);
    for (const auto& q : f.region) put(q.x), put(q.y);
  }
}

// False (and `p` partly written) for a record no vision part could have sent.
bool decode(const double* v, GraspPlan& p) {
  size_t i = 0;
  auto get = [&] { return v[i++]; };
  auto integer = [](double d, double lo, double hi) { return d >= lo && d <= hi && d == std::floor(d); };
  const double frame = get(), time = get(), fingers = get(), accepted = get();
  if (!integer(frame, 0, 9.0e15) || !integer(fingers, 0, GraspPlan::kMaxFingers) || !integer(accepted, 0, fingers)) return false;
  p.frame = uint64_t(frame);
  p.time = TimePoint(int64_t(time));
  p.fingers = int(fingers);
  p.accepted = int(accepted);
  p.width = get();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.K(r, c) = get();
  for (auto& f : p.finger) {
    f.accepted = get() != 0;
    f.left.x = get(), f.left.y = get(), f.right.x = get(), f.right.y = get();
    f.X.x = get(), f.X.y = get(), f.X.z = get();
    f.normal.x = get(), f.normal.y = get();
    const double n = get();
    if (!integer(n, 0, GraspPlan::kMaxRegionPoints)) return false;
    f.region_points = int(n);
    for (auto& q : f.region) q.x = get(), q.y = get();
  }
  return true;
}
}  // namespace

class PlanOut : public Module {
 public:
  BlackboardReader<GraspPlan> plan{this, "plan", "the plan record to send"};
  SoBlock values{this, "p", kPlanDoubles, "", 0.0, "the plan record, flat (layout: modules/vision/plan_vector.cpp)"};
  void sense() override {
    auto p = plan.read();
    if (!p || p.sequence() == last_) return;
    last_ = p.sequence();
    encode(*p, [this](size_t i, double v) { values.set(i, v); });
  }

 private:
  uint64_t last_ = 0;
};

class PlanIn : public Module {
 public:
  SiBlock values{this, "p", kPlanDoubles, "", 0.0, "the plan record, flat (vision.PlanOut's layout)"};
  SiElement alive{this, "alive", "", 1, "1 while the values are live (a subscription's <name>_alive); else nothing is passed on"};
  BlackboardWriter<GraspPlan> plan{this, "plan", "the plan record received"};
  SoElement frame{this, "frame", "", 0, "frame of the last plan passed on"};
  SoElement malformed{this, "malformed", "", 0, "records refused (not a plan record)"};
  void sense() override {
    if (alive() < 1 || !sensor_input_changed()) return;
    const double f = values[0];
    if (f == last_frame_) return;
    GraspPlan& p = plan.begin_write();
    if (!decode(values.data(), p)) {
      malformed.set(double(++malformed_));
      last_frame_ = f;
      return;  // the buffer is not committed: readers keep the previous version
    }
    plan.commit(p.time);
    last_frame_ = f;
    frame.set(f);
  }

 private:
  double last_frame_ = -1;
  uint64_t malformed_ = 0;
};

}  // namespace mca::vision

MCA_REGISTER_MODULE(mca::vision::PlanOut, "vision.PlanOut", "the plan record as a flat vector (to send it over a remote edge)")
MCA_REGISTER_MODULE(mca::vision::PlanIn, "vision.PlanIn", "a plan record from a flat vector (received over a remote edge), while it is alive")
