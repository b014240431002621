// The Cyclone DDS side of remote edges (mca/dds_bridge.h): one participant per part, a
// writer per publication fed by a publishing thread from the loops' taps, a reader per
// subscription whose listener (Cyclone's thread) validates samples and hands the newest to the
// RemoteInput's mailbox, and a reader of the built-in publication topic that notices
// publishers of a subscribed topic name with another type.
#include "mca/dds_bridge.h"

#include <dds/dds.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mca/part.h"
#include "mca/remote.h"
#include "mca/thread.h"
#include "ros_types.h"

namespace mca {

namespace {

// USER_DATA of every endpoint, in the "key=value;" form ROS 2 uses (rmw_cyclonedds puts
// "typehash=RIHS01_...;" there; without a typehash ROS 2 treats the hash as unknown and still
// matches).
constexpr char kEndpointUserData[] = "mcakit=0.1;";
constexpr char kParticipantUserData[] = "enclave=/;";

std::string dds_error(const char* what, dds_return_t rc) {
  return std::string(what) + ": " + dds_strretcode(rc < 0 ? rc : -rc);
}

dds_duration_t to_dds(Duration d) { return d.count() > 0 ? dds_duration_t(d.count()) : DDS_INFINITY; }

dds_qos_t* make_qos(const RemoteQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_history(qos, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, q.depth);
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos, to_dds(q.deadline));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, to_dds(q.lease));
  dds_qset_userdata(qos, kEndpointUserData, sizeof kEndpointUserData - 1);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

const dds_topic_descriptor_t* descriptor(RemoteType t) {
  switch (t) {
    case RemoteType::kFloat64MultiArray: return &std_msgs_msg_dds__Float64MultiArray__desc;
    case RemoteType::kJointState: return &sensor_msgs_msg_dds__JointState__desc;
    case RemoteType::kImage: return &sensor_msgs_msg_dds__Image__desc;
  }
  return nullptr;
}

// sensor_msgs/msg/Image encodings of an image board's raw snapshot (OpenCV type codes:
// CV_8UC1 0, CV_16UC1 2, CV_32FC1 5, CV_8UC3 16; RGB or BGR order for 3 channels), and the
// bytes of one pixel. One table both ways: publishing names the encoding, a subscription
// accepts exactly the encoding its board would be published with. nullptr: none.
const char* image_encoding(int cv_type, bool rgb, int& bytes) {
  switch (cv_type) {
    case 0: return bytes = 1, "mono8";
    case 2: return bytes = 2, "mono16";
    case 5: return bytes = 4, "32FC1";
    case 16: return bytes = 3, rgb ? "rgb8" : "bgr8";
    default: return bytes = 0, nullptr;
  }
}

void stamp_now(builtin_interfaces_msg_dds__Time_& t) {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  t.sec = int32_t(ts.tv_sec);
  t.nanosec = uint32_t(ts.tv_nsec);
}

}  // namespace

struct DdsBridge::Impl {
  struct Pub {
    RemotePublish config;
    RemoteSource source;
    RemoteOutlet* outlet = nullptr;  // owned by the part (vectors)
    RemoteBoardOutlet* board_outlet = nullptr;  // (images)
    std::string frame_id;            // images: the board's name
    dds_entity_t topic = 0, writer = 0;
    std::string label;                 // "a,b,c": the element names, the layout's dimension label
    std::vector<char*> names;          // JointState names
    std::atomic<uint64_t> written{0};
    std::atomic<uint64_t> failed{0};
    std::atomic<int> matched{0};
    std::atomic<uint64_t> foreign_type{0};  // readers of the topic name with another type
    Impl* impl = nullptr;
    // publishing thread: the recent capture times (ns), their number, the cadence (the median
    // distance of consecutive ones) and the phase (the median of them carried forward by
    // whole cadences to the newest: a loop's cycles start on a grid, one late wake-up does not
    // shift the prediction)
    std::array<int64_t, 8> captures{};
    size_t captures_seen = 0;
    int64_t last_at = 0, interval = 0, phase = 0;
  };
  struct Sub {
    RemoteSubscribe config;
    RemoteInput* input = nullptr;            // a vector subscription, or
    RemoteBoardInput* board_input = nullptr;  // one into an image board
    RemoteInputStatus* status = nullptr;     // the one of them
    dds_entity_t topic = 0, reader = 0;
    std::atomic<int> matched{0};
    Impl* impl = nullptr;
    // Images: the sample Cyclone deserialises into, preallocated for the board (its pixel
    // buffer reused for every image that fits), and the encoding the board accepts.
    sensor_msgs_msg_dds__Image_* image = nullptr;
    const char* encoding = nullptr;
    uint32_t pixel_size = 0;  // bytes of one pixel
    ~Sub() {
      if (image) dds_sample_free(image, &sensor_msgs_msg_dds__Image__desc, DDS_FREE_ALL);
    }
  };

  Part& part;
  dds_entity_t participant = 0;
  dds_entity_t builtin_pubs = 0, builtin_subs = 0;
  std::vector<std::unique_ptr<Pub>> pubs;
  std::vector<std::unique_ptr<Sub>> subs;
  WakeWord wake;
  std::atomic<uint64_t> caught{0}, woken{0};  // samples found while polling / after a sleep
  bool poll = true;                            // the cycle-synchronous hand-over (else futex only)
  std::atomic<bool> stop{false};
  std::thread thread;
  std::mutex say_mutex;  // stderr lines of the listener threads

  explicit Impl(Part& p) : part(p) {}
  ~Impl() {
    stop_thread();
    if (participant > 0) dds_delete(participant);  // deletes every child entity, waits for the listeners
  }

  void say(const std::string& line) {
    std::lock_guard<std::mutex> lock(say_mutex);
    std::cerr << "mca: remote: " << line << std::endl;
  }

  void stop_thread() {
    if (!thread.joinable()) return;
    stop.store(true);
    wake.wake();
    thread.join();
  }

  // ---- subscriptions (Cyclone's listener thread) -------------------------------------------
  static void on_data(dds_entity_t reader, void* arg) {
    Sub& s = *static_cast<Sub*>(arg);
    RemoteInput& in = *s.input;
    constexpr int kMax = 16;
    void* samples[kMax] = {nullptr};
    dds_sample_info_t infos[kMax];
    for (;;) {
      for (auto& p : samples) p = nullptr;  // loaned by Cyclone each time
      const int n = dds_take(reader, samples, infos, kMax, kMax);
      if (n <= 0) break;
      const double* newest = nullptr;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        // the values: a Float64MultiArray's data, a JointState's positions (its names, when
        // there are any, one per position)
        const double* values = nullptr;
        uint32_t length = 0;
        bool named = true;
        if (s.config.type == RemoteType::kJointState) {
          const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(samples[i]);
          values = m->position._buffer, length = m->position._length;
          named = m->name._length == 0 || m->name._length == length;
        } else {
          const auto* m = static_cast<const std_msgs_msg_dds__Float64MultiArray_*>(samples[i]);
          values = m->data._buffer, length = m->data._length;
        }
        in.received.fetch_add(1, std::memory_order_relaxed);
        if (length != in.size() || !named) {
          if (in.rejected_size.fetch_add(1) == 0)
            s.impl->say("rt/" + s.config.topic + ": a sample of " + std::to_string(length) + " values" +
                        (named ? "" : " and another number of names") + ", expected " + std::to_string(in.size()) + " (" +
                        s.input->path() + "): rejected (counted in the summary)");
          continue;
        }
        bool finite = true;
        for (uint32_t k = 0; k < length; ++k) finite &= std::isfinite(values[k]);
        if (!finite) {
          if (in.rejected_nan.fetch_add(1) == 0)
            s.impl->say("rt/" + s.config.topic + ": a sample with NaN or infinity: rejected (counted in the summary)");
          continue;
        }
        newest = values;
      }
      if (newest) {
        double* out = in.mailbox().write_buffer();
        std::memcpy(out, newest, in.size() * sizeof(double));
        out[in.size()] = double(monotonic_now().count());
        in.mailbox().publish();
        in.writer_alive.store(true, std::memory_order_relaxed);
        if (in.notify) futex_wake(in.notify);
      }
      dds_return_loan(reader, samples, n);
      if (n < kMax) break;
    }
  }
  // An image subscription: each image is deserialised into the preallocated sample (one at a
  // time; Cyclone reuses its pixel buffer when the image fits, so a fitting image costs no
  // allocation of the sample's), checked against the board and, when it fits, its pixels
  // copied into the module's preallocated mailbox. A rejected one is counted, never copied.
  static void on_image(dds_entity_t reader, void* arg) {
    Sub& s = *static_cast<Sub*>(arg);
    RemoteBoardInput& in = *s.board_input;
    sensor_msgs_msg_dds__Image_& m = *s.image;
    void* samples[1] = {&m};
    dds_sample_info_t info;
    while (dds_take(reader, samples, &info, 1, 1) == 1) {
      if (!info.valid_data) continue;
      in.received.fetch_add(1, std::memory_order_relaxed);
      const uint32_t step = uint32_t(in.cols()) * s.pixel_size;
      const char* why = nullptr;
      if (m.width != uint32_t(in.cols()) || m.height != uint32_t(in.rows())) why = "its size is not the board's";
      else if (!m.encoding || std::strcmp(m.encoding, s.encoding) != 0) why = "its encoding is not the board's";
      else if (m.is_bigendian && (s.pixel_size == 2 || s.pixel_size == 4)) why = "it is big-endian";
      else if (m.step != step) why = "its step is not the board's row length";
      else if (size_t(m.data._length) != in.pixel_bytes() || size_t(step) * m.height != in.pixel_bytes()) why = "its data length is not step x height";
      if (why) {
        if (in.rejected.fetch_add(1) == 0)
          s.impl->say("rt/" + s.config.topic + ": an image of " + std::to_string(m.width) + "x" + std::to_string(m.height) + " " +
                      (m.encoding ? m.encoding : "(no encoding)") + ", step " + std::to_string(m.step) + ", " +
                      std::to_string(m.data._length) + " bytes: " + why + " (" + std::to_string(in.cols()) + "x" +
                      std::to_string(in.rows()) + " " + s.encoding + ", step " + std::to_string(step) + ", blackboard " +
                      in.board + "): rejected (counted in the summary)");
        continue;
      }
      std::memcpy(in.pixels(), m.data._buffer, in.pixel_bytes());
      in.set_arrival(monotonic_now().count());
      in.publish();
      in.writer_alive.store(true, std::memory_order_relaxed);
      if (in.notify) futex_wake(in.notify);
    }
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
    Sub& s = *static_cast<Sub*>(arg);
    s.status->writer_alive.store(status.alive_count > 0, std::memory_order_relaxed);
    if (status.alive_count_change < 0) {
      s.status->lost_writers.fetch_add(1);
      s.impl->say("rt/" + s.config.topic + ": publisher lost (" + std::to_string(status.alive_count) + " alive)");
    }
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t status, void* arg) {
    Sub& s = *static_cast<Sub*>(arg);
    s.status->deadline_missed.fetch_add(status.total_count_change);
  }
  static void on_sub_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg) {
    Sub& s = *static_cast<Sub*>(arg);
    s.matched.store(int(status.current_count));
    if (status.current_count == 0) s.status->writer_alive.store(false);
    s.impl->say("rt/" + s.config.topic + ": " + std::to_string(status.current_count) + " publisher(s) matched");
  }
  static void on_pub_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg) {
    Pub& p = *static_cast<Pub*>(arg);
    p.matched.store(int(status.current_count));
    p.impl->say("rt/" + p.config.topic + ": " + std::to_string(status.current_count) + " subscriber(s) matched");
  }
  // Built-in DCPSPublication / DCPSSubscription: a writer of a subscribed topic name, or a
  // reader of a published one, with another type. `ends` are the subs or the pubs; `counter`
  // gives an end's count of such endpoints.
  template <class End, class Counter>
  static void foreign_endpoints(Impl& b, dds_entity_t reader, const std::vector<std::unique_ptr<End>>& ends, Counter counter,
                                const char* who) {
    constexpr int kMax = 16;
    void* samples[kMax] = {nullptr};
    dds_sample_info_t infos[kMax];
    const int n = dds_take(reader, samples, infos, kMax, kMax);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE || infos[i].view_state != DDS_VST_NEW) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!e->topic_name || !e->type_name) continue;
      for (auto& end : ends) {
        if (("rt/" + end->config.topic) != e->topic_name) continue;
        if (std::strcmp(e->type_name, dds_type_name(end->config.type)) == 0) continue;
        if (counter(*end).fetch_add(1) == 0)
          b.say(std::string("rt/") + end->config.topic + ": a " + who + " of type " + e->type_name + ", not " +
                dds_type_name(end->config.type) + ": it cannot match (counted in the summary)");
      }
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  static void on_builtin_pub(dds_entity_t reader, void* arg) {
    Impl& b = *static_cast<Impl*>(arg);
    foreign_endpoints(b, reader, b.subs, [](Sub& s) -> std::atomic<uint64_t>& { return s.status->foreign_type; }, "publisher");
  }
  static void on_builtin_sub(dds_entity_t reader, void* arg) {
    Impl& b = *static_cast<Impl*>(arg);
    foreign_endpoints(b, reader, b.pubs, [](Pub& p) -> std::atomic<uint64_t>& { return p.foreign_type; }, "subscriber");
  }

  // ---- publications (the bridge's thread) ---------------------------------------------------
  // An image board's raw snapshot (vision/image_board.cpp: int32 rows, cols, OpenCV type, RGB
  // flag, then the rows) as sensor_msgs/msg/Image, the pixels not copied again.
  bool publish_image(Pub& p) {  // true when there was a new snapshot
    size_t n = 0;
    int64_t stamp = 0;
    const unsigned char* raw = p.board_outlet->take(n, stamp);
    if (!raw || n < 16) return false;
    int32_t hdr[4];
    std::memcpy(hdr, raw, 16);
    const int rows = hdr[0], cols = hdr[1], type = hdr[2];
    int bytes = 0;
    const char* enc = image_encoding(type, hdr[3] != 0, bytes);
    if (!enc || rows <= 0 || cols <= 0 || size_t(rows) * size_t(cols) * size_t(bytes) + 16 != n) {
      if (p.failed.fetch_add(1) == 0) say("rt/" + p.config.topic + ": an image of OpenCV type " + std::to_string(type) + " has no sensor_msgs encoding");
      return true;
    }
    sensor_msgs_msg_dds__Image_ m{};
    stamp_now(m.header.stamp);
    m.header.frame_id = const_cast<char*>(p.frame_id.c_str());
    m.height = uint32_t(rows);
    m.width = uint32_t(cols);
    m.encoding = const_cast<char*>(enc);
    m.is_bigendian = 0;
    m.step = uint32_t(cols * bytes);
    m.data._length = m.data._maximum = uint32_t(n - 16);
    m.data._buffer = const_cast<unsigned char*>(raw + 16);
    const dds_return_t rc = dds_write(p.writer, &m);
    if (rc == DDS_RETCODE_OK) p.written.fetch_add(1, std::memory_order_relaxed);
    else if (p.failed.fetch_add(1) == 0) say(dds_error(("rt/" + p.config.topic + ": write failed").c_str(), rc));
    return true;
  }

  // ---- the hand-over -------------------------------------------------------------------------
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
  static constexpr Duration kSpinLead = std::chrono::microseconds(60);
  static constexpr Duration kSpinAfter = std::chrono::microseconds(60);
  static constexpr Duration kMinCadence = std::chrono::microseconds(900);
  static constexpr int64_t kMaxTimerLate = 150000;  // ns: a later sleep is not the usual lateness
  int64_t timer_late_ns = 45000;                    // the running estimate (1/8 of each new one)

  void note_capture(Pub& p, int64_t at) {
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
  int64_t next_due(int64_t now) const {
    int64_t due = 0;
    for (const auto& p : pubs) {
      if (p->interval < kMinCadence.count() || p->phase <= 0 || now - p->last_at > 10 * p->interval) continue;
      int64_t d = p->phase + p->interval;
      if (d + kSpinAfter.count() < now) d += ((now - d) / p->interval + 1) * p->interval;
      if (due == 0 || d < due) due = d;
    }
    return due;
  }

  void publish_loop() {
    prctl(PR_SET_TIMERSLACK, 1000UL);  // 1 us: a sleep until just before a due sample ends on time
    part.keep_thread_off_loop_cpus();  // a pinned loop keeps its CPU to itself
    std::vector<std_msgs_msg_dds__MultiArrayDimension_> dims(pubs.size());
    while (!stop.load()) {
      const int seen = wake.snapshot();
      for (size_t i = 0; i < pubs.size(); ++i) {
        Pub& p = *pubs[i];
        if (p.board_outlet) {
          if (publish_image(p)) note_capture(p, p.board_outlet->captured_at());
          continue;
        }
        const double* v = p.outlet->take();
        if (!v) continue;
        const int64_t captured_at = p.outlet->captured_at();  // noted after the write, off the latency
        const uint32_t n = uint32_t(p.outlet->size());
        dds_return_t rc;
        if (p.config.type == RemoteType::kJointState) {
          sensor_msgs_msg_dds__JointState_ m{};
          stamp_now(m.header.stamp);
          m.header.frame_id = const_cast<char*>("");
          m.name._length = m.name._maximum = n;
          m.name._buffer = p.names.data();
          m.position._length = m.position._maximum = n;
          m.position._buffer = const_cast<double*>(v);
          rc = dds_write(p.writer, &m);
        } else {
          std_msgs_msg_dds__Float64MultiArray_ m{};
          dims[i].label = const_cast<char*>(p.label.c_str());
          dims[i].size = n;
          dims[i].stride = n;
          m.layout.dim._length = m.layout.dim._maximum = 1;
          m.layout.dim._buffer = &dims[i];
          m.layout.data_offset = 0;
          m.data._length = m.data._maximum = n;
          m.data._buffer = const_cast<double*>(v);
          rc = dds_write(p.writer, &m);
        }
        if (rc == DDS_RETCODE_OK) p.written.fetch_add(1, std::memory_order_relaxed);
        else if (p.failed.fetch_add(1) == 0) say(dds_error(("rt/" + p.config.topic + ": write failed").c_str(), rc));
        note_capture(p, captured_at);
      }
      const int64_t due = poll ? next_due(monotonic_now().count()) : 0;
      if (due == 0) {
        wake.wait(seen, std::chrono::milliseconds(200));
        woken.fetch_add(1, std::memory_order_relaxed);
      } else {
        const Duration lead = kSpinLead + Duration(timer_late_ns);
        int64_t late = -1;
        const bool met = wake.wait_spinning(seen, TimePoint(due) - lead, lead + kSpinAfter, std::chrono::milliseconds(200), &late);
        if (late >= 0 && late < kMaxTimerLate) timer_late_ns += (late - timer_late_ns) / 8;
        (met ? caught : woken).fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
};

DdsBridge::DdsBridge(Part& part) : impl_(std::make_unique<Impl>(part)) {
  Impl& b = *impl_;
  check_remote(part);
  const RemoteConfig& rc = remote_config(static_cast<const Part&>(part));
  dds_qos_t* pq = dds_create_qos();
  dds_qset_userdata(pq, kParticipantUserData, sizeof kParticipantUserData - 1);
  b.participant = dds_create_participant(dds_domainid_t(rc.domain), pq, nullptr);
  dds_delete_qos(pq);
  if (b.participant < 0)
    throw std::runtime_error(dds_error(("remote: cannot create a DDS participant on domain " + std::to_string(rc.domain) +
                                        " (is CYCLONEDDS_URI a valid configuration?)").c_str(),
                                       b.participant));
  auto topic = [&](const std::string& name, RemoteType t) {
    dds_entity_t tp = dds_create_topic(b.participant, descriptor(t), ("rt/" + name).c_str(), nullptr, nullptr);
    if (tp < 0) throw std::runtime_error(dds_error(("remote: cannot create topic rt/" + name).c_str(), tp));
    return tp;
  };
  for (const RemotePublish& p : rc.publish) {
    auto pub = std::make_unique<Impl::Pub>();
    pub->config = p;
    pub->impl = &b;
    if (!p.from_blackboard.empty()) {
      RemoteBoardSource src = resolve_remote_board(part, p);
      pub->frame_id = p.from_blackboard;
      pub->topic = topic(p.topic, p.type);
      dds_qos_t* q = make_qos(p.qos);
      dds_listener_t* l = dds_create_listener(pub.get());
      dds_lset_publication_matched(l, Impl::on_pub_matched);
      pub->writer = dds_create_writer(b.participant, pub->topic, q, l);
      dds_delete_listener(l);
      dds_delete_qos(q);
      if (pub->writer < 0) throw std::runtime_error(dds_error(("remote: cannot create a writer for rt/" + p.topic).c_str(), pub->writer));
      uint64_t every = 1;
      if (p.rate_hz > 0) every = std::max<uint64_t>(1, uint64_t(std::llround(1.0 / (p.rate_hz * to_seconds(src.loop_period)))));
      auto tap = std::make_unique<RemoteBoardOutlet>(src.board, src.codec, every, &b.wake);
      pub->board_outlet = tap.get();
      part.add_tap(src.loop, std::move(tap));
      b.pubs.push_back(std::move(pub));
      continue;
    }
    pub->source = resolve_remote_source(part, p);
    // The layout's one dimension is labelled with the element names, "a,b,c"; a long vector
    // (a flat record) with its first and last, "p0..p1582", to keep every sample small.
    for (size_t i = 0; i < pub->source.names.size(); ++i) pub->label += (i ? "," : "") + pub->source.names[i];
    if (pub->label.size() > 1024) pub->label = pub->source.names.front() + ".." + pub->source.names.back();
    for (const auto& nm : pub->source.names) pub->names.push_back(const_cast<char*>(nm.c_str()));
    pub->topic = topic(p.topic, p.type);
    dds_qos_t* q = make_qos(p.qos);
    dds_listener_t* l = dds_create_listener(pub.get());
    dds_lset_publication_matched(l, Impl::on_pub_matched);
    pub->writer = dds_create_writer(b.participant, pub->topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (pub->writer < 0) throw std::runtime_error(dds_error(("remote: cannot create a writer for rt/" + p.topic).c_str(), pub->writer));
    uint64_t every = 1;
    if (p.rate_hz > 0) every = std::max<uint64_t>(1, uint64_t(std::llround(1.0 / (p.rate_hz * to_seconds(pub->source.loop_period)))));
    auto tap = std::make_unique<RemoteOutlet>(&pub->source.module->vec(pub->source.kind), pub->source.indices, every, &b.wake);
    pub->outlet = tap.get();
    part.add_tap(pub->source.loop, std::move(tap));
    b.pubs.push_back(std::move(pub));
  }
  for (const RemoteSubscribe& s : rc.subscribe) {
    auto sub = std::make_unique<Impl::Sub>();
    sub->config = s;
    sub->impl = &b;
    Module* m = part.find(s.group + "." + s.name);
    if (s.to_blackboard.empty()) {
      sub->input = dynamic_cast<RemoteInput*>(m);
      sub->status = sub->input;
    } else {
      sub->board_input = dynamic_cast<RemoteBoardInput*>(m);
      sub->status = sub->board_input;
    }
    if (!sub->status) throw std::logic_error("remote: subscription module " + s.group + "." + s.name + " is missing");
    if (RemoteBoardInput* in = sub->board_input) {
      int bytes = 0;
      sub->encoding = image_encoding(in->cv_type(), in->rgb(), bytes);
      if (!sub->encoding)
        throw ConfigError(in->board_where, "subscription rt/" + s.topic + ": blackboard '" + in->board +
                                               "' has a format with no sensor_msgs/msg/Image encoding");
      sub->pixel_size = uint32_t(bytes);
      auto* img = static_cast<sensor_msgs_msg_dds__Image_*>(dds_alloc(sizeof(sensor_msgs_msg_dds__Image_)));
      std::memset(img, 0, sizeof *img);
      img->header.frame_id = dds_string_dup("");
      img->encoding = dds_string_dup("");
      img->data._buffer = static_cast<uint8_t*>(dds_alloc(in->pixel_bytes()));
      img->data._maximum = uint32_t(in->pixel_bytes());
      img->data._length = 0;
      img->data._release = true;
      sub->image = img;
    }
    sub->status->writer_alive.store(false);
    sub->topic = topic(s.topic, s.type);
    dds_qos_t* q = make_qos(s.qos);
    dds_listener_t* l = dds_create_listener(sub.get());
    dds_lset_data_available(l, sub->board_input ? Impl::on_image : Impl::on_data);
    dds_lset_liveliness_changed(l, Impl::on_liveliness);
    dds_lset_requested_deadline_missed(l, Impl::on_deadline);
    dds_lset_subscription_matched(l, Impl::on_sub_matched);
    sub->reader = dds_create_reader(b.participant, sub->topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    if (sub->reader < 0) throw std::runtime_error(dds_error(("remote: cannot create a reader for rt/" + s.topic).c_str(), sub->reader));
    b.subs.push_back(std::move(sub));
  }
  if (!b.subs.empty()) {
    dds_listener_t* l = dds_create_listener(&b);
    dds_lset_data_available(l, Impl::on_builtin_pub);
    b.builtin_pubs = dds_create_reader(b.participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, l);
    dds_delete_listener(l);
  }
  if (!b.pubs.empty()) {
    dds_listener_t* l = dds_create_listener(&b);
    dds_lset_data_available(l, Impl::on_builtin_sub);
    b.builtin_subs = dds_create_reader(b.participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, l);
    dds_delete_listener(l);
  }
}

DdsBridge::~DdsBridge() = default;

void DdsBridge::start() {
  if (impl_->thread.joinable() || impl_->pubs.empty()) return;
  impl_->stop.store(false);
  impl_->thread = start_named_thread("mca:dds", [this] { impl_->publish_loop(); });
}

void DdsBridge::stop() { impl_->stop_thread(); }

void DdsBridge::set_polling(bool on) {
  if (!impl_->thread.joinable()) impl_->poll = on;
}

DdsBridge::HandOver DdsBridge::hand_over() const { return {impl_->caught.load(), impl_->woken.load()}; }

uint64_t DdsBridge::written(size_t i) const { return impl_->pubs.at(i)->written.load(); }

int DdsBridge::publishers(size_t i) const { return impl_->subs.at(i)->matched.load(); }

bool DdsBridge::all_matched() const {
  for (const auto& p : impl_->pubs)
    if (p->matched.load() == 0) return false;
  for (const auto& s : impl_->subs)
    if (s->matched.load() == 0) return false;
  return true;
}

void DdsBridge::print_summary(std::ostream& out) const {
  const Impl& b = *impl_;
  out << "remote (DDS domain " << remote_config(static_cast<const Part&>(b.part)).domain << "):\n";
  for (const auto& p : b.pubs) {
    out << "  publish   rt/" << p->config.topic << " (" << ros_type_name(p->config.type) << ", ";
    if (p->board_outlet) out << "blackboard " << p->config.from_blackboard;
    else out << p->outlet->size() << " values from " << p->config.from;
    out << "): " << p->written.load() << " written, " << p->failed.load() << " failed, " << p->matched.load() << " subscriber(s), "
        << p->foreign_type.load() << " subscriber(s) of another type\n";
  }
  if (!b.pubs.empty())
    out << "  publishing thread: " << b.caught.load() << " hand-over(s) found while polling, " << b.woken.load()
        << " after a sleep\n";
  for (const auto& s : b.subs) {
    if (const RemoteBoardInput* bi = s->board_input) {
      out << "  subscribe rt/" << s->config.topic << " (" << ros_type_name(s->config.type) << ", into blackboard "
          << s->config.to_blackboard << ", " << bi->cols() << "x" << bi->rows() << " " << s->encoding << "): received "
          << bi->received.load() << ", rejected " << bi->rejected.load() << " not fitting the board, " << bi->foreign_type.load()
          << " publisher(s) of another type, " << bi->lost_writers.load() << " publisher(s) lost, " << bi->deadline_missed.load()
          << " deadline(s) missed\n";
      continue;
    }
    const RemoteInput& in = *s->input;
    out << "  subscribe rt/" << s->config.topic << " (" << ros_type_name(s->config.type) << ", " << in.size() << " values into "
        << (s->config.to.empty() ? in.path() : s->config.to) << "): received " << in.received.load() << ", rejected "
        << in.rejected_size.load() << " of a wrong size and " << in.rejected_nan.load() << " with NaN/inf, "
        << in.foreign_type.load() << " publisher(s) of another type, " << in.lost_writers.load() << " publisher(s) lost, "
        << in.deadline_missed.load() << " deadline(s) missed\n";
  }
}

}  // namespace mca
