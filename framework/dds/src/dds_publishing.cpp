// The bridge's publishing thread (dds_bridge_impl.h): it takes the newest values of every
// publication's tap and writes them as their ROS 2 type, then waits for the next sample with
// the cycle-synchronous hand-over below.
#include <sys/prctl.h>

#include <algorithm>
#include <cstring>

#include "dds_bridge_impl.h"
#include "dds_qos.h"
#include "mca/part.h"
#include "ros_samples.h"

namespace mca {

using dds_detail::dds_error;

namespace {

// The hand-over is cycle-synchronous: a publication's next sample is due one cadence (the
// median distance of its recent captures) after its phase (note_capture); the thread sleeps
// until kSpinLead plus its own measured timer lateness before that (a timed sleep ends some
// 45 us late on the 2-vCPU VM it was measured on; timer_late_ns follows it) and then polls,
// yielding the CPU between looks, until kSpinAfter past the due moment, so that it is running
// when the sample comes instead of being woken by the futex. A sample outside the window
// wakes it with the futex as before. Only cadences of kMinCadence or more are polled for (a
// 1 kHz loop's measured cadence is 1 ms give or take microseconds): the window takes at most
// a quarter of a 1 ms cadence, usually a third of that, and the CPU is given away at every
// look. bench_dds measures it against the futex hand-over alone in the same run
// (DdsBridge::set_polling).
constexpr Duration kSpinLead = std::chrono::microseconds(60);
constexpr Duration kSpinAfter = std::chrono::microseconds(60);
constexpr Duration kMinCadence = std::chrono::microseconds(900);
constexpr int64_t kMaxTimerLate = 150000;  // ns: a later sleep is not the usual lateness

}  // namespace

bool DdsBridge::Impl::publish_image(Pub& p) {
  size_t n = 0;
  int64_t stamp = 0;
  const unsigned char* raw = p.board_outlet->take(n, stamp);
  if (!raw || n < 16) return false;
  sensor_msgs_msg_dds__Image_ m{};
  int type = 0;
  if (!dds_detail::image_from_snapshot(raw, n, p.frame_id.c_str(), m, type)) {
    if (p.failed.fetch_add(1) == 0) say("rt/" + p.config.topic + ": an image of OpenCV type " + std::to_string(type) + " has no sensor_msgs encoding");
    return true;
  }
  const dds_time_t source = dds_detail::wall_of_monotonic(p.board_outlet->captured_at());
  dds_detail::ros_stamp(virtual_time ? stamp : p.board_outlet->captured_at(), virtual_time, m.header.stamp);
  const dds_return_t rc = dds_write_ts(p.writer, &m, source);
  if (rc == DDS_RETCODE_OK) p.written.fetch_add(1, std::memory_order_relaxed);
  else if (p.failed.fetch_add(1) == 0) say(dds_error(("rt/" + p.config.topic + ": write failed").c_str(), rc));
  return true;
}

void DdsBridge::Impl::publish_vector(Pub& p, const double* v, std_msgs_msg_dds__MultiArrayDimension_& dim,
                                     int64_t captured_at) {
  const uint32_t n = uint32_t(p.outlet->size());
  const dds_time_t source = dds_detail::wall_of_monotonic(captured_at);
  dds_return_t rc;
  if (p.record) {
    rc = dds_detail::write_record(p.writer, p.config.type, v, p.frame_id.c_str(), virtual_time, source, *p.record);
  } else {
    dds_detail::VectorStamp stamp;
    stamp.source = source;
    // the capture's time on the part's clock (after the values): virtual, or captured_at itself
    dds_detail::ros_stamp(virtual_time ? int64_t(v[n]) : captured_at, virtual_time, stamp.ros);
    stamp.frame_id = p.frame_id.c_str();
    rc = dds_detail::write_vector(p.writer, p.config.type, v, n, p.names.data(), p.label.c_str(), dim, stamp);
  }
  if (rc == DDS_RETCODE_OK) p.written.fetch_add(1, std::memory_order_relaxed);
  else if (p.failed.fetch_add(1) == 0) say(dds_error(("rt/" + p.config.topic + ": write failed").c_str(), rc));
}

void DdsBridge::Impl::publish_clock() {
  const int64_t t = clock_outlet->take();
  if (t < 0) return;
  rosgraph_msgs_msg_dds__Clock_ m{};
  dds_detail::ros_stamp(t, virtual_time, m.clock);
  if (dds_write(clock_writer, &m) == DDS_RETCODE_OK) clock_written.fetch_add(1, std::memory_order_relaxed);
}

void DdsBridge::Impl::note_capture(Pub& p, int64_t at) {
  if (at <= p.last_at) return;
  p.captures[p.captures_seen++ % p.captures.size()] = at;
  p.last_at = at;
  const size_t n = std::min(p.captures_seen, p.captures.size());
  if (n < 3) return;
  std::array<int64_t, 8> t{};
  for (size_t i = 0; i < n; ++i) t[i] = p.captures[(p.captures_seen - n + i) % p.captures.size()];  // oldest first
  std::array<int64_t, 8> d{};
  for (size_t i = 1; i < n; ++i) d[i - 1] = t[i] - t[i - 1];
  std::nth_element(d.begin(), d.begin() + long((n - 1) / 2), d.begin() + long(n - 1));
  p.interval = d[(n - 1) / 2];
  if (p.interval <= 0) return;
  std::array<int64_t, 8> ph{};
  for (size_t i = 0; i < n; ++i) {
    const int64_t k = (at - t[i] + p.interval / 2) / p.interval;  // whole cadences from t[i] to the newest
    ph[i] = t[i] + k * p.interval;
  }
  std::nth_element(ph.begin(), ph.begin() + long(n / 2), ph.begin() + long(n));
  p.phase = ph[n / 2];
}

// The earliest moment a sample is due, or 0 for none (no cadence known, or a silent source).
int64_t DdsBridge::Impl::next_due(int64_t now) const {
  int64_t due = 0;
  for (const auto& p : pubs) {
    if (p->interval < kMinCadence.count() || p->phase <= 0 || now - p->last_at > 10 * p->interval) continue;
    int64_t d = p->phase + p->interval;
    if (d + kSpinAfter.count() < now) d += ((now - d) / p->interval + 1) * p->interval;
    if (due == 0 || d < due) due = d;
  }
  return due;
}

// Until a tap has a new sample (or a stop): polling around the next due moment when one is
// known, else sleeping on the futex.
void DdsBridge::Impl::wait_for_samples(int seen) {
  const int64_t due = poll ? next_due(monotonic_now().count()) : 0;
  if (due == 0) {
    wake.wait(seen, std::chrono::milliseconds(200));
    woken.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const Duration lead = kSpinLead + Duration(timer_late_ns);
  int64_t late = -1;
  const bool met = wake.wait_spinning(seen, TimePoint(due) - lead, lead + kSpinAfter, std::chrono::milliseconds(200), &late);
  if (late >= 0 && late < kMaxTimerLate) timer_late_ns += (late - timer_late_ns) / 8;
  (met ? caught : woken).fetch_add(1, std::memory_order_relaxed);
}

void DdsBridge::Impl::publish_loop() {
  prctl(PR_SET_TIMERSLACK, 1000UL);  // 1 us: a sleep until just before a due sample ends on time
  part.keep_thread_off_loop_cpus();  // a pinned loop keeps its CPU to itself
  std::vector<std_msgs_msg_dds__MultiArrayDimension_> dims(pubs.size());
  while (!stop.load()) {
    const int seen = wake.snapshot();
    if (clock_outlet) publish_clock();
    for (size_t i = 0; i < pubs.size(); ++i) {
      Pub& p = *pubs[i];
      if (p.board_outlet) {
        if (publish_image(p)) note_capture(p, p.board_outlet->captured_at());
        continue;
      }
      const double* v = p.outlet->take();
      if (!v) continue;
      const int64_t captured_at = p.outlet->captured_at();
      publish_vector(p, v, dims[i], captured_at);
      note_capture(p, captured_at);
    }
    wait_for_samples(seen);
  }
}

}  // namespace mca
