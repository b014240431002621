// mcakit's records as their ROS 2 messages (record_samples.h). The flat layouts are those of
// modules/vision/plan_vector.cpp and matches_vector.cpp:
//  GraspPlan (vision.PlanOut): frame, time (ns), fingers, accepted, width, K (9), then per
//    finger (3): accepted, left u v, right u v, X x y z, normal u v, region points, 256 u v.
//  StereoMatches (vision.MatchesOut): frame, time (ns), points, max deviation, K (9), F (9),
//    then per point (3): accepted, status, left u v, right u v, d_l, d_r, cost, score, X x y z.
#include "record_samples.h"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "mca/time.h"
#include "ros_samples.h"

namespace mca {
namespace dds_detail {

namespace {

constexpr size_t kPlanHead = 14, kFinger = 11 + 2 * RecordScratch::kRegion;
constexpr size_t kMatchesHead = 22, kMatch = 13;

// A count element of a flat record, clamped to 0..hi.
uint32_t count_of(double v, int hi) { return std::isfinite(v) ? uint32_t(std::clamp(v, 0.0, double(hi))) : 0; }

int64_t monotonic_of_wall(int64_t wall_ns) { return std::max<int64_t>(0, wall_ns - realtime_minus_monotonic_ns()); }

double time_of(const builtin_interfaces_msg_dds__Time_& t, bool virtual_time) {
  const int64_t ns = int64_t(t.sec) * 1000000000 + t.nanosec;
  return double(virtual_time ? ns : monotonic_of_wall(ns));
}

void point_of(const double* v, mcakit_msgs_msg_dds__ImagePoint_& p) { p.u = v[0], p.v = v[1]; }
void put_point(const mcakit_msgs_msg_dds__ImagePoint_& p, double* v) { v[0] = p.u, v[1] = p.v; }

dds_return_t write_plan(dds_entity_t writer, const double* v, RecordScratch& s, mcakit_msgs_msg_dds__GraspPlan_& m,
                        dds_time_t source) {
  m.image_seq = std::isfinite(v[0]) && v[0] > 0 ? uint64_t(v[0]) : 0;
  std::copy(v + 5, v + 14, m.k);
  m.width = v[4];
  const uint32_t n = count_of(v[2], RecordScratch::kFingers);
  for (uint32_t i = 0; i < n; ++i) {
    const double* f = v + kPlanHead + i * kFinger;
    mcakit_msgs_msg_dds__GraspFinger_& out = s.fingers[i];
    out.accepted = f[0] != 0;
    point_of(f + 1, out.left);
    point_of(f + 3, out.right);
    out.position = {f[5], f[6], f[7]};
    point_of(f + 8, out.normal);
    const uint32_t r = count_of(f[10], RecordScratch::kRegion);
    for (uint32_t k = 0; k < r; ++k) point_of(f + 11 + 2 * k, s.region[i][k]);
    out.region._buffer = s.region[i];
    out.region._length = out.region._maximum = r;
    out.region._release = false;
  }
  m.fingers._buffer = s.fingers;
  m.fingers._length = m.fingers._maximum = n;
  m.fingers._release = false;
  return dds_write_ts(writer, &m, source);
}

dds_return_t write_matches(dds_entity_t writer, const double* v, RecordScratch& s, mcakit_msgs_msg_dds__StereoMatches_& m,
                           dds_time_t source) {
  m.image_seq = std::isfinite(v[0]) && v[0] > 0 ? uint64_t(v[0]) : 0;
  m.max_deviation = v[3];
  std::copy(v + 4, v + 13, m.k);
  std::copy(v + 13, v + 22, m.f);
  const uint32_t n = count_of(v[2], RecordScratch::kFingers);
  for (uint32_t i = 0; i < n; ++i) {
    const double* p = v + kMatchesHead + i * kMatch;
    mcakit_msgs_msg_dds__StereoMatch_& out = s.matches[i];
    out.accepted = p[0] != 0;
    out.status = uint8_t(count_of(p[1], 255));
    point_of(p + 2, out.left);
    point_of(p + 4, out.right);
    out.d_l = p[6], out.d_r = p[7], out.cost = p[8], out.score = p[9];
    out.position = {p[10], p[11], p[12]};
  }
  m.matches._buffer = s.matches;
  m.matches._length = m.matches._maximum = n;
  m.matches._release = false;
  return dds_write_ts(writer, &m, source);
}

// The head both flat records share: all zero, then the image sequence, the stamp, the count.
void record_head(uint64_t seq, const builtin_interfaces_msg_dds__Time_& stamp, uint32_t count, bool virtual_time, double* out,
                 size_t size) {
  std::fill(out, out + size, 0.0);
  out[0] = double(seq);
  out[1] = time_of(stamp, virtual_time);
  out[2] = double(count);
}

bool plan_values(const mcakit_msgs_msg_dds__GraspPlan_& m, bool virtual_time, double* out, const char*& why) {
  if (m.fingers._length > uint32_t(RecordScratch::kFingers)) return why = "more than 3 fingers", false;
  record_head(m.image_seq, m.header.stamp, m.fingers._length, virtual_time, out, kPlanHead + RecordScratch::kFingers * kFinger);
  out[4] = m.width;
  std::copy(m.k, m.k + 9, out + 5);
  for (uint32_t i = 0; i < m.fingers._length; ++i) {
    const mcakit_msgs_msg_dds__GraspFinger_& f = m.fingers._buffer[i];
    if (f.region._length > uint32_t(RecordScratch::kRegion)) return why = "a finger with more than 256 region points", false;
    double* o = out + kPlanHead + i * kFinger;
    o[0] = f.accepted ? 1 : 0;
    out[3] += o[0];
    put_point(f.left, o + 1);
    put_point(f.right, o + 3);
    o[5] = f.position.x, o[6] = f.position.y, o[7] = f.position.z;
    put_point(f.normal, o + 8);
    o[10] = double(f.region._length);
    for (uint32_t k = 0; k < f.region._length; ++k) put_point(f.region._buffer[k], o + 11 + 2 * k);
  }
  return true;
}

bool matches_values(const mcakit_msgs_msg_dds__StereoMatches_& m, bool virtual_time, double* out, const char*& why) {
  if (m.matches._length > uint32_t(RecordScratch::kFingers)) return why = "more than 3 matches", false;
  record_head(m.image_seq, m.header.stamp, m.matches._length, virtual_time, out, kMatchesHead + RecordScratch::kFingers * kMatch);
  out[3] = m.max_deviation;
  std::copy(m.k, m.k + 9, out + 4);
  std::copy(m.f, m.f + 9, out + 13);
  for (uint32_t i = 0; i < m.matches._length; ++i) {
    const mcakit_msgs_msg_dds__StereoMatch_& p = m.matches._buffer[i];
    double* o = out + kMatchesHead + i * kMatch;
    o[0] = p.accepted ? 1 : 0;
    o[1] = p.status;
    put_point(p.left, o + 2);
    put_point(p.right, o + 4);
    o[6] = p.d_l, o[7] = p.d_r, o[8] = p.cost, o[9] = p.score;
    o[10] = p.position.x, o[11] = p.position.y, o[12] = p.position.z;
  }
  return true;
}

}  // namespace

void ros_stamp(int64_t t_ns, bool virtual_time, builtin_interfaces_msg_dds__Time_& out) {
  stamp_of_wall(virtual_time ? dds_time_t(std::max<int64_t>(0, t_ns)) : wall_of_monotonic(t_ns), out);
}

dds_return_t write_record(dds_entity_t writer, RemoteType type, const double* v, const char* frame_id, bool virtual_time,
                          dds_time_t source, RecordScratch& scratch) {
  const int64_t t = std::isfinite(v[1]) ? int64_t(v[1]) : 0;
  if (type == RemoteType::kGraspPlan) {
    mcakit_msgs_msg_dds__GraspPlan_ m{};
    ros_stamp(t, virtual_time, m.header.stamp);
    m.header.frame_id = const_cast<char*>(frame_id);
    return write_plan(writer, v, scratch, m, source);
  }
  mcakit_msgs_msg_dds__StereoMatches_ m{};
  ros_stamp(t, virtual_time, m.header.stamp);
  m.header.frame_id = const_cast<char*>(frame_id);
  return write_matches(writer, v, scratch, m, source);
}

bool record_values(RemoteType type, const void* sample, bool virtual_time, double* out, const char*& why) {
  if (type == RemoteType::kGraspPlan)
    return plan_values(*static_cast<const mcakit_msgs_msg_dds__GraspPlan_*>(sample), virtual_time, out, why);
  return matches_values(*static_cast<const mcakit_msgs_msg_dds__StereoMatches_*>(sample), virtual_time, out, why);
}

const builtin_interfaces_msg_dds__Time_* record_stamp(RemoteType type, const void* sample) {
  if (type == RemoteType::kGraspPlan) return &static_cast<const mcakit_msgs_msg_dds__GraspPlan_*>(sample)->header.stamp;
  return &static_cast<const mcakit_msgs_msg_dds__StereoMatches_*>(sample)->header.stamp;
}

}  // namespace dds_detail
}  // namespace mca
